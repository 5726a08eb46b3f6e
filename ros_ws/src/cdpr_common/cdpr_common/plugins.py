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
Classes looked up by name in a Python entry-point group: pluginlib's role, for Python.

A package registers a class under a name in a group (``setup.py``
``entry_points={group: ['name = module:Class']}``); the package that uses it finds it
by group and name, without importing the registering package, so that dependencies
run one way (the hardware and the simulation depend on the control, not back).
Groups: ``cdpr_control.hardware`` (:mod:`cdpr_control.hardware_plugins`) and
``cdpr_hw_can.plants`` (:mod:`cdpr_hw_can.sim_can_robot`).

No ROS import here.
"""

from importlib import metadata


def plugin_names(group):
    """Return the names registered in entry-point group ``group``, sorted."""
    return sorted({point.name for point in metadata.entry_points(group=group)})


def load_plugin(group, name, error=ValueError, what='plugin', installed_with=None):
    """
    Return the object registered as ``name`` in entry-point group ``group``.

    Parameters
    ----------
    group, name : str
        Entry-point group and name.
    error : type
        Exception class raised (a ValueError subclass: a configuration refused).
    what : str
        What the object is, for the message (``'hardware backend'``).
    installed_with : str, optional
        The package that registers it, for the message when none is installed.

    Raises
    ------
    error
        Nothing of that name is registered, or its module does not import.

    """
    points = [point for point in metadata.entry_points(group=group) if point.name == name]
    if not points:
        where = ' (installed with %s)' % installed_with if installed_with else ''
        raise error('no %s %r in entry-point group %s%s; installed: %s'
                    % (what, name, group, where, ', '.join(plugin_names(group)) or 'none'))
    try:
        return points[0].load()
    except (ImportError, AttributeError) as failure:
        raise error('%s %r (%s) does not load: %s'
                    % (what, name, points[0].value, failure)) from None
