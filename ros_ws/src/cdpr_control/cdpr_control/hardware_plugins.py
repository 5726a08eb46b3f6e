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
Hardware backends of the control process, looked up by name (pluginlib's role).

A backend is a node class registered in the Python entry-point group
:data:`HARDWARE_GROUP` by the package that implements it, so that cdpr_control
never imports the hardware packages (they depend on it, not the other way)::

    # cdpr_simulation/setup.py
    entry_points={'cdpr_control.hardware': [
        'sim = cdpr_simulation.sim_drive_node:SimDriveNode']}
    # cdpr_hw_can/setup.py
    entry_points={'cdpr_control.hardware': [
        'can = cdpr_hw_can.drive_bridge_node:DriveBridgeNode']}

The class is an rclpy node (a lifecycle node for real drives) whose constructor
takes the node keyword arguments and whose ``hardware`` attribute is the
:class:`cdpr_hardware_interface.hardware_interface.HardwareInterface` the loop calls. The
controller node creates it in its own process (:mod:`cdpr_control.controller_node`).

No ROS import here.
"""

from importlib import metadata

#: Entry-point group of the hardware backends.
HARDWARE_GROUP = 'cdpr_control.hardware'


class HardwarePluginError(ValueError):
    """No backend of that name, or one that does not load."""


def _entry_points():
    points = metadata.entry_points()
    if hasattr(points, 'select'):           # Python >= 3.10
        return list(points.select(group=HARDWARE_GROUP))
    return list(points.get(HARDWARE_GROUP, ()))   # pragma: no cover (3.9)


def available_hardware():
    """Return the names of the installed backends, sorted."""
    return sorted({point.name for point in _entry_points()})


def hardware_node_class(name):
    """
    Return the node class registered as backend ``name``.

    Raises
    ------
    HardwarePluginError
        No such backend installed, or its module does not import.

    """
    points = [point for point in _entry_points() if point.name == name]
    if not points:
        raise HardwarePluginError(
            'no hardware backend %r in entry-point group %s; installed: %s'
            % (name, HARDWARE_GROUP, ', '.join(available_hardware()) or 'none'))
    try:
        return points[0].load()
    except (ImportError, AttributeError) as error:
        raise HardwarePluginError('hardware backend %r (%s) does not load: %s'
                                  % (name, points[0].value, error)) from None
