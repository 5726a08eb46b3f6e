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
Shared ROS glue of the Schoenflies CDPR stack (no ROS import at module level).

The names of topics, frames, services and joints (:mod:`names`), the QoS table
(:mod:`ros_graph`), node parameters with descriptors (:mod:`ros_parameters`), the
node runner (:mod:`node_runner`), the receive thread of the serial and CAN readers
(:mod:`receive_thread`), the controller status protocol (:mod:`controller_status`),
the goal reason codes (:mod:`goal_reasons`), the message conversions of the model's
arrays (:mod:`kinematics_conversions`, :mod:`diagnostics_conversions`) and the RViz
scene (:mod:`visualization`).
"""
