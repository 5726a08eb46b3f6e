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
ROS 2 interface definitions of the stack, usable without ROS.

The standard definitions the stack uses (builtin_interfaces, std_msgs,
geometry_msgs, sensor_msgs, trajectory_msgs, diagnostic_msgs,
visualization_msgs, tf2_msgs, std_srvs, action_msgs, unique_identifier_msgs,
rcl_interfaces, lifecycle_msgs) are bundled here as .msg/.srv files
transcribed from ROS 2 Jazzy; cdpr_msgs comes from the source tree or, with
ROS sourced, from the ament index. See :mod:`.definitions` for the lookup
order and :mod:`.msg_parser` for the parsed form.

Examples
--------
>>> from cdpr_recording.ros_interfaces import message_definition
>>> schema = message_definition('cdpr_msgs/msg/ControlSamples')

"""

from .definitions import default_library
from .definitions import definition_text
from .definitions import find_definition_file
from .definitions import interface_spec
from .definitions import InterfaceLibrary
from .definitions import InterfaceNotFoundError
from .definitions import message_definition
from .msg_parser import ActionSpec
from .msg_parser import Constant
from .msg_parser import Field
from .msg_parser import FieldType
from .msg_parser import InterfaceError
from .msg_parser import MessageSpec
from .msg_parser import ServiceSpec

__all__ = [
    'ActionSpec', 'Constant', 'Field', 'FieldType', 'InterfaceError', 'InterfaceLibrary',
    'InterfaceNotFoundError', 'MessageSpec', 'ServiceSpec', 'default_library',
    'definition_text', 'find_definition_file', 'interface_spec', 'message_definition',
]
