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

:class:`SimulatedDrive` puts :class:`cdpr_simulation.simulated_robot.SimulatedRobot`
(the plant, with the mismatch preset's parameters) behind
:class:`cdpr_hardware_interface.hardware_interface.HardwareInterface`, and behaves like
servo drives with holding brakes:

- ``read`` at loop time t: first the plant catches up with t under what the drives
  were last told (the world does not wait for a late loop: after a skipped cycle
  the last torque acts on, as a drive without a new set point keeps it, or the
  brakes hold), then the encoder cable lengths (quantised), cable rates
  r_w theta_m_dot, and the torque applied as effort; always valid while the plant
  runs;
- ``write`` in :attr:`DriveMode.TORQUE`: one plant step of one period under the
  torques (:meth:`SimulatedRobot.step`): the measurement of the next cycle sees it;
- ``write`` in HOLD, QUICK_STOP or DISABLED: the brakes hold the motors
  (:meth:`SimulatedRobot.hold_step`), the platform hangs on the cables, and the
  drives report the load torque the brakes carry, -r_w f_c (Eq. 59 at rest).

A catch-up integrates up to :data:`MAX_STEP_PERIODS` periods, in steps of at most
:data:`CHUNK_PERIODS`; beyond, the plant loses the rest of the time (``lagged``
counts it, the sim drive node warns): the reference then runs ahead of the plant,
which a real robot never sees. Both shortcuts were seen to trip the tension guard
on this virtual machine: a cap of 20 periods, and integrating the elapsed time at
the write under the *new* torque (the measurement of the cycle after a stall was
then stale by the stall, and the PID answered the reference's jump).

If the plant stops (it diverged, or the platform left the base cuboid:
:class:`~cdpr_simulation.simulated_robot.PlantStateError`) the drive is *failed*:
every later ``read`` and ``write`` returns ERROR, the controller faults on the
missing feedback, and :attr:`failure` says why.

Every ``snapshot_period`` seconds the ground-truth tensions and the IMU yaw are
copied into :attr:`snapshot` (one tuple, swapped whole) for the sim drive node
to publish at its own rate, off the loop thread.
"""

from cdpr_hardware_interface.hardware_interface import (applies_torque, DriveMode,
                                                        HardwareInterface, ReturnType)
from cdpr_simulation.simulated_robot import PlantStateError
import numpy as np

#: Longest catch-up of the plant, in loop periods (after skipped cycles; 1 s).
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
        self._mode = DriveMode.DISABLED     # what the drives were last told: brakes
        self._snapshot_period = float(snapshot_period)
        self._next_snapshot = -np.inf
        self.failure = ''
        self.snapshot = None      # (time [s], physical (12,), actuated (8,), imu yaw [rad])
        self.steps = 0
        self.lagged = 0           # catch-ups longer than MAX_STEP_PERIODS periods
        self._plant_time = None   # the loop time the plant's state belongs to [s]

    def read(self, t, period, state):
        """Catch the plant up with ``t``; read encoder lengths, cable rates, applied torques."""
        if self.failure or not self._catch_up(t, period):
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
        """Step the plant one period under the torques, or with the brakes holding."""
        if self.failure or not self._catch_up(t, period):   # (a write without a read)
            return ReturnType.ERROR
        self._mode = mode
        if applies_torque(mode):
            self._applied[:] = torques
        if not self._integrate(1, period):
            return ReturnType.ERROR
        self.steps += 1
        self._plant_time = t + period
        if self._snapshot_period > 0.0 and t >= self._next_snapshot:
            following = self._next_snapshot + self._snapshot_period
            self._next_snapshot = following if following > t else t + self._snapshot_period
            robot = self.robot
            self.snapshot = (self._plant_time, np.array(robot.tensions),
                             np.array(robot.actuated_tensions), float(robot.imu_yaw))
        return ReturnType.OK

    def _catch_up(self, t, period):
        """Integrate the whole periods from the plant's time to ``t``; False if it stopped."""
        if self._plant_time is None:
            self._plant_time = t
            return True
        # Whole periods: the deadlines lie on a grid of periods; the jitter of a
        # wake-up is not physical time to integrate.
        periods = int(round((t - self._plant_time) / period))
        if periods <= 0:
            return True
        if periods > MAX_STEP_PERIODS:
            self.lagged += 1
            periods = MAX_STEP_PERIODS
        self._plant_time = t
        return self._integrate(periods, period)

    def _integrate(self, periods, period):
        """Advance the plant under the last mode and torques; False (failed) if it stopped."""
        robot = self.robot
        try:
            while periods > 0:      # one step but after a stall (~140 us per 0.1 s)
                chunk = min(periods, CHUNK_PERIODS)
                periods -= chunk
                if applies_torque(self._mode):
                    robot.step(self._applied, chunk * period)
                else:
                    robot.hold_step(chunk * period)
            if not applies_torque(self._mode):
                # The brakes carry the cable load (-r_w f_c, Eq. 59 at rest), as in the
                # offline stack; also the torque a drive reports while holding.
                np.multiply(robot.actuated_tensions, -self._r_w, out=self._applied)
        except PlantStateError as error:
            self.failure = 'plant stopped: %s' % error
            return False
        return True
