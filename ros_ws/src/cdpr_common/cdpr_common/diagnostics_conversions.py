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
``diagnostic_msgs`` of the nodes, and the one text rule of their values.

The controller node and the drive bridge publish ``/diagnostics`` with these; the
offline recording writes the same text (:mod:`cdpr_recording._message_dicts`).
Message modules are imported inside the functions (this module imports without ROS).
"""

from cdpr_common.kinematics_conversions import header


def diagnostic_text(value):
    """
    Return a diagnostic value as the text of its ``diagnostic_msgs/KeyValue``.

    Floats with 6 significant digits (``'%.6g'``), anything else ``str()``.
    The one rule for the node's messages and the offline recording's dicts
    (:func:`cdpr_recording._message_dicts.diagnostic_array_dict`).
    """
    return '%.6g' % value if isinstance(value, float) else str(value)


def key_values(values):
    """Return ``diagnostic_msgs/KeyValue`` items of a mapping (values as text)."""
    from diagnostic_msgs.msg import KeyValue
    return [KeyValue(key=str(key), value=diagnostic_text(value))
            for key, value in values.items()]


def diagnostic_array_msg(stamp, statuses):
    """
    Return a ``diagnostic_msgs/DiagnosticArray``.

    Parameters
    ----------
    stamp : builtin_interfaces/Time
        Time of the report (node clock).
    statuses : iterable of (level, name, message, hardware_id, values)
        ``level`` is a DiagnosticStatus level (OK=0, WARN=1, ERROR=2, STALE=3),
        ``values`` a mapping of key -> value.

    """
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    status_list = []
    for level, name, message, hardware_id, values in statuses:
        status_list.append(DiagnosticStatus(
            level=bytes([int(level)]), name=str(name), message=str(message),
            hardware_id=str(hardware_id), values=key_values(values)))
    return DiagnosticArray(header=header(stamp, ''), status=status_list)
