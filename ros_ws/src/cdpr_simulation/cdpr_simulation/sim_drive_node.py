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
Simulated drive node: the simulated robot when no hardware is present.

Hardware backend ``sim`` of the controller process (entry point of group
``cdpr_control.hardware``)::

    ros2 run cdpr_control controller_node --ros-args -p hardware:=sim ...
    ros2 launch cdpr_bringup cdpr.launch.py sim:=true

The node ``/sim_drive`` lives in the controller's process: the loop thread
steps the plant through :attr:`SimDriveNode.hardware`
(:class:`cdpr_simulation.simulated_drive.SimulatedDrive`: torque -> plant step,
hold/quick stop/disabled -> holding brakes) once per control cycle, with no
message in between. The plant is
:class:`cdpr_simulation.simulated_robot.SimulatedRobot` with the plant/model
mismatch preset ``mismatch`` of simulation.yaml applied to the robot YAML's
parameters, homed at ``initial_pose`` with the model's inverse kinematics.

This node publishes what only a simulator knows, from snapshots the loop
leaves (:meth:`SimDriveNode.publish_jobs`, run by the controller's loop
publisher): the ground-truth ``cdpr/cable_tensions`` (estimated = false) at
``tension_rate`` and the simulated end-effector IMU on ``cdpr/imu``
(sensor_msgs/Imu, yaw with noise and bias) at ``imu_rate``, which the IMU
listener reads as it reads the real sensor's driver.

"""

from cdpr_common import names, ros_graph
from cdpr_common.ros_parameters import (declare_options, declare_robot_parameters,
                                        NodeParameterError, OptionSpec)
from cdpr_hardware_interface.loop_publisher import Job
from cdpr_hw_can import hw_conversions as conv
from cdpr_kinematics import inverse_kinematics
from cdpr_msgs.msg import CableTensions
from cdpr_simulation import simulation_config
from cdpr_simulation.simulated_drive import MAX_STEP_PERIODS, SimulatedDrive
from cdpr_simulation.simulated_robot import SimulatedRobot
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import Imu

#: Options of the simulated drive node.
SIM_DRIVE_OPTIONS = (
    OptionSpec('tension_rate', 100.0, 'ground-truth tension rate [Hz], 0 = off', 0.0, 1000.0),
    OptionSpec('imu_rate', 100.0, 'simulated IMU rate [Hz], 0 = off', 0.0, 1000.0),
    OptionSpec('mismatch', 'default', 'plant/model mismatch preset of simulation.yaml'),
    OptionSpec('simulation_config', '', 'simulation.yaml path ("" = the shipped one)'),
    OptionSpec('seed', 0, 'seed of the IMU noise and the mismatch signs', 0, 2 ** 31 - 1),
    OptionSpec('initial_pose', [0.0, 0.0, 0.0, 0.0, 1.5707963267948966],
               'start pose (x, y, z, psi, theta) [m, m, m, rad, rad], at rest'),
)


class SimDriveNode(Node):
    """The simulated robot as the loop's hardware, and its ground-truth topics."""

    def __init__(self, **kwargs):
        """Declare parameters, build the plant and its hardware interface, create handles."""
        super().__init__('sim_drive', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, SIM_DRIVE_OPTIONS)
        pose = np.asarray(self.options['initial_pose'], dtype=float)
        if pose.shape != (5,) or not np.all(np.isfinite(pose)):
            raise NodeParameterError('parameter initial_pose must be 5 finite doubles '
                                     '(x, y, z, psi, theta), got %s' % (pose.tolist(),))
        self.robot = self._build_robot(pose)
        rates = [rate for rate in (self.options['tension_rate'], self.options['imu_rate'])
                 if rate > 0.0]
        self.hardware = SimulatedDrive(self.robot,
                                       snapshot_period=1.0 / max(rates) if rates else 0.0)
        self._failure_reported = False
        self._lagged_reported = 0
        self._tension_msg = self._imu_msg = None     # reused messages
        qos = ros_graph.qos_profile
        self.tension_pub = self.create_publisher(CableTensions, names.TOPIC_CABLE_TENSIONS,
                                                 qos('state'))
        self.imu_pub = self.create_publisher(Imu, names.TOPIC_IMU, qos('state'))
        self.get_logger().info('simulated robot, mismatch %r, at %s'
                               % (self.options['mismatch'], pose.tolist()))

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

    def _stamp(self):
        return self.get_clock().now().to_msg()

    def _snapshot(self):
        """Return the newest snapshot of the loop (None before the first); report a failure."""
        if self.hardware.failure and not self._failure_reported:
            self._failure_reported = True
            self.get_logger().error('simulated robot stopped, the controller loses its '
                                    'feedback: %s' % self.hardware.failure)
        lagged = self.hardware.lagged
        if lagged != self._lagged_reported:
            self._lagged_reported = lagged
            self.get_logger().warning('the loop stalled for more than %d periods %d time(s): '
                                      'the simulated robot now lags the loop clock'
                                      % (MAX_STEP_PERIODS, lagged))
        return self.hardware.snapshot

    def publish_jobs(self):
        """
        Return this node's publishing jobs (:class:`cdpr_hardware_interface.loop_publisher.Job`).

        The controller process runs them in the loop thread's slack, one message
        at a time: the ground-truth tensions at ``tension_rate``, the IMU at
        ``imu_rate``. No timer of its own: each executor wake-up costs CPU.
        """
        jobs = []
        if self.options['tension_rate'] > 0.0:
            jobs.append(Job('tensions', self.publish_tensions, 1.0 / self.options['tension_rate']))
        if self.options['imu_rate'] > 0.0:
            jobs.append(Job('imu', self.publish_imu, 1.0 / self.options['imu_rate']))
        return jobs

    def publish_tensions(self):
        """Publish the ground-truth cable tensions of the newest snapshot."""
        snapshot = self._snapshot()
        if snapshot is None:
            return False
        self._tension_msg = conv.cable_tensions_msg(self._stamp(), snapshot[1], estimated=False,
                                                    out=self._tension_msg)
        self.tension_pub.publish(self._tension_msg)
        return True

    def publish_imu(self):
        """Publish the simulated end-effector IMU of the newest snapshot."""
        snapshot = self._snapshot()
        if snapshot is None:
            return False
        self._imu_msg = conv.imu_msg(self._stamp(), snapshot[3], names.FRAME_END_EFFECTOR,
                                     out=self._imu_msg)
        self.imu_pub.publish(self._imu_msg)
        return True
