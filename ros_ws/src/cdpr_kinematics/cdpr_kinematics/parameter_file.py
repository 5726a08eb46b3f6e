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
Reading the ROS 2 parameter files that every configuration of the stack uses.

A configuration file is what ``ros2 run ... --ros-args --params-file`` takes:
one node entry (``/**`` for every node) holding ``ros__parameters``. Every
loader of the stack (robot, controller, simulation, CAN, workspace settings)
reads its file with :func:`read_parameter_file`, which is the one place of the
file-level checks, raising the loader's own error class (a ``ValueError``
subclass) with the file's name in the message:

- the file must be UTF-8 text (a binary or UTF-16 file is named as such);
- valid YAML in the layout ``<node>: ros__parameters: {...}``;
- only what a ROS 2 parameter can hold: string keys; values that are bools,
  integers (64 bit), doubles, strings, or flat lists of one of those types;
  ``null`` (also an empty ``key:``) is refused with its dotted key, as rclpy
  would refuse it (a null must not silently take a default);
- the file is of the kind the loader expects (:class:`FileKind`): its
  required sections are present and are mappings, no unknown top-level names;
  the message says what kind of file it seems to be instead.

:func:`check_known_keys` refuses unknown keys below the top level (with ``*``
for names the file chooses, such as mismatch presets). The values themselves
are checked by each loader with :mod:`cdpr_kinematics.validation`;
``real_array`` names the first element of a list that is not a number
(``points[3][2] = True``).
"""

import dataclasses
import fnmatch

import yaml

__all__ = ['FileKind', 'check_known_keys', 'flatten_parameters', 'guess_file_kind',
           'read_parameter_file']

#: Range of a ROS 2 integer parameter (int64).
INT64_MIN, INT64_MAX = -2 ** 63, 2 ** 63 - 1

#: libyaml's safe loader when available (same types as yaml.safe_load, faster).
_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)

_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}


@dataclasses.dataclass(frozen=True)
class FileKind:
    """
    What kind of parameter file a loader expects: its top-level names.

    Attributes
    ----------
    name : str
        Kind of file for messages, e.g. ``'robot parameter file'``.
    sections : tuple of str
        Top-level names that hold a mapping (``robot``, ``plant`` ...).
    keys : tuple of str
        Top-level names that hold a value (the flat keys of can.yaml).
    required : tuple of str
        Names that must be present.
    require_any : bool
        At least one of the sections must be present (a file that overrides
        only some sections, as a simulation configuration does).
    example : str
        The shipped file of this kind, for messages.

    """

    name: str
    sections: tuple = ()
    keys: tuple = ()
    required: tuple = ()
    require_any: bool = False
    example: str = ''

    @property
    def allowed(self):
        """Return every allowed top-level name."""
        return tuple(self.sections) + tuple(self.keys)


#: How the kinds of file of the stack are recognised: (top-level names, description).
_SIGNATURES = (
    (('robot',), 'a robot parameter file (cdpr_kinematics/config/robot.yaml)'),
    (('controller',), 'a controller parameter file (cdpr_control/config/controller.yaml)'),
    (('plant', 'mismatch', 'offline'),
     'a simulation configuration (cdpr_simulation/config/simulation.yaml)'),
    (('workspace',), 'a workspace configuration (cdpr_kinematics/config/workspace.yaml)'),
    (('drives', 'bus_names', 'channels', 'bitrate', 'sync_mode', 'buses'),
     'a CAN configuration (cdpr_hw_can/config/can.yaml)'),
    (('source', 'lpbus_fields', 'can_mapping', 'serial_port'),
     'an IMU listener configuration (cdpr_hw_can/config/imu.yaml)'),
)


def guess_file_kind(parameters):
    """
    Describe what kind of parameter file a ``ros__parameters`` tree seems to be.

    Returns
    -------
    str
        E.g. ``'a CAN configuration (cdpr_hw_can/config/can.yaml)'``, or a
        description of the top-level names when no known kind matches.

    """
    if not isinstance(parameters, dict) or not parameters:
        return 'an empty parameter file'
    names = set(parameters)
    for markers, description in _SIGNATURES:
        if names & set(markers):
            return description
    shown = sorted(str(name) for name in names)
    return 'a file with the top-level parameter(s) %s' % ', '.join(shown[:6] + (
        ['...'] if len(shown) > 6 else []))


def _guess_document(document):
    """Describe a YAML document that is not a one-node parameter file."""
    if isinstance(document, dict):
        if {'points', 't', 'x'} & set(document):
            return 'a trajectory file'
        nodes = [value for value in document.values()
                 if isinstance(value, dict) and 'ros__parameters' in value]
        if len(nodes) > 1:
            return ('a file of several node entries (like cdpr_bringup/config/nodes.yaml), '
                    'which the launch file gives to the nodes')
    if document is None:
        return 'an empty file'
    return 'a YAML %s' % type(document).__name__


def _decode(path, data, error):
    """Return the text of a parameter file; ``error`` naming the file if not UTF-8."""
    if data[:2] in (b'\xff\xfe', b'\xfe\xff') or (
            len(data) > 3 and (data[1::2][:2] == b'\0\0' or data[0::2][:2] == b'\0\0')):
        raise error('%s: not a UTF-8 text file (it looks UTF-16 encoded: save it as UTF-8)'
                    % path)
    try:
        text = data.decode('utf-8-sig')
    except UnicodeDecodeError as exc:
        raise error('%s: not a UTF-8 text file (byte 0x%02x at offset %d): a parameter file '
                    'is UTF-8 YAML' % (path, data[exc.start], exc.start)) from None
    if '\x00' in text:
        raise error('%s: not a text file (it holds NUL characters)' % path)
    return text


def _load_yaml(path, error):
    with open(path, 'rb') as stream:   # OSError names the file
        data = stream.read()
    text = _decode(path, data, error)
    try:
        return yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as exc:
        raise error('%s: invalid YAML: %s' % (path, exc)) from None
    except (ValueError, TypeError, OverflowError, RecursionError) as exc:
        # e.g. a date like 2026-13-01 that PyYAML's resolver takes for a timestamp
        raise error('%s: invalid YAML value: %s' % (path, exc)) from None


def _leaf_type(path, name, value, error):
    """Return the ROS 2 type of a scalar leaf, or raise ``error`` naming the key."""
    if value is None:
        raise error('%s: %s is null (an empty value): a ROS 2 parameter file cannot hold '
                    'null; write the value or leave the key out' % (path, name))
    kind = type(value)
    if kind not in _TYPE_NAMES:
        raise error('%s: %s = %r is a %s, not a ROS 2 parameter value (bool, integer, '
                    'double, string or a list of one of them)'
                    % (path, name, value, kind.__name__))
    if kind is int and not INT64_MIN <= value <= INT64_MAX:
        raise error('%s: %s = %d does not fit a ROS 2 integer (64 bit)' % (path, name, value))
    return kind


def _check_tree(path, tree, error, prefix=''):
    """Refuse what a ROS 2 parameter file cannot hold (see the module docstring)."""
    for key, value in tree.items():
        if not isinstance(key, str) or not key:
            raise error('%s: parameter name %r%s is not a non-empty string'
                        % (path, key, ' under %s' % prefix if prefix else ''))
        name = '%s.%s' % (prefix, key) if prefix else key
        if isinstance(value, dict):
            _check_tree(path, value, error, name)
        elif isinstance(value, list):
            kinds = set()
            for index, item in enumerate(value):
                if isinstance(item, (list, dict)):
                    raise error('%s: %s[%d] is a %s: a ROS 2 parameter list holds plain '
                                'values, not nested lists or mappings'
                                % (path, name, index, type(item).__name__))
                kinds.add(_leaf_type(path, '%s[%d]' % (name, index), item, error))
            if len(kinds) > 1:
                shown = ', '.join(sorted(_TYPE_NAMES[k] for k in kinds))
                hint = (' (a double has a decimal point, an integer has none)'
                        if kinds == {int, float} else '')
                raise error('%s: %s mixes %s values: a ROS 2 parameter list holds values of '
                            'one type%s' % (path, name, shown, hint))
        else:
            _leaf_type(path, name, value, error)


def _check_kind(path, parameters, kind, error):
    present = set(parameters)
    problem = None
    right_kind = False      # the right kind of file, with names that do not belong in it
    missing = [name for name in kind.required if name not in present]
    unknown = sorted(present - set(kind.allowed))
    if missing:
        sections = [name for name in missing if name in kind.sections]
        values = [name for name in missing if name not in kind.sections]
        parts = []
        if sections:
            parts.append('no %s section%s' % (', '.join("'%s'" % n for n in sections),
                                              's' if len(sections) > 1 else ''))
        if values:
            shown = ', '.join("'%s'" % n for n in values[:4])
            more = ' and %d more' % (len(values) - 4) if len(values) > 4 else ''
            parts.append('missing parameter%s %s%s'
                         % ('s' if len(values) > 1 else '', shown, more))
        problem = ', '.join(parts)
    elif kind.require_any and not present & set(kind.sections):
        problem = 'none of the sections %s' % ', '.join("'%s'" % s for s in kind.sections)
    elif unknown:
        problem = 'unknown top-level parameter(s) %s (allowed: %s)' % (
            ', '.join("'%s'" % name for name in unknown), ', '.join(kind.allowed))
        right_kind = bool(present & set(kind.allowed))
    if right_kind:
        raise error('%s: %s of a %s' % (path, problem, kind.name))
    if problem is not None:
        looks = guess_file_kind(parameters)
        raise error('%s is not a %s: %s; it looks like %s%s' % (
            path, kind.name, problem, looks,
            ' (expected e.g. %s)' % kind.example if kind.example else ''))
    for name in kind.sections:
        if name in parameters and not isinstance(parameters[name], dict):
            raise error("%s: '%s' must be a section (a mapping of parameters), got %r"
                        % (path, name, parameters[name]))
    for name in kind.keys:
        if isinstance(parameters.get(name), dict):
            raise error("%s: '%s' must be a value, not a section" % (path, name))


def read_parameter_file(path, error=ValueError, kind=None):
    """
    Return the ``ros__parameters`` mapping of a ROS 2 parameter file.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file. ``/**`` is used when present; otherwise the file must
        hold exactly one node entry.
    error : type
        Exception class (a ValueError subclass) raised for a malformed file,
        so that each loader reports its own error type.
    kind : FileKind, optional
        The kind of file expected: required sections, allowed top-level names.
        None checks only the layout and the values.

    Returns
    -------
    dict
        The nested parameter tree under ``ros__parameters``.

    Raises
    ------
    error
        Not UTF-8 text, invalid YAML, not the layout ``<node>: ros__parameters:
        {...}``, a null or a value no ROS 2 parameter can hold (the dotted key
        is named), or a file of another kind. The message starts with the file.
    OSError
        If the file cannot be read (the message names the file).

    """
    document = _load_yaml(path, error)
    if isinstance(document, dict) and '/**' in document:
        node = document['/**']
    elif isinstance(document, dict) and len(document) == 1:
        node = next(iter(document.values()))
    else:
        node = None
    if not isinstance(node, dict) or not isinstance(node.get('ros__parameters'), dict):
        what = _guess_document(document)
        raise error('%s: expected a ROS 2 parameter file with one node entry, '
                    '"/**: ros__parameters: {...}"%s; it looks like %s'
                    % (path, '' if kind is None else ' (a %s)' % kind.name, what))
    parameters = node['ros__parameters']
    _check_tree(path, parameters, error)
    if kind is not None:
        _check_kind(path, parameters, kind, error)
    return parameters


def _matches(parts, pattern):
    """Whether the name segments ``parts`` match the start of a dotted ``pattern``."""
    wanted = pattern.split('.')
    return len(parts) <= len(wanted) and all(
        fnmatch.fnmatchcase(part, want) for part, want in zip(parts, wanted))


def check_known_keys(tree, known, path, error, prefix='', noun='parameter'):
    """
    Refuse unknown keys of a parameter tree, naming the file and the dotted key.

    Parameters
    ----------
    tree : dict
        Nested parameters (e.g. a section of a file).
    known : iterable of str
        Dotted names of every allowed leaf, relative to ``tree``; a segment
        ``*`` stands for any name (``mismatch.*.mass_error``).
    path : str or os.PathLike or None
        The file, for the message (None: the caller adds it).
    error : type
        Exception class raised.
    prefix : str
        Dotted name of ``tree`` in the file ('' for the top level).
    noun : str
        What a key is called in the message (``'robot parameter'``).

    Raises
    ------
    error
        A key that is no known leaf; a known leaf given as a mapping; a mapping
        (a section) given as a single value.

    """
    known = tuple(known)
    depth = {pattern: pattern.count('.') + 1 for pattern in known}
    where = '' if path is None else '%s: ' % path

    def full(name):
        return '%s.%s' % (prefix, name) if prefix else name

    def is_leaf(parts):
        return any(depth[p] == len(parts) and _matches(parts, p) for p in known)

    for name, value in flatten_parameters(tree).items():
        parts = name.split('.')
        if is_leaf(parts):
            continue
        for k in range(1, len(parts)):
            if is_leaf(parts[:k]):
                raise error('%s%s must be a value, not a mapping (found %s)'
                            % (where, full('.'.join(parts[:k])), full(name)))
        if any(depth[p] > len(parts) and _matches(parts, p) for p in known):
            raise error('%s%s must be a section (a mapping of parameters), got %r'
                        % (where, full(name), value))
        raise error('%sunknown %s %s' % (where, noun, full(name)))


def flatten_parameters(tree, prefix=''):
    """
    Return the dotted parameter names of a nested tree, as rclpy names them.

    Parameters
    ----------
    tree : dict
        Nested mapping, e.g. ``{'robot': {'base': {'L_A1': 1.2}}}``.
    prefix : str
        Name prefix of the tree's keys ('' for none).

    Returns
    -------
    dict
        ``{'robot.base.L_A1': 1.2, ...}``; leaves (also lists) unchanged.

    """
    flat = {}
    for key, value in tree.items():
        name = '%s.%s' % (prefix, key) if prefix else str(key)
        if isinstance(value, dict):
            flat.update(flatten_parameters(value, name))
        else:
            flat[name] = value
    return flat
