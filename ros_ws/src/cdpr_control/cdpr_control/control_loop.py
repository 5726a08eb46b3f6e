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
One cycle of the 1 kHz loop: read the hardware, update the controller, write the hardware.

As ros2_control's controller manager does, in one process and on one thread
(:class:`cdpr_control.realtime_loop.RealtimeLoop`, or an executor timer in the
ROS-less tests), with no message and no executor callback inside the cycle::

    hardware.read(t, T, state)                      # cdpr_hardware_interface.hardware_interface
    tau = controller.update(t, l, l_dot, stamp)     # Eq. (60), JointSpaceController
    hardware.write(t, T, tau, mode)
    samples.record(...)                             # every cycle, for the publisher

A read that fails or marks its measurement invalid gives the controller no
measurement this cycle: it extrapolates for a few periods, then faults with
FEEDBACK_TIMEOUT (and holds). A write that fails is counted. Exceptions of the
hardware are not caught here: they stop the loop thread, which keeps them
(``RealtimeLoop.error``), and the node reports them; implementations of
:class:`~cdpr_hardware_interface.hardware_interface.HardwareInterface` return ERROR instead.

What crosses to the other threads: :attr:`samples` (every cycle, lock-free ring)
and the counters; requests to the controller go through its own queue.
"""

from cdpr_control.sample_ring import SampleRing
from cdpr_hardware_interface.hardware_interface import JointStateBuffer, ReturnType


class ControlLoop:
    """
    The controller and its hardware, cycled by one thread.

    Parameters
    ----------
    controller : JointSpaceController
        The controller (its ``period`` is the loop period).
    hardware : HardwareInterface
        The drives.
    capacity : int
        Cycles kept for the publisher (:class:`SampleRing`).

    """

    def __init__(self, controller, hardware, capacity=4096):
        """Allocate the measurement buffer and the sample ring."""
        self.controller = controller
        self.hardware = hardware
        self.period = float(controller.period)
        self.state = JointStateBuffer()
        self.samples = SampleRing(capacity)
        self.cycles = 0
        self.read_errors = 0
        self.write_errors = 0
        self.invalid_measurements = 0

    def cycle(self, t, lateness=0.0):
        """
        Run one cycle at loop time ``t`` [s].

        ``t`` is the cycle's deadline, on the grid of periods; ``lateness`` is how
        late the thread woke up for it [s].

        Returns
        -------
        ndarray, shape (8,)
            The torques written [N m] (the controller's buffer: copy to keep).

        """
        controller, hardware, state, period = self.controller, self.hardware, self.state, \
            self.period
        result = hardware.read(t, period, state)
        valid = result is ReturnType.OK and state.valid
        if valid:
            torque = controller.update(t, state.position, state.velocity, state.stamp)
        else:
            if result is ReturnType.OK:
                self.invalid_measurements += 1
            else:
                self.read_errors += 1
            torque = controller.update(t, None, None)
        mode = controller.drive_mode
        if hardware.write(t, period, torque, mode) is not ReturnType.OK:
            self.write_errors += 1
        self.samples.record(t, lateness, state.position, state.velocity, state.effort, torque,
                            controller.reference_lengths, int(mode), int(controller.state),
                            valid)
        self.cycles += 1
        return torque

    def stop(self):
        """Let the hardware bring the drives to their safe state (after the last cycle)."""
        self.hardware.loop_stopped()
