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
What the launch asks of the drive bridge's life cycle at start: ``autostart:=``.

The drive bridge (``/drive_bridge``, a lifecycle node in the controller's
process) owns the CAN buses and the torque output. It never changes its own
state; the launch or the user does::

    ros2 launch cdpr_bringup cdpr.launch.py sim:=false                     # unconfigured
    ros2 launch cdpr_bringup cdpr.launch.py sim:=false autostart:=configure  # booted, parked
    ros2 launch cdpr_bringup cdpr.launch.py sim:=false autostart:=true       # torque on

- ``false`` (default): nothing is requested; the bridge stays ``unconfigured``
  (buses closed) until ``ros2 lifecycle set /drive_bridge configure``.
- ``configure``: the launch requests *configure* (open the buses, boot the
  drives; they stay parked): ``inactive``, ready for ``/cdpr/home``.
- ``true``: *configure*, then, once the bridge reached ``inactive``,
  *activate* (enable torque). The bridge refuses to activate without a valid
  homing calibration (it stays ``inactive`` and its log says how to home), so
  ``autostart:=true`` enables torque only where homing data exist.

No ROS import: the launch file builds its lifecycle events from
:func:`start_transitions`, and the ROS-less tests (``tests/node_graph.py``)
request the same transitions in the same order.
"""

import enum

#: The lifecycle node that owns the drives (its name in the controller's process).
BRIDGE_NODE = 'drive_bridge'
#: Transition labels, in the order lifecycle_msgs/Transition and ``ros2 lifecycle set`` use.
CONFIGURE, ACTIVATE = 'configure', 'activate'


class Autostart(str, enum.Enum):
    """Values of the launch argument ``autostart``."""

    FALSE = 'false'
    CONFIGURE = 'configure'
    TRUE = 'true'


def parse_autostart(text):
    """
    Return the :class:`Autostart` of a launch argument's text.

    Raises
    ------
    ValueError
        Not one of ``false``, ``configure``, ``true`` (the message names the argument).

    """
    value = str(text).strip().lower()
    try:
        return Autostart(value)
    except ValueError:
        raise ValueError('launch argument autostart:=%s: expected one of %s'
                         % (text, ', '.join(a.value for a in Autostart))) from None


def start_transitions(autostart):
    """
    Return the transitions the launch requests at start, in order.

    Parameters
    ----------
    autostart : Autostart or str
        The launch argument.

    Returns
    -------
    tuple of str
        ``()``, ``('configure',)`` or ``('configure', 'activate')``: each one is
        requested after the previous one reached its goal state.

    """
    autostart = parse_autostart(autostart.value if isinstance(autostart, Autostart)
                                else autostart)
    return {Autostart.FALSE: (), Autostart.CONFIGURE: (CONFIGURE,),
            Autostart.TRUE: (CONFIGURE, ACTIVATE)}[autostart]
