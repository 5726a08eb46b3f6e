# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
IMU listener node: the measured end-effector angle against the model (Eq. 6).

    ros2 run cdpr_hw_can imu_listener_node --ros-args --params-file robot.yaml \
        -p source:=topic -p input_topic:=/openzen/data

Sources (``source``):

- ``topic``: ``sensor_msgs/Imu`` on ``input_topic`` (the LP-Research OpenZen
  driver on the hardware, ``cdpr/imu`` of the simulated drive); subscribed
  BEST_EFFORT, which matches the driver's sensor-data QoS and reliable
  publishers alike;
- ``serial`` (LP-BUS stream) and ``can`` (CANopen-style TPDOs): read by the
  IMU cores of cdpr_hw_can on a reader thread (``serial_port`` / CAN config).

The yaw is taken from the quaternion, unwrapped (phi of Eq. 6 leaves
(-pi, pi] when eta > 1), corrected by ``yaw_offset`` (mounting) and, with
``zero_on_first``, aligned to the model's phi at the first sample. The model's
phi comes from the planner's desired pose while a motion runs, else from the
FK pose. ``cdpr/end_effector_angle`` (EndEffectorAngle) carries measured,
desired, error wrapped to (-pi, pi] and its running min/max/mean at
``publish_rate``.
"""

import math
import sys

from cdpr_hw_can import hw_conversions as conv
from cdpr_kinematics import names, ros_graph
from cdpr_kinematics.ros_parameters import (declare_options, declare_robot_parameters,
                                            OptionSpec)
from cdpr_msgs.msg import EndEffectorAngle, SchoenfliesPoseStamped
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import Imu

#: Options of the IMU listener node.
IMU_LISTENER_OPTIONS = (
    OptionSpec('source', 'topic', 'where the IMU data comes from',
               choices=('topic', 'serial', 'can')),
    OptionSpec('input_topic', names.TOPIC_IMU, 'sensor_msgs/Imu topic (source = topic)'),
    OptionSpec('serial_port', '/dev/ttyUSB0', 'LP-BUS serial port (source = serial)'),
    OptionSpec('baudrate', 921600, 'LP-BUS baud rate (source = serial)', 9600, 4000000),
    OptionSpec('publish_rate', 50.0, 'EndEffectorAngle rate [Hz]', 0.1, 1000.0),
    OptionSpec('yaw_offset', 0.0, 'mounting yaw of the IMU on the end-effector [rad]',
               -math.pi, math.pi),
    OptionSpec('zero_on_first', False, 'align the first sample to the model phi'),
    OptionSpec('desired_timeout', 0.5, 'desired pose older than this: use the FK pose [s]',
               0.01, 60.0),
)


def wrap(angle):
    """Return ``angle`` wrapped to (-pi, pi] [rad]."""
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


class AngleErrorStatistics:
    """Unwrapped measured angle and running error statistics (plain Python, no ROS)."""

    def __init__(self):
        """Start with no sample."""
        self.measured = None    # unwrapped [rad]
        self._last_raw = None
        self.count = 0
        self.minimum = math.inf
        self.maximum = -math.inf
        self._sum = 0.0

    def add_yaw(self, yaw):
        """Unwrap a new yaw in (-pi, pi] [rad]; return the continuous angle [rad]."""
        if self._last_raw is None:
            self.measured = yaw
        else:
            self.measured += wrap(yaw - self._last_raw)
        self._last_raw = yaw
        return self.measured

    def add_error(self, error):
        """Account one error sample [rad]."""
        self.count += 1
        self.minimum = min(self.minimum, error)
        self.maximum = max(self.maximum, error)
        self._sum += error

    @property
    def mean(self):
        """Mean error [rad] (0 before the first sample)."""
        return self._sum / self.count if self.count else 0.0


class ImuListenerNode(Node):
    """Thin shell: IMU yaw in, EndEffectorAngle (error vs Eq. 6) out."""

    def __init__(self, **kwargs):
        """Declare parameters, open the source, create handles."""
        super().__init__('imu_listener', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, IMU_LISTENER_OPTIONS)
        self.stats = AngleErrorStatistics()
        self._offset = self.options['yaw_offset']
        self._desired = None   # (phi [rad], receive time [s])
        self._model = None     # phi of the FK pose [rad]
        self._reader = None
        qos = ros_graph.qos_profile
        self.angle_pub = self.create_publisher(EndEffectorAngle, names.TOPIC_EE_ANGLE,
                                               qos('state'))
        self.create_subscription(SchoenfliesPoseStamped, names.TOPIC_DESIRED_POSE,
                                 self.desired_pose_callback, qos('state'))
        self.create_subscription(SchoenfliesPoseStamped, names.TOPIC_POSE,
                                 self.pose_callback, qos('state'))
        if self.options['source'] == 'topic':
            self.create_subscription(Imu, self.options['input_topic'], self.imu_callback,
                                     qos('sensor_in'))
        else:
            self._reader = self._open_reader()
        self.create_timer(1.0 / self.options['publish_rate'], self.publish_callback)

    def _open_reader(self):
        """Start the serial / CAN reader of the hardware cores (yaw samples -> add_yaw)."""
        if self.options['source'] == 'serial':
            module_name = 'cdpr_hw_can.lpbus'
        else:
            module_name = 'cdpr_hw_can.imu_can'
        try:
            module = __import__(module_name, fromlist=['open_yaw_reader'])
            return module.open_yaw_reader(self.options, self.yaw_sample)
        except (ImportError, AttributeError) as error:
            raise ValueError('source %r needs %s.open_yaw_reader(options, callback): %s'
                             % (self.options['source'], module_name, error)) from None

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def desired_pose_callback(self, msg):
        """Keep the model phi of the desired pose (Eq. 6, computed by the planner)."""
        self._desired = (float(msg.pose.phi), self._now())

    def pose_callback(self, msg):
        """Keep the model phi of the FK pose (used when no motion runs)."""
        self._model = float(msg.pose.phi)

    def imu_callback(self, msg):
        """Take the yaw of a sensor_msgs/Imu."""
        q = msg.orientation
        self.yaw_sample(conv.yaw_from_quaternion(q.x, q.y, q.z, q.w))

    def _model_phi(self):
        if self._desired is not None and \
                self._now() - self._desired[1] <= self.options['desired_timeout']:
            return self._desired[0]
        return self._model

    def yaw_sample(self, yaw):
        """Account one yaw sample [rad] (any thread: plain float updates)."""
        measured = self.stats.add_yaw(wrap(yaw - self._offset))
        desired = self._model_phi()
        if desired is None:
            return
        if self.stats.count == 0:
            if self.options['zero_on_first']:
                self._offset += measured - desired
                self.stats = AngleErrorStatistics()
                measured = self.stats.add_yaw(wrap(yaw - self._offset))
            else:
                # Same turn as the model: phi of Eq. (6) is not confined to (-pi, pi].
                turns = round((desired - measured) / (2.0 * math.pi))
                self.stats.measured += 2.0 * math.pi * turns
                measured = self.stats.measured
        self.stats.add_error(wrap(measured - desired))

    def publish_callback(self):
        """Publish the latest measured angle, desired angle and statistics."""
        stats = self.stats
        desired = self._model_phi()
        if stats.measured is None or desired is None or stats.count == 0:
            return
        msg = EndEffectorAngle(
            measured=float(stats.measured), desired=float(desired),
            error=float(wrap(stats.measured - desired)), error_min=float(stats.minimum),
            error_max=float(stats.maximum), error_mean=float(stats.mean),
            samples=int(stats.count))
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = names.FRAME_END_EFFECTOR
        self.angle_pub.publish(msg)

    def destroy_node(self):
        """Close the serial / CAN reader."""
        reader = getattr(self, '_reader', None)  # None also when the constructor failed
        if reader is not None and hasattr(reader, 'close'):
            reader.close()
        return super().destroy_node()


def main(args=None):
    """Run the IMU listener node (``ros2 run cdpr_hw_can imu_listener_node``)."""
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = ImuListenerNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:  # bad parameters: one clear line, exit 1
        print('imu_listener_node: %s' % error, file=sys.stderr)
        status = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
