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
Recordings of the Schoenflies CDPR: writing, reading, reporting, calibrating.

The ROS-free MCAP writer (:mod:`mcap_recording`, CDR in :mod:`_cdr_encoder`, the
bundled interface definitions in :mod:`ros_interfaces`, the message dicts in
:mod:`_message_dicts`), a recording as arrays (:mod:`recording_reader`), the report
with the pictures of Figs. 8-10 (:mod:`report`, :mod:`report_metrics`,
:mod:`report_plots`, the command :mod:`report_cli`) and the self-calibration
command ``cdpr calibrate`` (:mod:`calibrate_cli`, :mod:`calibration_plots`).
"""
