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
The hardware boundary of the 1 kHz loop (ros2_control's ``SystemInterface``, reduced).

The control loop (:class:`cdpr_control.control_loop.ControlLoop`) calls, on its
real-time thread, once per cycle and in this order::

    hardware.read(t, period, state)           # drives -> state (position, velocity, effort)
    torque = controller.update(...)
    hardware.write(t, period, torque, mode)   # torque and drive mode -> drives

Both return :class:`ReturnType` and never block, allocate little and never raise
for a hardware problem: a lost drive, a bus error or a plant that left its
limits is ``ERROR`` (or a measurement marked invalid), which the controller sees
as missing feedback (FEEDBACK_TIMEOUT after a few cycles). Everything slow
(bring-up, homing, lifecycle transitions) is the business of the hardware's own
node, on the executor thread, never of the loop.

Implementations (found by name through the entry-point group
:data:`cdpr_control.hardware_plugins.HARDWARE_GROUP`):

- ``sim``: the simulated robot (:class:`cdpr_simulation.simulated_drive.SimulatedDrive`),
  node ``sim_drive`` of cdpr_hw_can;
- ``can``: the CiA 402 drives on SocketCAN (``cdpr_hw_can.can_hardware``), lifecycle
  node ``drive_bridge``.

The joint order is the paper's actuated cable order, Eq. (8)
(:data:`cdpr_common.names.JOINT_NAMES`). Units: m, m/s, N m, s.
"""

import abc
import enum

from cdpr_common import names
import numpy as np

N_JOINTS = len(names.JOINT_NAMES)


class ReturnType(enum.IntEnum):
    """Result of :meth:`HardwareInterface.read` / :meth:`HardwareInterface.write`."""

    OK = 0
    ERROR = 1


class DriveMode(enum.IntEnum):
    """What the drives are told each cycle (cdpr_msgs/ControlSamples MODE_*)."""

    TORQUE = 0        # apply the torque
    HOLD = 1          # hold the motors (brake)
    QUICK_STOP = 2    # CiA 402 quick stop
    DISABLED = 3      # controller not engaged: hold (brake), never free-wheel


def applies_torque(mode):
    """
    Return whether the drives apply the commanded torque in ``mode``: TORQUE only.

    The one statement of "brake outside TORQUE mode". In every other mode the
    winches are held, never free-wheeling: HOLD and DISABLED (controller not
    engaged) hold the motors with the holding brakes (CiA 402 disable
    operation), QUICK_STOP stops them (CiA 402 quick stop). A value that is no
    :class:`DriveMode` brakes too (fail-safe). A :class:`HardwareInterface`
    applies the ``torques`` of :meth:`HardwareInterface.write` if and only if
    this is True; the simulated drives then step the plant under them, and
    otherwise hold it (:meth:`cdpr_simulation.simulated_robot.SimulatedRobot.hold_step`).

    Parameters
    ----------
    mode : DriveMode or int
        The mode of this cycle (cdpr_msgs/ControlSamples MODE_*).

    Returns
    -------
    bool

    """
    return mode == DriveMode.TORQUE


class JointStateBuffer:
    """
    The measurement of one cycle, preallocated and filled in place by ``read``.

    Attributes
    ----------
    position : ndarray, shape (8,)
        Cable lengths from the encoders [m].
    velocity : ndarray, shape (8,)
        Cable rates [m/s].
    effort : ndarray, shape (8,)
        Motor torques the drives report (or apply) [N m].
    valid : bool
        Whether position and velocity are a measurement the controller may use
        (drives powered, homed and producing the commanded torque).
    stamp : float
        Time of the measurement [s], on the loop's clock.

    """

    __slots__ = ('position', 'velocity', 'effort', 'valid', 'stamp')

    def __init__(self):
        """Allocate the arrays (NaN: nothing measured yet)."""
        self.position = np.full(N_JOINTS, np.nan)
        self.velocity = np.full(N_JOINTS, np.nan)
        self.effort = np.zeros(N_JOINTS)
        self.valid = False
        self.stamp = 0.0


class HardwareInterface(abc.ABC):
    """What the loop needs of the drives; see the module docstring."""

    @abc.abstractmethod
    def read(self, t, period, state):
        """
        Fill ``state`` with the newest measurement (real-time thread).

        Parameters
        ----------
        t : float
            Loop time of this cycle [s] (monotonic clock).
        period : float
            Nominal loop period [s].
        state : JointStateBuffer
            Filled in place; ``state.valid`` False when there is no usable measurement.

        Returns
        -------
        ReturnType

        """

    @abc.abstractmethod
    def write(self, t, period, torques, mode):
        """
        Send this cycle's command (real-time thread).

        Parameters
        ----------
        t : float
            Loop time of this cycle [s].
        period : float
            Nominal loop period [s].
        torques : ndarray, shape (8,)
            Motor torques [N m] (Eq. 60's tau, positive pays cable out); applied
            only if :func:`applies_torque` (TORQUE), the brakes hold otherwise.
        mode : DriveMode
            What the drives do this cycle.

        Returns
        -------
        ReturnType

        """

    def loop_stopped(self):
        """Bring the drives to their safe state after the last cycle (default: nothing)."""
