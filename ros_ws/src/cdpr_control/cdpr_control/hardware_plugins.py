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

from cdpr_common import plugins

#: Entry-point group of the hardware backends.
HARDWARE_GROUP = 'cdpr_control.hardware'


class HardwarePluginError(ValueError):
    """No backend of that name, or one that does not load."""


def available_hardware():
    """Return the names of the installed backends, sorted."""
    return plugins.plugin_names(HARDWARE_GROUP)


def hardware_node_class(name):
    """
    Return the node class registered as backend ``name``.

    Raises
    ------
    HardwarePluginError
        No such backend installed, or its module does not import.

    """
    return plugins.load_plugin(HARDWARE_GROUP, name, HardwarePluginError, 'hardware backend')
