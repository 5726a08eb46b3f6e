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
The hardware interface of the controller process (ros2_control's role).

:mod:`hardware_interface`: what the 1 kHz loop calls on every backend (read,
write, drive modes, return types); :mod:`loop_publisher`: the publishing jobs a
backend gives the loop to run in its slack. Below both the controllers
(cdpr_control) and the backends (cdpr_hw_can, cdpr_simulation), which depend on
this package and not on each other.
"""
