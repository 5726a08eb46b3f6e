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
IMU listener node: the measured end-effector angle against the model (Eq. 6).

    ros2 run cdpr_hw_can imu_listener_node --ros-args --params-file robot.yaml \
        --params-file imu.yaml

Sources (``source``, the keys of cdpr_hw_can/config/imu.yaml):

- ``ros``: ``sensor_msgs/Imu`` on ``ros_topic`` (the LP-Research OpenZen
  driver on the hardware, ``cdpr/imu`` of the simulated drive); subscribed
  BEST_EFFORT, which matches the driver's sensor-data QoS and reliable
  publishers alike;
- ``lpbus`` (serial LP-BUS stream) and ``can`` (CANopen-style TPDOs): read
  by the IMU cores of cdpr_hw_can (:mod:`cdpr_hw_can.imu_readers`) on a
  reader thread.

The core :class:`cdpr_hw_can.imu_yaw.EndEffectorAngleMonitor` takes the yaw
from the quaternion, unwraps it (phi of Eq. 6 leaves [-pi, pi) when eta > 1),
corrects the ``mounting_offset`` and ``sign`` and, with ``zero_on_first``, zeroes it
against the model's phi at the first sample (else only the turn is matched).
The model's configuration comes from the planner's desired pose while a
motion runs, else from the FK pose. ``cdpr/end_effector_angle``
(EndEffectorAngle) carries measured, desired (Eq. 6), error and its running
min/max/mean, at most at ``publish_rate`` (after an IMU sample). The IMU and the
poses are taken on a receive thread (:mod:`cdpr_common.receive_thread`).
"""

import math
import sys

from cdpr_common import names, ros_graph
from cdpr_common.node_runner import run_node
from cdpr_common.receive_thread import ReceiveThread
from cdpr_common.ros_parameters import declare_options, declare_robot_parameters, OptionSpec
from cdpr_hw_can import imu_yaw
from cdpr_msgs.msg import EndEffectorAngle, SchoenfliesPoseStamped
from rclpy.node import Node
from sensor_msgs.msg import Imu

#: Options of the IMU listener node: the keys of cdpr_hw_can/config/imu.yaml plus the
#: node's own (publish rate, zeroing, CAN bus of the IMU).
IMU_LISTENER_OPTIONS = (
    OptionSpec('source', 'ros', 'where the IMU data comes from: the vendor ROS driver, '
               'LP-BUS on a serial port, or CAN', choices=('ros', 'lpbus', 'can')),
    OptionSpec('ros_topic', names.TOPIC_IMU, 'sensor_msgs/Imu topic (source = ros)'),
    OptionSpec('serial_port', '/dev/ttyUSB0', 'LP-BUS serial port (source = lpbus)'),
    OptionSpec('serial_baudrate', 921600, 'LP-BUS baud rate (source = lpbus)', 9600, 4000000),
    OptionSpec('lpbus_sensor_id', 1, 'LP-BUS sensor id (source = lpbus)', 0, 65535),
    OptionSpec('lpbus_fields', ['quaternion', 'euler'], 'transmit data enabled on the sensor'),
    OptionSpec('lpbus_low_precision', False, 'int16 scaled data instead of float32'),
    OptionSpec('lpbus_degrees', False, 'sensor set to degree output'),
    OptionSpec('can_interface', 'socketcan', 'python-can interface (source = can)'),
    OptionSpec('can_channel', 'can3', 'CAN channel of the IMU (source = can)'),
    OptionSpec('can_node_id', 32, 'CANopen node id of the IMU, no drive uses it (source = can)',
               1, 127),
    OptionSpec('can_precision_bits', 16, 'fixed-point bits of the CAN quaternion', 1, 31),
    OptionSpec('can_mapping', ['quaternion.w', 'quaternion.x', 'quaternion.y', 'quaternion.z'],
               'fields of the IMU TPDOs, in order (source = can)'),
    OptionSpec('mounting_offset', 0.0, 'yaw of the IMU x axis in the end-effector frame [rad]',
               -math.pi, math.pi),
    OptionSpec('sign', 1.0, '+1.0, or -1.0 if the IMU z axis points down', -1.0, 1.0),
    OptionSpec('publish_rate', 50.0, 'EndEffectorAngle rate [Hz]', 0.1, 1000.0),
    OptionSpec('zero_on_first', False, 'zero the first sample against the model phi'),
    OptionSpec('desired_timeout', 0.5, 'desired pose older than this: use the FK pose [s]',
               0.01, 60.0),
)


def reader_options(options):
    """Return the options of :mod:`cdpr_hw_can.imu_readers` from the node's parameters."""
    return {
        'serial_port': options['serial_port'], 'baudrate': options['serial_baudrate'],
        'lpbus_sensor_id': options['lpbus_sensor_id'],
        'lpbus_fields': tuple(options['lpbus_fields']),
        'lpbus_low_precision': options['lpbus_low_precision'],
        'lpbus_degrees': options['lpbus_degrees'],
        'can_interface': options['can_interface'], 'can_channel': options['can_channel'],
        'can_node_id': options['can_node_id'],
        'can_precision_bits': options['can_precision_bits'],
        'can_mapping': tuple(options['can_mapping']),
    }


