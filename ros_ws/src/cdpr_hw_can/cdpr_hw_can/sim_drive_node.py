# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Simulated drive node: the simulated robot behind the drive bridge's topics.

    ros2 run cdpr_hw_can sim_drive_node --ros-args --params-file robot.yaml \
        --params-file simulation.yaml

The plant (:class:`cdpr_control.simulated_robot.SimulatedRobot`, with the
plant/model mismatch preset ``mismatch`` of simulation.yaml applied to the
robot YAML's parameters) is stepped at ``rate`` (1 kHz) by a
:class:`cdpr_control.realtime_loop.RealtimeLoop` thread (``loop: thread``,
the default) or by an executor timer (``loop: timer``, deterministic: the
ROS-less tests). Per step it applies the newest ``cdpr/drive_command`` and
publishes ``cdpr/joint_states`` (position = cable length from the encoders
[m], velocity = r_w x motor rate [m/s], effort = applied motor torque [N m]).
At ``tension_rate`` it publishes the ground-truth ``cdpr/cable_tensions``
(estimated = false), at ``imu_rate`` the simulated end-effector IMU on
``cdpr/imu`` (sensor_msgs/Imu, yaw with noise and bias).

Drive modes, like a servo drive with a holding brake:

- MODE_TORQUE: the commanded torque is applied;
- MODE_HOLD, MODE_QUICK_STOP, MODE_DISABLED, and no valid command for
  ``command_timeout`` (watchdog, also before the first command): the motors
  are held at their angles (ideal brake,
  :meth:`cdpr_control.simulated_robot.SimulatedRobot.hold_step`, as in the
  offline stack), the platform hangs on the cables.
"""

import sys

from cdpr_control import simulation_config
from cdpr_control.realtime_loop import RealtimeLoop
from cdpr_control.simulated_robot import SimulatedRobot
from cdpr_hw_can import hw_conversions as conv
from cdpr_kinematics import inverse_kinematics, names, ros_graph
from cdpr_kinematics.kinematics_conversions import MessageConversionError
from cdpr_kinematics.node_runner import run_node
from cdpr_kinematics.ros_parameters import (declare_options, declare_robot_parameters,
                                            NodeParameterError, OptionSpec)
from cdpr_msgs.msg import CableTensions, DriveCommand
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

#: Options of the simulated drive node.
SIM_DRIVE_OPTIONS = (
    OptionSpec('rate', 1000.0, 'plant step and joint-state rate [Hz]', 100.0, 10000.0),
    OptionSpec('tension_rate', 100.0, 'ground-truth tension rate [Hz], 0 = off', 0.0, 1000.0),
    OptionSpec('imu_rate', 100.0, 'simulated IMU rate [Hz], 0 = off', 0.0, 1000.0),
    OptionSpec('mismatch', 'default', 'plant/model mismatch preset of simulation.yaml'),
    OptionSpec('simulation_config', '', 'simulation.yaml path ("" = the shipped one)'),
    OptionSpec('seed', 0, 'seed of the IMU noise and the mismatch signs', 0, 2 ** 31 - 1),
    OptionSpec('initial_pose', [0.0, 0.0, 0.0, 0.0, 1.5707963267948966],
               'start pose (x, y, z, psi, theta) [m, m, m, rad, rad], at rest'),
    OptionSpec('command_timeout', 0.02, 'hold the motors without a command for [s]',
               0.001, 10.0),
    OptionSpec('loop', 'thread', 'what steps the plant', choices=('thread', 'timer')),
    OptionSpec('realtime', True, 'try SCHED_FIFO + mlockall for the loop thread'),
)


class SimDriveNode(Node):
    """Thin shell over the simulated robot, with the drive bridge's topics."""

    def __init__(self, **kwargs):
        """Declare parameters, build the plant, create handles and the loop."""
        super().__init__('sim_drive', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, SIM_DRIVE_OPTIONS)
        pose = np.asarray(self.options['initial_pose'], dtype=float)
        if pose.shape != (5,) or not np.all(np.isfinite(pose)):
            raise NodeParameterError('parameter initial_pose must be 5 finite doubles '
                                     '(x, y, z, psi, theta), got %s' % (pose.tolist(),))
        self.robot = self._build_robot(pose)
        self.period = 1.0 / self.options['rate']
        self._command = None       # (torques (8,), mode, receive time [s]), swapped whole
        self._applied = np.zeros(8)
        self._steps = 0
        self._tension_every = self._decimation('tension_rate')
        self._imu_every = self._decimation('imu_rate')
        qos = ros_graph.qos_profile
        self.joint_pub = self.create_publisher(JointState, names.TOPIC_JOINT_STATES,
                                               qos('stream'))
        self.tension_pub = self.create_publisher(CableTensions, names.TOPIC_CABLE_TENSIONS,
                                                 qos('state'))
        self.imu_pub = self.create_publisher(Imu, names.TOPIC_IMU, qos('state'))
        self.create_subscription(DriveCommand, names.TOPIC_DRIVE_COMMAND,
                                 self.drive_command_callback, qos('stream'))
        self.loop = None
        self._publish_state()
        if self.options['loop'] == 'thread':
            self.loop = RealtimeLoop(self.loop_callback, period=self.period,
                                     realtime=self.options['realtime'],
                                     warn=self.get_logger().warning, name='cdpr_sim_drive')
            self.loop.start()
        else:
            self.create_timer(self.period, self.timer_callback)
        self.get_logger().info('simulated drive at %g Hz, mismatch %r'
                               % (self.options['rate'], self.options['mismatch']))

    def _build_robot(self, pose):
        path = self.options['simulation_config'] or None
        try:
            config = simulation_config.load_simulation_config(path)
            preset = config.presets.get(self.options['mismatch'])
            if preset is None:
                raise NodeParameterError('parameter mismatch = %r is not a preset of %s; '
                                         'known: %s' % (self.options['mismatch'],
                                                        path or 'simulation.yaml',
                                                        ', '.join(sorted(config.presets))))
            plant_params, plant_config = simulation_config.apply_mismatch(
                self.params, config.plant, preset, seed=self.options['seed'] + 1)
            # The encoders read the MODEL's cable lengths at the start pose, as after
            # homing there (the mismatch is then what the controller has to live with).
            home = inverse_kinematics.cable_lengths(pose, self.params)
            return SimulatedRobot(plant_params, plant_config, initial_pose=pose,
                                  seed=self.options['seed'], home_lengths=home)
        except NodeParameterError:
            raise
        except ValueError as error:
            raise NodeParameterError('simulated robot: %s' % error) from None

    def _decimation(self, key):
        rate = self.options[key]
        if rate <= 0.0:
            return 0
        return max(1, int(round(self.options['rate'] / rate)))

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def drive_command_callback(self, msg):
        """Swap in the newest command (malformed ones are dropped: the watchdog holds)."""
        try:
            _, mode, torques = conv.drive_command_arrays(msg)
        except MessageConversionError as error:
            self.get_logger().warning('dropped drive command: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        self._command = (torques, mode, self._now())

    # ---------------------------------------------------------------- loop
    def timer_callback(self):
        """Run one plant step from an executor timer (``loop: timer``)."""
        self.step_once()

    def loop_callback(self, t, deadline):
        """Run one plant step on the RealtimeLoop thread (``loop: thread``)."""
        self.step_once()

    def step_once(self):
        """Apply the newest command (or hold), step the plant, publish."""
        command = self._command
        now = self._now()
        torque_mode = (command is not None and command[1] == DriveCommand.MODE_TORQUE
                       and now - command[2] <= self.options['command_timeout'])
        if torque_mode:
            self._applied[:] = command[0]
            self.robot.step(self._applied, self.period)
        else:
            if command is None and not self.robot.braked:
                self._applied[:] = self.robot.holding_torques
            # Brake: the motors stay at their angles, the platform hangs on the cables.
            self.robot.hold_step(self.period, self._applied)
        self._steps += 1
        self._publish_state()

    def _publish_state(self):
        stamp = self.get_clock().now().to_msg()
        velocities = np.asarray(self.robot.motor_velocities) * np.asarray(self.params.r_w)
        self.joint_pub.publish(conv.joint_state_msg(stamp, self.robot.cable_lengths,
                                                    velocities, self._applied))
        if self._tension_every and self._steps % self._tension_every == 0:
            self.tension_pub.publish(conv.cable_tensions_msg(stamp, self.robot.tensions,
                                                             estimated=False))
        if self._imu_every and self._steps % self._imu_every == 0:
            self.imu_pub.publish(conv.imu_msg(stamp, self.robot.imu_yaw,
                                              names.FRAME_END_EFFECTOR))

    def destroy_node(self):
        """Stop the loop thread before the node's handles go away."""
        loop = getattr(self, 'loop', None)  # None also when the constructor failed
        if loop is not None:
            loop.stop()
        return super().destroy_node()


def main(args=None):
    """Run the simulated drive node (``ros2 run cdpr_hw_can sim_drive_node``)."""
    return run_node(SimDriveNode, 'sim_drive_node', args)


if __name__ == '__main__':
    sys.exit(main())
