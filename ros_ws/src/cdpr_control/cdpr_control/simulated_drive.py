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
The simulated robot behind the hardware interface: what "no hardware present" runs.

:class:`SimulatedDrive` puts :class:`cdpr_control.simulated_robot.SimulatedRobot`
(the plant, with the mismatch preset's parameters) behind
:class:`cdpr_control.hardware_interface.HardwareInterface`, and behaves like
servo drives with holding brakes:

- ``read``: encoder cable lengths (quantised), cable rates r_w theta_m_dot, and
  the torque applied in the last step as effort; always valid while the plant runs;
- ``write`` in :attr:`DriveMode.TORQUE`: one plant step under the torques
  (:meth:`SimulatedRobot.step`), as long as the whole periods since the last
  write: the world does not wait for a late loop (after a skipped cycle the last
  torque acts for two periods, as a drive without a new set point keeps it), up
  to :data:`MAX_STEP_PERIODS` periods, in steps of at most :data:`CHUNK_PERIODS`
  (beyond, the plant lags behind the loop's clock and ``lagged`` counts: the
  reference then runs ahead of the plant, which a real robot never sees; a cap of
  20 periods made a 25 ms stall of this virtual machine look like a 5 ms jump of
  the reference and trip the tension guard);
- ``write`` in HOLD, QUICK_STOP or DISABLED: the brakes hold the motors
  (:meth:`SimulatedRobot.hold_step`), the platform hangs on the cables, and the
  drives report the load torque the brakes carry, -r_w f_c (Eq. 59 at rest).

If the plant stops (it diverged, or the platform left the base cuboid:
:class:`~cdpr_control.simulated_robot.PlantStateError`) the drive is *failed*:
every later ``read`` and ``write`` returns ERROR, the controller faults on the
missing feedback, and :attr:`failure` says why.

Every ``snapshot_period`` seconds the ground-truth tensions and the IMU yaw are
copied into :attr:`snapshot` (one tuple, swapped whole) for the sim drive node
to publish at its own rate, off the loop thread.
"""

from cdpr_control.hardware_interface import DriveMode, HardwareInterface, ReturnType
from cdpr_control.simulated_robot import PlantStateError
import numpy as np

#: Longest time one write integrates, in loop periods (after skipped cycles; 1 s).
MAX_STEP_PERIODS = 1000
#: Longest single plant step, in loop periods (SimulatedRobot.step takes dt <= 0.1 s).
CHUNK_PERIODS = 100


class SimulatedDrive(HardwareInterface):
    """
    The plant as the loop's hardware (module docstring).

    Parameters
    ----------
    robot : SimulatedRobot
        The plant, at its start pose.
    snapshot_period : float
        Time between two snapshots of tensions and IMU yaw [s] (0: never).

    """

    def __init__(self, robot, snapshot_period=0.01):
        """Start with the brakes holding the start pose."""
        self.robot = robot
        self._r_w = np.asarray(robot.params.r_w, dtype=float)
        self._applied = np.array(robot.holding_torques, dtype=float)   # [N m]
        self._snapshot_period = float(snapshot_period)
        self._next_snapshot = -np.inf
        self.failure = ''
        self.snapshot = None      # (time [s], physical (12,), actuated (8,), imu yaw [rad])
        self.steps = 0
        self.lagged = 0           # writes later than MAX_STEP_PERIODS periods
        self._last_write = None   # loop time of the last write [s]

    def read(self, t, period, state):
        """Read the encoder lengths, cable rates and applied torques of the plant."""
        if self.failure:
            state.valid = False
            return ReturnType.ERROR
        robot = self.robot
        state.position[:] = robot.cable_lengths
        np.multiply(robot.motor_velocities, self._r_w, out=state.velocity)
        state.effort[:] = self._applied
        state.valid = True
        state.stamp = t
        return ReturnType.OK

    def write(self, t, period, torques, mode):
        """Step the plant under the torques, or with the brakes holding (module docstring)."""
        if self.failure:
            return ReturnType.ERROR
        robot = self.robot
        last, self._last_write = self._last_write, t
        # Whole periods since the last write (the deadlines lie on a grid of periods;
        # the jitter of a wake-up is not physical time to integrate).
        periods = 1 if last is None else max(1, int(round((t - last) / period)))
        if periods > MAX_STEP_PERIODS:
            self.lagged += 1
            periods = MAX_STEP_PERIODS
        dt = periods * period
        try:
            if mode == DriveMode.TORQUE:
                self._applied[:] = torques
            while periods > 0:      # one step per write but after a stall (~140 us / 0.1 s)
                chunk = min(periods, CHUNK_PERIODS)
                periods -= chunk
                if mode == DriveMode.TORQUE:
                    robot.step(self._applied, chunk * period)
                else:
                    # The brakes carry the cable load (-r_w f_c, Eq. 59 at rest), as in the
                    # offline stack; also the torque a drive reports while holding.
                    robot.hold_step(chunk * period)
            if mode != DriveMode.TORQUE:
                np.multiply(robot.actuated_tensions, -self._r_w, out=self._applied)
        except PlantStateError as error:
            self.failure = 'plant stopped: %s' % error
            return ReturnType.ERROR
        self.steps += 1
        if self._snapshot_period > 0.0 and t >= self._next_snapshot:
            following = self._next_snapshot + self._snapshot_period
            self._next_snapshot = following if following > t else t + self._snapshot_period
            self.snapshot = (t + dt, np.array(robot.tensions),
                             np.array(robot.actuated_tensions), float(robot.imu_yaw))
        return ReturnType.OK
