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
QoS profiles and service names of the node graph, chosen once for every node.

QoS, and why (every publisher/subscriber pair of the graph uses the same
class, so each pair is compatible; ``ros2 bag record`` adapts to the
publishers' QoS and ``ros2 topic echo``/RViz/Foxglove subscribe with reliable
or best-effort, both compatible with a reliable publisher):

=============  ==========================================  ===============================
class          topics                                      QoS
=============  ==========================================  ===============================
``stream``     joint states (newest, 100 Hz)               RELIABLE, KEEP_LAST 1, VOLATILE
``samples``    control samples (every 1 kHz cycle, in      RELIABLE, KEEP_LAST 100, VOLATILE
               batches at 100 Hz)
``state``      pose, desired pose, tensions, EE angle,     RELIABLE, KEEP_LAST 10, VOLATILE
               simulated IMU
``command``    pose goals, goal status                     RELIABLE, KEEP_LAST 10, VOLATILE
``trajectory`` cable trajectory (once per motion)          RELIABLE, KEEP_LAST 1,
                                                           TRANSIENT_LOCAL
``status``     controller status (on every change, and     RELIABLE, KEEP_LAST 1,
               every diagnostics period)                   TRANSIENT_LOCAL
``markers``    RViz markers                                RELIABLE, KEEP_LAST 1, VOLATILE
``sensor_in``  vendor IMU driver input (subscription)      BEST_EFFORT, KEEP_LAST 10
=============  ==========================================  ===============================

- No topic is inside the 1 kHz loop: it is closed in one process
  (:mod:`cdpr_control.controller_node`). The joint states keep only the newest
  sample (depth 1): an old measurement is worth nothing to FK or RViz;
  reliable on one host costs little. Best effort was not chosen because a
  reliable subscriber (``ros2 topic echo`` with defaults, a recorder started
  with overrides) would then get nothing.
- The control samples carry every cycle for recordings: reliable with a
  queue of one second of batches, so that a recorder that is briefly busy
  loses nothing.
- Goals use the default profile of ``ros2 topic pub`` (reliable, volatile,
  depth 10), so a goal typed in a terminal matches.
- The trajectory is latched (TRANSIENT_LOCAL, depth 1) so that a controller
  that subscribes late still gets the current motion; the controller ignores
  a trajectory that is stale or does not start at the measured cable lengths
  (so a restarted controller never replays an old motion).
- The controller status is latched too (TRANSIENT_LOCAL, depth 1): a planner
  that starts or restarts after the controller knows at once whether the
  controller holds, tracks, or waits for a reset, instead of accepting a goal
  until the next periodic report; only the newest state matters (depth 1), and
  it is sent on every change, so none is lost to a slow subscriber.
- The vendor IMU driver publishes with sensor-data QoS (best effort): the IMU
  listener subscribes best effort, which matches both kinds of publisher.
- Diagnostics and TF use the rclpy defaults (what diagnostic_aggregator and
  tf2 expect).

rclpy is imported inside :func:`qos_profile` (this module imports without ROS).
"""

#: Services (std_srvs/Trigger) of the controller node.
SERVICE_STOP = 'cdpr/stop'          # ramp to holding torques, stay HOLDING
SERVICE_RESUME = 'cdpr/resume'      # HOLDING -> ready for the next trajectory
SERVICE_ESTOP = 'cdpr/estop'        # immediate quick stop
SERVICE_RESET = 'cdpr/reset'        # leave FAULT / QUICK_STOP, hold at the measured lengths
#: Services (std_srvs/Trigger) of the planner node.
SERVICE_CIRCLE = 'cdpr/run_circle'  # the paper's circle, Eq. (65)
#: Services (std_srvs/Trigger) of the drive bridge node.
SERVICE_HOME = 'cdpr/home'              # calibrate the cable-length offsets at the home pose
SERVICE_FAULT_RESET = 'cdpr/fault_reset'  # CiA 402 fault reset of every drive

#: QoS class per topic class: (reliability, history depth, durability).
QOS_CLASSES = {
    'stream': ('reliable', 1, 'volatile'),
    'samples': ('reliable', 100, 'volatile'),
    'state': ('reliable', 10, 'volatile'),
    'command': ('reliable', 10, 'volatile'),
    'trajectory': ('reliable', 1, 'transient_local'),
    'status': ('reliable', 1, 'transient_local'),
    'markers': ('reliable', 1, 'volatile'),
    'sensor_in': ('best_effort', 10, 'volatile'),
}


def qos_profile(kind):
    """Return the ``rclpy.qos.QoSProfile`` of a QoS class of :data:`QOS_CLASSES`."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    try:
        reliability, depth, durability = QOS_CLASSES[kind]
    except KeyError:
        raise ValueError('unknown QoS class %r; known: %s'
                         % (kind, ', '.join(QOS_CLASSES))) from None
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=(ReliabilityPolicy.RELIABLE if reliability == 'reliable'
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if durability == 'transient_local'
                    else DurabilityPolicy.VOLATILE))