class ImuListenerNode(Node):
    """Thin shell: IMU yaw in, EndEffectorAngle (error vs Eq. 6) out."""

    def __init__(self, **kwargs):
        """Declare parameters, open the source, create handles."""
        super().__init__('imu_listener', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, IMU_LISTENER_OPTIONS)
        self.monitor = imu_yaw.EndEffectorAngleMonitor(
            self.params, mounting_offset=self.options['mounting_offset'],
            sign=-1.0 if self.options['sign'] < 0.0 else 1.0)
        self.last_sample = None  # imu_yaw.AngleSample
        self._desired = None   # ((psi, theta) [rad], receive time [s])
        self._model = None     # (psi, theta) [rad] of the FK pose
        self._reader = None
        self._published_at = -math.inf    # [s] last EndEffectorAngle
        qos = ros_graph.qos_profile
        self.angle_pub = self.create_publisher(EndEffectorAngle, names.TOPIC_EE_ANGLE,
                                               qos('state'))
        # Poses and the IMU arrive at 100 Hz each: a thread of their own, not the
        # executor (cdpr_common.receive_thread).
        self.receiver = ReceiveThread(self, 'cdpr_imu_listener')
        self.receiver.create_subscription(SchoenfliesPoseStamped, names.TOPIC_DESIRED_POSE,
                                          self.desired_pose_callback, qos('state'))
        self.receiver.create_subscription(SchoenfliesPoseStamped, names.TOPIC_POSE,
                                          self.pose_callback, qos('state'))
        if self.options['source'] == 'ros':
            self.receiver.create_subscription(Imu, self.options['ros_topic'],
                                              self.imu_callback, qos('sensor_in'))
        else:
            self._reader = self._open_reader()
        self.receiver.start()

    def _open_reader(self):
        """Start the serial (LP-BUS) or CAN reader thread of the IMU cores."""
        from cdpr_hw_can.imu_readers import open_yaw_reader
        try:
            return open_yaw_reader(self.options['source'], reader_options(self.options),
                                   self.yaw_sample)
        except (ImportError, OSError) as error:  # no pyserial / no port / no CAN bus
            raise ValueError('IMU source %r cannot be opened: %s'
                             % (self.options['source'], error)) from None

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def desired_pose_callback(self, msg):
        """Keep the configuration of the desired pose (phi follows by Eq. 6)."""
        self._desired = ((float(msg.pose.psi), float(msg.pose.theta)), self._now())

    def pose_callback(self, msg):
        """Keep the configuration of the FK pose (used when no motion runs)."""
        self._model = (float(msg.pose.psi), float(msg.pose.theta))

    def imu_callback(self, msg):
        """Take the yaw of a sensor_msgs/Imu."""
        try:
            yaw = imu_yaw.yaw_from_imu_message(msg)
        except imu_yaw.ImuYawError as error:
            self.get_logger().warning('ignored IMU sample: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        self.yaw_sample(yaw)

    def _model_configuration(self):
        if self._desired is not None and \
                self._now() - self._desired[1] <= self.options['desired_timeout']:
            return self._desired[0]
        return self._model

    def yaw_sample(self, yaw):
        """Account one wrapped yaw sample [rad] (reader threads too: no ROS call here)."""
        configuration = self._model_configuration()
        if configuration is None:
            return
        psi, theta = configuration
        if self.last_sample is None:
            if self.options['zero_on_first']:
                self.monitor.zero(yaw, psi, theta)
            else:
                # Same turn as the model: phi of Eq. (6) is not confined to [-pi, pi).
                raw = self.monitor.measured_angle(yaw)
                turns = round((self.monitor.model_angle(psi, theta) - raw) / (2.0 * math.pi))
                self.monitor.zero_offset += 2.0 * math.pi * turns
        self.last_sample = self.monitor.update(yaw, psi, theta)
        now = self._now()
        if now - self._published_at >= 1.0 / self.options['publish_rate']:
            self._published_at = now
            self.publish_angle()

    def publish_angle(self):
        """Publish the latest measured angle, desired angle and statistics."""
        sample, stats = self.last_sample, self.monitor.stats
        if sample is None:
            return
        msg = EndEffectorAngle(
            measured=float(sample.measured), desired=float(sample.desired),
            error=float(sample.error), error_min=float(stats.minimum),
            error_max=float(stats.maximum), error_mean=float(stats.mean),
            samples=int(stats.count))
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = names.FRAME_END_EFFECTOR
        self.angle_pub.publish(msg)

    def destroy_node(self):
        """Stop the receive thread, close the serial / CAN reader."""
        receiver = getattr(self, 'receiver', None)   # None when the constructor failed
        if receiver is not None:
            receiver.stop()
        reader = getattr(self, '_reader', None)
        if reader is not None and hasattr(reader, 'close'):
            reader.close()
        return super().destroy_node()


def main(args=None):
    """Run the IMU listener node (``ros2 run cdpr_hw_can imu_listener_node``)."""
    return run_node(ImuListenerNode, 'imu_listener_node', args)


if __name__ == '__main__':
    sys.exit(main())
