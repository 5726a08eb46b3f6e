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
Joint-space control of the Schoenflies CDPR and its controller process.

The 1 kHz joint-space PID with friction, inertia and tension feedforward
(:mod:`controller`, :mod:`pid`, :mod:`feedforward`, :mod:`error_projection`), the
real-time loop runner (:mod:`realtime_loop`) and the controller process
(:mod:`controller_node`, :mod:`control_loop`), which loads its hardware backend by
name (:mod:`hardware_plugins`).
"""
