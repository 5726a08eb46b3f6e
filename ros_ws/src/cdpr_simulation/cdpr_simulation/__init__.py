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
Simulation of the Schoenflies CDPR and the offline run of the whole stack.

The plant (:mod:`simulated_robot`, compiled integrator in :mod:`plant_kernel`,
mismatch presets in :mod:`simulation_config`, recorded truth in
:mod:`simulation_truth`), the simulated IMU (:mod:`sim_imu`), the plant as
hardware (:mod:`simulated_drive`, and the ``sim`` backend :mod:`sim_drive_node`),
the offline run of the stack without ROS (:mod:`offline_stack`,
:mod:`run_recording`, :mod:`robustness`) and its command ``cdpr sim``
(:mod:`sim_cli`).
"""
