# Copyright 2026 The cdpr_schoenflies authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Find ROS 2 interface definitions and compose their ros2msg schema texts.

Lookup order for a type ``pkg/kind/Type`` (kind = msg, srv or action):

1. the ament index, when ``AMENT_PREFIX_PATH`` is set:
   ``<prefix>/share/<pkg>/<kind>/<Type>.<kind>`` for each prefix in order;
2. for ``cdpr_msgs``: the source tree of this repository
   (``ros_ws/src/cdpr_msgs`` next to the cdpr_recording package);
3. the standard definitions bundled beside this module
   (``<pkg>/<kind>/<Type>.<kind>``, transcribed from ROS 2 Jazzy, each file
   naming its source).

:func:`message_definition` gives the text MCAP's ``ros2msg`` schema encoding
and rosbag2 use: the type's own .msg text, then for every nested type (depth
first, each once) a line of 80 ``=``, a line ``MSG: pkg/Type`` and its text.
That is what ``mcap_ros2`` (``_dynamic._for_each_msgdef``) splits and parses.
"""

import functools
import os
import pathlib

from .msg_parser import InterfaceError
from .msg_parser import parse_action_string
from .msg_parser import parse_message_string
from .msg_parser import parse_service_string
from .msg_parser import split_type_name

#: Folder of the bundled standard definitions (this package's data).
BUNDLED_DIR = pathlib.Path(__file__).resolve().parent

#: Source folder of cdpr_msgs in this repository (absent once installed).
SOURCE_MSGS_DIR = BUNDLED_DIR.parents[2] / 'cdpr_msgs'

#: Separator line between definitions in a ros2msg schema text.
SCHEMA_SEPARATOR = '=' * 80

_PARSERS = {
    'msg': parse_message_string,
    'srv': parse_service_string,
    'action': parse_action_string,
}


class InterfaceNotFoundError(InterfaceError, LookupError):
    """No definition file exists for the requested interface type."""


class InterfaceLibrary:
    """
    A set of interface search roots with a cache of parsed definitions.

    Parameters
    ----------
    ament_prefixes : sequence of path-like or None
        Install prefixes searched first (``share/<pkg>/<kind>/...``). None reads
        ``AMENT_PREFIX_PATH`` (``os.pathsep`` separated) once, at construction.
    package_roots : mapping of str to path-like or None
        Package name -> folder holding that package's ``msg/``, ``srv/`` and
        ``action/`` folders (default: cdpr_msgs from the source tree).
    bundled_dir : path-like or None
        Folder holding ``<pkg>/<kind>/<Type>.<kind>`` (default: this package).

    """

    def __init__(self, ament_prefixes=None, package_roots=None, bundled_dir=None):
        if ament_prefixes is None:
            ament_prefixes = [
                p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        self.ament_prefixes = tuple(pathlib.Path(p) for p in ament_prefixes)
        if package_roots is None:
            package_roots = {'cdpr_msgs': SOURCE_MSGS_DIR}
        self.package_roots = {k: pathlib.Path(v) for k, v in package_roots.items()}
        self.bundled_dir = pathlib.Path(bundled_dir or BUNDLED_DIR)
        self._specs = {}

    def candidate_paths(self, type_name):
        """Return the files that could hold ``type_name``, in lookup order."""
        package, kind, name = split_type_name(type_name)
        relative = pathlib.Path(kind) / ('%s.%s' % (name, kind))
        paths = [prefix / 'share' / package / relative for prefix in self.ament_prefixes]
        if package in self.package_roots:
            paths.append(self.package_roots[package] / relative)
        paths.append(self.bundled_dir / package / relative)
        return paths

    def find_file(self, type_name):
        """
        Return the path of the definition file of ``type_name``.

        A bare ``'pkg/Type'`` is looked up as msg, then srv, then action.

        Raises
        ------
        InterfaceNotFoundError
            If no search root has the file; the message lists where it looked.

        """
        names = [type_name]
        if str(type_name).count('/') == 1:
            package, _, name = split_type_name(type_name)
            names = ['%s/%s/%s' % (package, kind, name) for kind in ('msg', 'srv', 'action')]
        tried = []
        for full_name in names:
            for path in self.candidate_paths(full_name):
                if path.is_file():
                    return path
                tried.append(str(path))
        raise InterfaceNotFoundError(
            'no definition of %r; looked in: %s' % (type_name, ', '.join(tried)))

    def full_name(self, type_name):
        """Return ``'pkg/kind/Type'`` for ``type_name`` (kind found on disk if omitted)."""
        if str(type_name).count('/') == 2:
            split_type_name(type_name)
            return str(type_name)
        path = self.find_file(type_name)
        package, _, name = split_type_name(type_name)
        return '%s/%s/%s' % (package, path.suffix[1:], name)

    def text(self, type_name):
        """Return the raw text of the definition file of ``type_name``."""
        return self.find_file(type_name).read_text(encoding='utf-8')

    def spec(self, type_name):
        """
        Return the parsed definition of ``type_name``.

        Returns
        -------
        MessageSpec, ServiceSpec or ActionSpec
            According to the kind of the type.

        """
        full_name = self.full_name(type_name)
        if full_name not in self._specs:
            package, kind, name = split_type_name(full_name)
            self._specs[full_name] = _PARSERS[kind](package, name, self.text(full_name))
        return self._specs[full_name]

    def message(self, type_name):
        """Return the MessageSpec of a message type (``'pkg/msg/Type'`` or ``'pkg/Type'``)."""
        package, kind, name = split_type_name(type_name)
        if kind != 'msg':
            raise InterfaceError('%r is not a message type' % (type_name,))
        return self.spec('%s/msg/%s' % (package, name))

    def message_closure(self, type_name):
        """
        Return the full names of ``type_name`` and all nested message types.

        Depth first in field order, each once, the type itself first. Raises
        InterfaceNotFoundError if a nested type has no definition.
        """
        order = []

        def visit(full_name):
            if full_name in order:
                return
            order.append(full_name)
            for dependency in self.message(full_name).dependencies():
                visit(dependency)

        package, _, name = split_type_name(type_name)
        visit('%s/msg/%s' % (package, name))
        return order

    def message_definition(self, type_name):
        """
        Return the complete ros2msg schema text of a message type.

        Parameters
        ----------
        type_name : str
            ``'pkg/msg/Type'`` or ``'pkg/Type'``.

        Returns
        -------
        str
            The type's text followed by each nested type's text, each preceded
            by a line of 80 '=' and a line ``MSG: pkg/Type``.

        """
        closure = self.message_closure(type_name)
        chunks = [self.text(closure[0]).rstrip('\n') + '\n']
        for full_name in closure[1:]:
            package, _, name = split_type_name(full_name)
            chunks.append('%s\nMSG: %s/%s\n%s\n' % (
                SCHEMA_SEPARATOR, package, name, self.text(full_name).rstrip('\n')))
        return ''.join(chunks)

    def available(self, kind=None):
        """
        List the full names of every definition the library can find.

        Parameters
        ----------
        kind : str or None
            Restrict to 'msg', 'srv' or 'action'.

        """
        found = set()
        roots = [(prefix / 'share', None) for prefix in self.ament_prefixes]
        roots += [(root, package) for package, root in self.package_roots.items()]
        roots.append((self.bundled_dir, None))
        for root, package in roots:
            if not root.is_dir():
                continue
            package_dirs = [(package, root)] if package else [
                (p.name, p) for p in root.iterdir() if p.is_dir()]
            for package_name, package_dir in package_dirs:
                for sub in ('msg', 'srv', 'action'):
                    if kind not in (None, sub):
                        continue
                    for path in (package_dir / sub).glob('*.' + sub):
                        found.add('%s/%s/%s' % (package_name, sub, path.stem))
        return sorted(found)


@functools.lru_cache(maxsize=1)
def default_library():
    """Return the process-wide library (AMENT_PREFIX_PATH read on first use)."""
    return InterfaceLibrary()


def find_definition_file(type_name):
    """Return the path of the definition file of ``type_name`` (default library)."""
    return default_library().find_file(type_name)


def definition_text(type_name):
    """Return the raw definition text of ``type_name`` (default library)."""
    return default_library().text(type_name)


def interface_spec(type_name):
    """Return the parsed MessageSpec/ServiceSpec/ActionSpec (default library)."""
    return default_library().spec(type_name)


def message_definition(type_name):
    """
    Return the ros2msg schema text of a message type (default library).

    Examples
    --------
    >>> text = message_definition('sensor_msgs/msg/JointState')
    >>> 'MSG: std_msgs/Header' in text
    True

    """
    return default_library().message_definition(type_name)
