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
Joint-space controller of the 8 actuated cable lengths at 1 kHz (Section 6).

Per cycle, in the states that track a reference:

    tau = clip_rate(clip(tau_ff + PID(P (l_d - l), P (l_dot_d - l_dot))))
    tau_ff = I_m / r_w l_ddot_d + K_c tanh(l_dot_d / v) + K_v / r_w l_dot_d - r_w f_ff

(Eq. 60; f_ff = feedforward tensions of the CableTrajectory, from the platform
dynamics and the tension distribution). P projects the error onto the lengths a
pose can produce, the range of dl/dq at the reference pose (``pid.error_projection:
range``, :mod:`cdpr_control.error_projection`): the 3 other components are geometric
inconsistency between model and robot, and feedback on them would only wind up
internal force; the tension feedforward holds them. ``none`` gives P = I.

The tension guard recomputes from the commanded torque the tension it implies for
the desired motion (Eq. 59) and faults outside [f_min - tol, f_max + tol] (below:
the cable would go slack; above: overload).

States (:class:`ControllerState`) and their output:

- IDLE: zero torque, drives disabled.
- HOLDING: PID around a fixed set point + gravity-holding torques -r_w f_static.
  After a stop it is *latched*: new trajectories are refused until :meth:`resume`.
- TRACKING: following a loaded CableTrajectory; at its end -> HOLDING at its end.
- STOPPING: the reference time slows down linearly to zero over ``stop_ramp_time``
  (the path is kept, so the reference stays in the workspace), while the tension
  feedforward blends into the static tensions of the point where it will come to
  rest; then -> HOLDING (latched).
- QUICK_STOP (e-stop): immediately the holding torques of the current reference
  pose without feedback (``estop_mode: hold``), or zero torque and a CiA 402 quick
  stop of the drives (``estop_mode: zero``). Leave with :meth:`reset` (-> IDLE).
- FAULT (feedback timeout, tension guard, bad measurement, bad time): the torque
  ramps from its last value to the holding torques of the reference pose over
  ``fault_ramp_time`` and stays there, without feedback (the feedback may be what
  failed). The ramp advances one period per cycle, whatever the clock says, so that
  a clock that stalls, steps back or jumps can neither freeze nor skip it. Leave
  with :meth:`reset` (-> IDLE).

Requests from other threads (:meth:`load`, :meth:`stop`, :meth:`estop`,
:meth:`resume`) are validated where they are made and queued;
:meth:`update` applies them between cycles, so a trajectory is swapped in
atomically. A request that the state no longer allows when it is applied (e.g. a
load overtaken by an e-stop) is dropped; the state and the events tell.
The requests refuse bad arguments with :class:`ControllerInputError` (a pose,
lengths or a trajectory that is not numbers of the right shape, not finite, or
out of the plausible range below) and :class:`ControllerStateError`; nothing
of :meth:`update` raises: its bad inputs are faults, never an exception inside
the loop.

Bad time and implausible measurements, and why the reaction is safe:

- Time. While engaged (HOLDING, TRACKING, STOPPING) the time ``t`` of
  :meth:`update` must be a real number that never decreases and advances by at
  most :data:`MAX_TIME_STEP` (50 ms, or the feedback timeout if longer) per cycle
  (the first cycle after :meth:`engage` takes any finite time). Anything else (not a
  number, NaN, +-inf, a step back, a jump ahead) is a fault, BAD_TIME, and the
  cycle runs at the last good time. The reference is never sampled at a bad
  time: stepping 0.5 s back while tracking used to move it 48 mm along the
  path in one cycle. A step ahead within the bound is a late loop: the robot
  moved on meanwhile under the last torque, so the reference follows the clock
  (on CAN the drives' own watchdog, 10 cycles, faults a stalled loop first). A
  longer jump is a clock step or a loop that ran blind for too long, so it is a
  fault rather than a reference that catches up in one step. In IDLE, FAULT and QUICK_STOP the time
  does not enter the output: any finite time is taken, a bad one ignored.
- Measurements. A new measurement must be two arrays of real numbers of shape
  (8,) (lists, dicts, text, ragged or object arrays that are not are refused),
  each cable length within ``[l_min - LENGTH_MARGIN, l_max + LENGTH_MARGIN]``
  of the RobotParams and each rate within ``+-RATE_BOUND`` (which also refuses
  NaN and +-inf): every axis on its own, so one cable at 1e308 m is caught.
  Anything else is a fault, BAD_MEASUREMENT, naming the cable. A stamp that is
  not a finite number or differs from ``t`` by more than the feedback timeout
  (either way) makes the measurement not new: it is extrapolated, then
  FEEDBACK_TIMEOUT.
- FAULT is the safe state of a cable robot: the command ramps continuously (no
  torque step) from its last value to the gravity-holding torques
  ``-r_w f_static`` of the pose the reference had reached, the torques that hold
  the platform at rest there with every cable tension from the tension
  distribution, within [f_min, f_max]: the cables stay taut and none is
  overloaded. No feedback enters the command, so the bad time or measurement
  cannot, and the reference does not move: nothing jumps. Measured, it does not
  hold every mode: without feedback the relative rotation theta of the two
  sub-platforms is not held by constant torques. After an e-stop with these torques
  (``estop_mode: hold``) at 0.5 m/s on the circle, the offline plant came to rest
  within 16 mm but 0.12 rad off in theta (``default`` mismatch). After a
  TENSION_LIMIT fault on the simulated CAN path, cable 2 paid out 125 mm and cable
  6 reeled in 132 mm within 0.2 s (0.30 rad). The drives' quick stop
  (``estop_mode: zero``) holds the lengths instead. Making FAULT end on the brakes is
  open work.

The arithmetic of a cycle (measurement check, reference sample, stop ramp, PID,
tension guard) runs in one compiled kernel, :func:`control_kernel.control_cycle`,
on buffers preallocated here (``reference_lengths``, ``torque``, ... are rows of
one work array); it is loaded (or compiled) in the constructor. The numpy
implementation of the same cycle is kept as its reference (``compiled=False``;
the tests run both side by side).
"""

import collections
import dataclasses
import enum
import functools
import math

from cdpr_control import control_kernel as ck
from cdpr_control.controller_config import ControllerConfig, ErrorProjection, EStopMode
from cdpr_control.error_projection import (identity_projectors, range_projectors,
                                           range_projectors_along)
from cdpr_control.feedforward import DriveFeedforward, holding_torques, holding_torques_batch
from cdpr_control.pid import Pid
from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_kinematics import drive_train
from cdpr_kinematics.jit import kernel_array
from cdpr_kinematics.validation import real, real_array
from cdpr_planning.cable_trajectory import CableTrajectory
import numpy as np

N_CABLES = 8
# Rows of the per-sample reference table built at load() (those of the kernel).
_LENGTH, _VELOCITY, _ACCELERATION, _TENSION, _FEEDFORWARD, _DRIVE = (
    ck.LENGTH, ck.VELOCITY, ck.ACCELERATION, ck.TENSION, ck.FEEDFORWARD, ck.DRIVE)
_ROWS = ck.REFERENCE_ROWS
_SHAPE = (8,)
#: Spacing of the precomputed holding torques along a trajectory [samples].
HOLD_STRIDE = 20
#: Poses per model call when the holding torques are precomputed.
HOLD_CHUNK = 8
#: Stand-in for the table of a trajectory while none was loaded.
_NO_TABLE = np.zeros((1, _ROWS, N_CABLES))
_NO_TABLE.setflags(write=False)
#: Stage of the reference in a cycle, besides the kernel's REF_* modes: the
#: reference ends in this cycle (end of the trajectory, end of a stop).
_FINISH = -1
#: _measurement_kind: the measurement was refused (the controller faulted).
_REFUSED = -1
#: dtype of a measurement that is copied without conversion.
_FLOAT = np.dtype(np.float64)
#: Margin of a plausible measured cable length around [l_min, l_max] of the
#: RobotParams [m]: some 20 times the trajectory start tolerance, beyond any
#: tracking error the tension guard lets pass and any homing offset, while a
#: length the cable cannot have (a sign flip, encoder counts read as metres,
#: 1e308) is caught on the cable where it occurs.
LENGTH_MARGIN = 0.1
#: Bound of a plausible measured cable rate |l_dot| [m/s]: 50 times the default
#: speed limit of a goal (0.2 m/s), about the top speed of the motors at the
#: winch radius (3200 rpm at r_w = 30 mm).
RATE_BOUND = 10.0
#: Largest step of the time from one cycle to the next while engaged [s] (at least
#: the feedback timeout). A late loop (the OS held the thread off for some ms) is a
#: step ahead that the robot lived through: it moved on under the last torque, so
#: the reference follows the clock. Stalls of up to 40 ms on the development VM
#: left the tracking within 0.4 mm; from about 60 ms the tension guard trips. A
#: longer step is not a late loop but a clock step, or a loop that ran blind for
#: too long: BAD_TIME.
MAX_TIME_STEP = 0.05


class ControllerState(enum.IntEnum):
    """States of the joint-space controller."""

    IDLE = 0
    HOLDING = 1
    TRACKING = 2
    STOPPING = 3
    QUICK_STOP = 4
    FAULT = 5


class ControllerEvent(enum.IntEnum):
    """Events that move the controller between states."""

    ENGAGE = 0
    START = 1              # a loaded trajectory starts
    TRAJECTORY_DONE = 2
    STOP = 3
    STOP_DONE = 4
    RESUME = 5
    ESTOP = 6
    FAULT = 7
    RESET = 8


class FaultKind(enum.IntEnum):
    """Why the controller faulted (see the module docstring)."""

    NONE = 0
    FEEDBACK_TIMEOUT = 1   # no new measurement for feedback_timeout_periods periods
    TENSION_LIMIT = 2      # the command implies a slack or overloaded cable (Eq. 59)
    BAD_MEASUREMENT = 3    # not numbers of shape (8,), or implausible on some axis
    BAD_TIME = 4           # time not finite, back, or ahead by more than MAX_TIME_STEP


S, E = ControllerState, ControllerEvent
#: (state, event) -> next state. A pair that is missing is refused.
TRANSITIONS = {
    (S.IDLE, E.ENGAGE): S.HOLDING,
    (S.HOLDING, E.START): S.TRACKING,
    (S.HOLDING, E.STOP): S.HOLDING,
    (S.HOLDING, E.RESUME): S.HOLDING,
    (S.TRACKING, E.TRAJECTORY_DONE): S.HOLDING,
    (S.TRACKING, E.STOP): S.STOPPING,
    (S.STOPPING, E.STOP_DONE): S.HOLDING,
    (S.STOPPING, E.STOP): S.STOPPING,
    (S.QUICK_STOP, E.RESET): S.IDLE,
    (S.FAULT, E.RESET): S.IDLE,
}
for _state in (S.HOLDING, S.TRACKING, S.STOPPING):
    TRANSITIONS[(_state, E.ESTOP)] = S.QUICK_STOP
    TRANSITIONS[(_state, E.FAULT)] = S.FAULT
TRANSITIONS[(S.IDLE, E.ESTOP)] = S.QUICK_STOP
TRANSITIONS[(S.QUICK_STOP, E.ESTOP)] = S.QUICK_STOP
TRANSITIONS[(S.FAULT, E.ESTOP)] = S.QUICK_STOP
#: States whose output depends on the time and on the measurement (they can fault).
_ENGAGED = frozenset(s for s, e in TRANSITIONS if e is E.FAULT)
del S, E, _state


class ControllerStateError(ValueError):
    """A request that the current state does not allow (e.g. load while tracking)."""


@dataclasses.dataclass(frozen=True, eq=False)
class PreparedMotion:
    """
    A trajectory with the tables the loop reads (:meth:`JointSpaceController.prepare`).

    Attributes
    ----------
    trajectory : CableTrajectory
        The motion.
    table : ndarray, shape (N, 6, 8)
        Per sample: lengths [m], rates [m/s], accelerations [m/s^2], tensions [N],
        feedforward torque and its drive-train part [N m] (Eq. 60).
    hold_table : ndarray, shape (N, 8) or None
        Gravity-holding torques along the path [N m] (None: a custom holding model).

    """

    trajectory: object
    table: np.ndarray
    hold_table: object


class ControllerInputError(ValueError):
    """A request with invalid arguments (shapes, non-finite values, rate mismatch)."""


@dataclasses.dataclass(frozen=True)
class EventRecord:
    """
    A state transition of the controller.

    Attributes
    ----------
    time : float
        Controller time [s].
    event : ControllerEvent
    previous, state : ControllerState
        State before and after.
    fault : FaultKind
        Fault kind (NONE unless event is FAULT).
    cable : int
        Index of the offending cable, -1 if none.
    message : str

    """

    time: float
    event: ControllerEvent
    previous: ControllerState
    state: ControllerState
    fault: FaultKind = FaultKind.NONE
    cable: int = -1
    message: str = ''


def _vector(name, value):
    return real_array(name, value, shape=_SHAPE, error=ControllerInputError)


def _as_time(value):
    # A time [s] as a float; NaN for anything that is not a real number (the
    # caller faults on it or ignores it, it never raises in the loop).
    if isinstance(value, float):
        return float(value)
    try:
        return real('time', value, ControllerInputError, finite=False)
    except ControllerInputError:
        return math.nan


def _start_blend(tau, duration):
    """
    Weight of the start offset at reference time ``tau`` and its tau-derivatives.

    ``w = 1 - s(x)``, ``s = 10 x^3 - 15 x^4 + 6 x^5`` (quintic: w, w' and w'' are
    continuous at both ends, so the reference and the feedforward do not jump),
    ``x = tau / duration`` in [0, 1]. Returns (w [1], w' [1/s], w'' [1/s^2]).
    """
    x = tau / duration
    w = 1.0 - x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    rate = -30.0 * x * x * (1.0 - x) * (1.0 - x) / duration
    acceleration = -60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (duration * duration)
    return w, rate, acceleration


def _describe(value):
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + '...'


class JointSpaceController:
    """
    PID + feedforward controller of the 8 actuated cable lengths.

    Parameters
    ----------
    params : RobotParams
        Model parameters (drive train, tension bounds).
    config : ControllerConfig, optional
        Gains and limits (default ``ControllerConfig()``).
    holding : callable, optional
        ``holding(q) -> torques (8,)`` gravity-holding torques at pose q [N m]
        (default: -r_w f_static from the model, :func:`feedforward.holding_torques`).
    compiled : bool, optional
        Run the arithmetic of a cycle in the compiled kernel (default) or in its
        numpy reference implementation (slower; for the tests).

    """

    def __init__(self, params, config=None, holding=None, compiled=True):
        """Allocate every buffer used by :meth:`update` and load the kernel."""
        self.params = params
        self.config = ControllerConfig() if config is None else config
        cfg = self.config
        self.period = cfg.period
        self._model_holding = holding is None
        self._holding = holding if holding is not None else (
            lambda q: holding_torques(q, params)[0])
        self.pid = Pid(N_CABLES, self.period, cfg.kp, cfg.ki, cfg.kd,
                       derivative_on=cfg.derivative_on,
                       derivative_filter_time=cfg.derivative_filter_time,
                       anti_windup=cfg.anti_windup, tracking_time=cfg.tracking_time,
                       integral_limit=cfg.integral_limit)
        self.drive = DriveFeedforward(params, cfg.friction_velocity)
        self.r_w = np.array(params.r_w, dtype=float)
        self.f_low = np.array(params.f_min, dtype=float) - cfg.tension_tolerance
        self.f_high = np.array(params.f_max, dtype=float) + cfg.tension_tolerance
        self._dtau = cfg.torque_rate_max * self.period
        # Buffers: the rows of one work array, in the kernel's layout.
        self._work = work = kernel_array(np.zeros((ck.WORK_ROWS, N_CABLES)))
        self.torque = work[ck.TORQUE]                    # output [N m]
        self._previous_torque = work[ck.PREVIOUS_TORQUE]
        # Reference of this cycle, one row per quantity (views below), so that a
        # trajectory sample is copied or interpolated at once.
        self._ref = work[:_ROWS]
        self.reference_lengths = self._ref[_LENGTH]           # [m]
        self.reference_velocities = self._ref[_VELOCITY]      # [m/s]
        self.reference_accelerations = self._ref[_ACCELERATION]  # [m/s^2]
        self.reference_tensions = self._ref[_TENSION]         # [N]
        self._feedforward = self._ref[_FEEDFORWARD]           # [N m]
        self._drive = self._ref[_DRIVE]                       # [N m]
        # Error projector P of the reference pose [1], shape (8, 8).
        self.projector = self._ref[ck.PROJECTOR:ck.PROJECTOR + N_CABLES]
        # Hold set point minus the first sample of the running trajectory [m]: blended
        # out over the start (blend time [s], 0 = none).
        self.start_offset = work[ck.START_OFFSET]
        self._blend_time = 0.0
        self._project = cfg.error_projection is ErrorProjection.RANGE
        self.implied_tensions = work[ck.IMPLIED]
        self.reference_pose = np.zeros(5)
        self._inv_r_w = 1.0 / self.r_w
        self._f_mid = 0.5 * (self.f_low + self.f_high)
        self._f_half = 0.5 * (self.f_high - self.f_low)
        self._measurement = work[ck.MEASURED_LENGTH:ck.MEASURED_VELOCITY + 1]
        self._table = _NO_TABLE
        self._hold_table = None
        self._index = 0
        self._last = 0
        self._rate = cfg.rate
        self._duration = 0.0
        self._error = work[ck.ERROR]
        self._error_rate = work[ck.ERROR_RATE]
        self._lower = work[ck.LOWER]
        self._upper = work[ck.UPPER]
        self._tmp = np.zeros(N_CABLES)
        self._lengths = self._measurement[0]
        self._velocities = self._measurement[1]
        self._hold_torque = np.zeros(N_CABLES)
        self._hold_lengths = np.zeros(N_CABLES)
        self._hold_tensions = work[ck.HOLD_TENSION]
        self._ramp_start = np.zeros(N_CABLES)
        self._timeout_window = cfg.feedback_timeout_periods * self.period
        # Plausible measurements: lengths within [l_min - LENGTH_MARGIN, l_max +
        # LENGTH_MARGIN], |rates| <= RATE_BOUND (the kernel checks every axis).
        self.length_low = np.array(params.l_min, dtype=float) - LENGTH_MARGIN
        self.length_high = np.array(params.l_max, dtype=float) + LENGTH_MARGIN
        # Largest step of the time from one cycle to the next while engaged [s].
        self._time_step = max(self._timeout_window, MAX_TIME_STEP)
        # Constants and settings of the kernel.
        self._constants = kernel_array(np.zeros((ck.CONSTANT_ROWS, N_CABLES)))
        self._constants[ck.INV_R_W] = self._inv_r_w
        self._constants[ck.R_W] = self.r_w
        self._constants[ck.F_MID] = self._f_mid
        self._constants[ck.F_HALF] = self._f_half
        self._constants[ck.INERTIA] = self.drive.inertia
        self._constants[ck.COULOMB] = self.drive.coulomb
        self._constants[ck.VISCOUS] = self.drive.viscous
        self._constants[ck.LENGTH_LOW] = self.length_low
        self._constants[ck.LENGTH_HIGH] = self.length_high
        self._settings = kernel_array(np.zeros(ck.SETTINGS))
        self._settings[ck.PERIOD] = self.period
        self._settings[ck.TORQUE_STEP] = self._dtau
        self._settings[ck.TORQUE_MAX] = cfg.torque_max
        self._settings[ck.STOP_RAMP_TIME] = cfg.stop_ramp_time
        self._settings[ck.FRICTION_VELOCITY] = self.drive.friction_velocity
        self._settings[ck.DRIVE_FEEDFORWARD] = float(cfg.drive_feedforward)
        self._settings[ck.TENSION_FEEDFORWARD] = float(cfg.tension_feedforward)
        self._settings[ck.RATE_BOUND] = RATE_BOUND
        self._settings[ck.PROJECT] = float(self._project)
        self.compiled = bool(compiled)
        if self.compiled:
            # Load (or compile) the kernels now, never inside the loop; then bind the
            # arrays that never change, so a cycle is a single call.
            ck.warm_up(N_CABLES)
            self._cycle = functools.partial(
                ck.control_cycle, work, self._constants, self._settings, self.pid.gains,
                self.pid.memory, self.pid.settings)
        else:
            self._cycle = self._cycle_numpy
        # State.
        self.state = ControllerState.IDLE
        self.fault = FaultKind.NONE
        self.stop_latched = False
        self.events = collections.deque(maxlen=256)
        self._requests = collections.deque()
        self._trajectory = None
        self._t0 = 0.0
        self._virtual_time = 0.0
        self._stop_end_time = 0.0
        self._stale = 0
        self._ramp_cycles = 0
        self.time = 0.0
        # Last time accepted by update; NaN: the next finite one is taken as it is
        # (a NaN fails every comparison of the time check).
        self._clock = math.nan

    # ----------------------------------------------------------------- requests
    def engage(self, pose, lengths):
        """
        IDLE -> HOLDING at the measured cable lengths and pose (call before the loop).

        Parameters
        ----------
        pose : array_like, shape (5,)
            Current pose (from FK) [m, m, m, rad, rad], for the holding torques.
        lengths : array_like, shape (8,)
            Measured cable lengths [m], the hold set point.

        Raises
        ------
        ControllerStateError
            Not IDLE.
        ControllerInputError
            Pose or lengths not finite real numbers of their shape, lengths outside
            the plausible range, or holding torques that are not.

        """
        if self.state is not ControllerState.IDLE:
            raise ControllerStateError('engage needs state IDLE, state is %s' % self.state.name)
        pose = real_array('pose', pose, shape=(5,), error=ControllerInputError)
        lengths = _vector('lengths', lengths)
        self._check_lengths('lengths', lengths)
        hold = _vector('holding torques', self._holding(pose))
        projector = self._projectors(pose[None])[0]
        self.pid.reset()
        self.reference_pose[:] = pose
        self._set_hold(lengths, hold, projector)
        self._previous_torque[:] = hold
        self.torque[:] = hold
        self._lengths[:] = lengths        # last measurement until the first update
        self._velocities[:] = 0.0
        self._stale = 0
        self.stop_latched = False
        self._clock = math.nan          # the first time after engage is taken as it is
        self._transition(ControllerEvent.ENGAGE)

    def _projectors(self, q, along=False):
        # Error projectors at the poses q (N, 5), shape (N, 8, 8): P of
        # error_projection (along a trajectory: exact every STRIDE samples), or the
        # identity when the projection is off.
        if not self._project:
            return identity_projectors(len(q))
        try:
            if along:
                return range_projectors_along(q, self.params)
            return range_projectors(q, self.params)
        except ValueError as error:
            raise ControllerInputError('no error projector at the pose: %s' % error) from None

    def _check_lengths(self, name, lengths):
        # Cable lengths [m], shape (8,) or (N, 8), within the plausible range.
        outside = (lengths < self.length_low) | (lengths > self.length_high)
        if outside.any():
            index = tuple(int(i) for i in np.argwhere(outside)[0])
            cable = index[-1]
            raise ControllerInputError(
                '%s: cable %d%s is %r m, outside the plausible [%.3f, %.3f] m '
                '(l_min - %g m, l_max + %g m)' % (
                    name, cable, ' at sample %d' % index[0] if len(index) > 1 else '',
                    float(lengths[index]), self.length_low[cable], self.length_high[cable],
                    LENGTH_MARGIN, LENGTH_MARGIN))

    def prepare(self, trajectory):
        """
        Return the :class:`PreparedMotion` of a trajectory: the tables the loop reads.

        A pure function of the trajectory and this controller's parameters and
        configuration (no state): the controller process builds it in a worker
        process (:mod:`cdpr_control.trajectory_preparation`), away from the loop.

        Raises
        ------
        ControllerInputError
            Not a CableTrajectory, its rate differs from the control rate, or its
            cable lengths or rates leave the plausible range of a measurement
            (tracking it would end in BAD_MEASUREMENT).

        """
        self._check_trajectory(trajectory)
        return PreparedMotion(trajectory, self._build_table(trajectory),
                              self._build_hold_table(trajectory))

    def _check_trajectory(self, trajectory):
        if not isinstance(trajectory, CableTrajectory):
            raise ControllerInputError('load needs a CableTrajectory, got %s'
                                       % type(trajectory).__name__)
        if abs(trajectory.rate - self.config.rate) > 1e-9 * self.config.rate:
            raise ControllerInputError('trajectory rate %g Hz differs from the control rate '
                                       '%g Hz' % (trajectory.rate, self.config.rate))
        self._check_lengths('trajectory', trajectory.lengths)
        speed = np.abs(trajectory.velocities).max(axis=0)
        if not np.all(speed <= RATE_BOUND):
            cable = int(np.argmax(speed))
            raise ControllerInputError('trajectory: cable %d moves at %r m/s, more than the '
                                       'plausible %g m/s' % (cable, speed[cable], RATE_BOUND))

    def _check_prepared(self, motion):
        # A PreparedMotion from elsewhere (pickled by the worker process): the tables
        # must be those the kernel reads (one signature: C-ordered float64).
        trajectory = motion.trajectory
        self._check_trajectory(trajectory)
        n = len(trajectory)
        for name, table, shape in (('table', motion.table, (n, _ROWS, N_CABLES)),
                                   ('hold_table', motion.hold_table, (n, N_CABLES))):
            if table is None and name == 'hold_table':
                continue                 # the holding torques come from the callable
            if not (isinstance(table, np.ndarray) and table.dtype == _FLOAT
                    and table.shape == shape and table.flags.c_contiguous):
                raise ControllerInputError(
                    'PreparedMotion.%s must be a C-ordered float64 array of shape %s, '
                    'got %s' % (name, shape, _describe(table) if not isinstance(
                        table, np.ndarray) else '%s %s' % (table.dtype, table.shape)))

    def load(self, motion):
        """
        Queue a motion; it starts at the next :meth:`update` (HOLDING only).

        Parameters
        ----------
        motion : CableTrajectory or PreparedMotion
            A trajectory (prepared here) or the result of :meth:`prepare`.

        Raises
        ------
        ControllerStateError
            Not HOLDING, stop latched, or a trajectory already queued.
        ControllerInputError
            Not a CableTrajectory (see :meth:`prepare`) or a PreparedMotion with
            tables of the wrong type or shape, or its start is farther than
            ``start_tolerance`` from the hold set point.

        """
        if not isinstance(motion, PreparedMotion):
            motion = self.prepare(motion)
        else:
            self._check_prepared(motion)
        trajectory = motion.trajectory
        if self.state is not ControllerState.HOLDING or self._requests:
            raise ControllerStateError('load needs state HOLDING with no pending request, '
                                       'state is %s' % self.state.name)
        if self.stop_latched:
            raise ControllerStateError('controller was stopped: call resume() first')
        offset = np.abs(trajectory.lengths[0] - self._hold_lengths)
        if np.max(offset) > self.config.start_tolerance:
            k = int(np.argmax(offset))
            raise ControllerInputError(
                'trajectory starts %.4f m away from the hold set point on cable %d '
                '(allowed %.4f m)' % (offset[k], k, self.config.start_tolerance))
        for table in (motion.table, motion.hold_table):
            if table is not None:
                table.setflags(write=False)    # as built (a pickled copy is writable)
        payload = (trajectory, motion.table, motion.hold_table)
        self._requests.append((ControllerEvent.START, payload))

    def _build_hold_table(self, traj):
        # Holding torques along the path, every HOLD_STRIDE samples, so that a stop
        # or a fault never runs the tension distribution inside a cycle.
        if not self._model_holding:
            return None
        index = np.unique(np.r_[np.arange(0, len(traj), HOLD_STRIDE), len(traj) - 1])
        # In chunks: each model call is one short C call, so a 1 kHz loop thread of
        # the same process gets the GIL between them (no multi-ms stall at load).
        torques = np.concatenate([
            holding_torques_batch(traj.q[index[i:i + HOLD_CHUNK]], self.params)[0]
            for i in range(0, len(index), HOLD_CHUNK)])
        torques = np.clip(torques, -self.config.torque_max, self.config.torque_max)
        full = torques[np.minimum(np.round(np.arange(len(traj)) / HOLD_STRIDE).astype(int),
                                  len(index) - 1)]
        full[-1] = torques[-1]
        full.setflags(write=False)
        return full

    def _build_table(self, traj):
        # Everything the loop needs per sample, computed once (vectorised, Eq. 60):
        # feedforward torque tau_ff and its drive-train part (for the tension guard).
        table = np.empty((len(traj), _ROWS, N_CABLES))
        table[:, _LENGTH] = traj.lengths
        table[:, _VELOCITY] = traj.velocities
        table[:, _ACCELERATION] = traj.accelerations
        table[:, _TENSION] = traj.tensions
        if self.config.drive_feedforward:
            table[:, _DRIVE] = drive_train.motor_torques(
                traj.velocities, traj.accelerations, np.zeros_like(traj.tensions),
                self.params, smoothing=self.config.friction_velocity)
        else:
            table[:, _DRIVE] = 0.0
        table[:, _FEEDFORWARD] = table[:, _DRIVE]
        if self.config.tension_feedforward:
            table[:, _FEEDFORWARD] -= self.r_w * traj.tensions
        table[:, ck.PROJECTOR:] = self._projectors(traj.q, along=True)
        table.setflags(write=False)
        return table

    def stop(self):
        """Request a stop: decelerate along the path and hold (latched until resume)."""
        self._requests.append((ControllerEvent.STOP, None))

    def estop(self):
        """Request an emergency stop (QUICK_STOP at the next cycle)."""
        self._requests.append((ControllerEvent.ESTOP, None))

    def resume(self):
        """Clear the stop latch (HOLDING only): trajectories are accepted again."""
        if self.state is not ControllerState.HOLDING:
            raise ControllerStateError('resume needs state HOLDING, state is %s'
                                       % self.state.name)
        self._requests.append((ControllerEvent.RESUME, None))

    def reset(self):
        """
        Leave FAULT or QUICK_STOP for IDLE now (then :meth:`engage` again).

        Applied at once, not queued, so that :meth:`engage` can follow directly; in
        those states a concurrent :meth:`update` only writes the output buffer, and
        the next cycle outputs the zero torque of IDLE.
        """
        if self.state not in (ControllerState.FAULT, ControllerState.QUICK_STOP):
            raise ControllerStateError('reset needs state FAULT or QUICK_STOP, state is %s'
                                       % self.state.name)
        self._requests.clear()
        self._apply_request(self.time, ControllerEvent.RESET, None)

    # -------------------------------------------------------------- properties
    @property
    def drive_mode(self):
        """Return the drive mode matching the state (ControlSamples.MODE_*)."""
        if self.state is ControllerState.IDLE:
            return DriveMode.DISABLED
        if self.state is ControllerState.QUICK_STOP and \
                self.config.estop_mode is EStopMode.ZERO:
            return DriveMode.QUICK_STOP
        return DriveMode.TORQUE

    @property
    def trajectory(self):
        """Return the CableTrajectory being tracked (or stopped along), else None."""
        return self._trajectory

    @property
    def progress(self):
        """Fraction of the current trajectory done [0, 1] (1 without a trajectory)."""
        traj = self._trajectory
        if traj is None or traj.duration <= 0.0:
            return 1.0
        return min(1.0, max(0.0, self._virtual_time / traj.duration))

    # ------------------------------------------------------------------ cycle
    def update(self, t, measured_lengths, measured_velocities, stamp=None):
        """
        Run one control cycle.

        Never raises on its inputs: what is wrong with them is a fault (see the
        module docstring), and the output stays finite.

        Parameters
        ----------
        t : float
            Controller time [s]: monotonic, at most :data:`MAX_TIME_STEP` after the
            last cycle's while engaged (else BAD_TIME).
        measured_lengths : ndarray, shape (8,) or None
            Cable lengths from the encoders [m]; None = no new measurement. Outside
            ``[l_min - LENGTH_MARGIN, l_max + LENGTH_MARGIN]``: BAD_MEASUREMENT.
        measured_velocities : ndarray, shape (8,) or None
            Cable rates [m/s]; beyond ``+-RATE_BOUND``: BAD_MEASUREMENT.
        stamp : float, optional
            Time of the measurement [s] (default t); more than
            ``feedback_timeout_periods`` periods away from t (older or newer), or
            not a finite number, counts as no new measurement.
            Without a new measurement the last one is extrapolated with its rate
            for up to ``feedback_timeout_periods`` periods, then FEEDBACK_TIMEOUT.

        Returns
        -------
        ndarray, shape (8,)
            Motor torques [N m]. The same buffer is returned every cycle: copy it to
            keep it.

        """
        # Time check (a NaN fails the comparison); the slow path faults if need be.
        clock = self._clock
        if type(t) is not float or not clock <= t <= clock + self._time_step:
            t = self._checked_time(t)
        self._clock = self.time = t
        while self._requests:
            event, payload = self._requests.popleft()
            self._apply_request(t, event, payload)
        state = self.state
        if state is ControllerState.IDLE:
            self.torque[:] = 0.0
            return self.torque
        if state is ControllerState.QUICK_STOP:
            return self.torque
        if state is ControllerState.FAULT:
            self._ramp_to_hold()
            return self.torque
        measure = self._measurement_kind(t, measured_lengths, measured_velocities, stamp)
        if measure == _REFUSED:
            self._ramp_to_hold()
            return self.torque
        # Where the reference of this cycle is on the trajectory's table (the kernel
        # copies or interpolates it).
        mode, k, frac, rate, virtual_time = ck.REF_HOLD, 0, 0.0, 1.0, 0.0
        blend = blend_rate = blend_acceleration = 0.0
        if state is ControllerState.TRACKING:
            virtual_time = t - self._t0
            k, frac, end = self._grid(virtual_time)
            mode = _FINISH if end else ck.REF_SAMPLE
        elif state is ControllerState.STOPPING:
            ramp = self.config.stop_ramp_time
            s = t - self._stop_t
            if s >= ramp or self._trajectory is None:
                mode = _FINISH
            else:
                rate = 1.0 - s / ramp                      # reference time rate 1 -> 0
                virtual_time = min(self._duration, self._stop_start + s - 0.5 * s * s / ramp)
                k, frac, _ = self._grid(virtual_time)
                mode = ck.REF_STOP
        if mode == _FINISH:
            # The reference ends in this cycle: the measurement is checked first (a
            # bad one is a fault, not the end of the motion), then the controller
            # holds at the end point and the cycle controls around it.
            if self._cycle(self._table, measure, ck.REF_HOLD, 0, 0.0, 1.0, False, 0.0, 0.0,
                           0.0) == ck.IMPLAUSIBLE:
                return self._bad_measurement(t)
            if measure == ck.MEASURED:
                self._stale = 0
            measure, mode = ck.NO_MEASUREMENT, ck.REF_HOLD
            if state is ControllerState.TRACKING:
                self._finish_trajectory()
            else:
                self._finish_stop()
        if mode != ck.REF_HOLD and virtual_time < self._blend_time:
            blend, blend_rate, blend_acceleration = _start_blend(virtual_time,
                                                                 self._blend_time)
        status = self._cycle(self._table, measure, mode, k, frac, rate, True, blend,
                             blend_rate, blend_acceleration)
        if status == ck.IMPLAUSIBLE:
            return self._bad_measurement(t)
        if measure == ck.MEASURED:
            self._stale = 0
        if mode != ck.REF_HOLD:
            self._index = k
            self._virtual_time = virtual_time
            if mode == ck.REF_STOP:
                self.reference_pose[:] = self._trajectory.q[k]
        if status >= 0:
            self._tension_fault(t, status)
        return self.torque

    def _checked_time(self, value):
        # Slow path of the time check of update: value is not a float, or not within
        # [clock, clock + time step]. Return the time the cycle runs at: value, or
        # the last good time after a BAD_TIME fault (or while not engaged).
        t = _as_time(value)
        clock = self._clock
        if clock <= t <= clock + self._time_step:
            return t                              # a numpy float or an int, in range
        finite = math.isfinite(t)
        engaged = self.state in _ENGAGED
        if finite and (not engaged or clock != clock):
            return t                              # not engaged, or first after engage
        if engaged:
            if not finite:
                message = 'controller time %s is not a finite number' % _describe(value)
            elif t < clock:
                message = 'controller time went back %.6g s, from %.9g s to %.9g s' % (
                    clock - t, clock, t)
            else:
                message = ('controller time jumped %.6g s ahead, from %.9g s to %.9g s, '
                           'more than the longest late cycle %.6g s'
                           % (t - clock, clock, t, self._time_step))
            self._fault(self.time, FaultKind.BAD_TIME, -1, message)
        return self.time

    def _measurement_kind(self, t, lengths, velocities, stamp):
        # Copy a new measurement of the right type and shape into the work array
        # (MEASURED), or count a missing one (EXTRAPOLATE); _REFUSED after a fault.
        fresh = lengths is not None and velocities is not None
        if fresh and stamp is not None:
            if type(stamp) is not float:
                stamp = _as_time(stamp)               # NaN if not a number: not fresh
            window = self._timeout_window
            fresh = -window <= t - stamp <= window
        if fresh:
            if type(lengths) is not np.ndarray or type(velocities) is not np.ndarray or \
                    lengths.dtype is not _FLOAT or velocities.dtype is not _FLOAT:
                # Lists, other dtypes, junk: converted, or a fault.
                try:
                    lengths = real_array('measured lengths', lengths, shape=_SHAPE,
                                         error=ControllerInputError, finite=False)
                    velocities = real_array('measured velocities', velocities,
                                            shape=_SHAPE, error=ControllerInputError,
                                            finite=False)
                except ControllerInputError as error:
                    self._fault(t, FaultKind.BAD_MEASUREMENT, -1, str(error))
                    return _REFUSED
            elif lengths.shape != _SHAPE or velocities.shape != _SHAPE:
                self._fault(t, FaultKind.BAD_MEASUREMENT, -1,
                            'measurement shapes %s, %s, expected (8,)'
                            % (lengths.shape, velocities.shape))
                return _REFUSED
            self._lengths[:] = lengths
            self._velocities[:] = velocities
            return ck.MEASURED
        self._stale += 1
        if self._stale > self.config.feedback_timeout_periods:
            self._fault(t, FaultKind.FEEDBACK_TIMEOUT, -1,
                        'no new measurement for %d periods' % self._stale)
            return _REFUSED
        # A few periods without a measurement: extrapolate the last one with its rate.
        return ck.EXTRAPOLATE

    def _bad_measurement(self, t):
        # The kernel found an implausible axis: name the first one.
        lengths, velocities = self._lengths, self._velocities
        low, high = self.length_low, self.length_high
        for i in range(N_CABLES):
            if not low[i] <= lengths[i] <= high[i]:
                message = ('measured length of cable %d is %r m, outside the plausible '
                           '[%.3f, %.3f] m' % (i, float(lengths[i]), low[i], high[i]))
                break
            if not abs(velocities[i]) <= RATE_BOUND:
                message = ('measured rate of cable %d is %r m/s, beyond the plausible '
                           '+-%g m/s' % (i, float(velocities[i]), RATE_BOUND))
                break
        else:                                   # not reached: the kernel's test is this
            i, message = -1, 'implausible measurement'
        self._fault(t, FaultKind.BAD_MEASUREMENT, i, message)
        self._ramp_to_hold()
        return self.torque

    def _apply_request(self, t, event, payload):
        key = (self.state, event)
        if key not in TRANSITIONS:
            return          # refused silently: e.g. STOP while IDLE
        if event is ControllerEvent.START:
            self._trajectory, self._table, self._hold_table = payload
            self._last = len(self._trajectory) - 1
            self._rate = self._trajectory.rate
            self._duration = self._trajectory.duration
            self._t0 = t
            self._virtual_time = 0.0
            # The set point may be off the first sample (within start_tolerance):
            # blend the offset out instead of stepping the reference.
            np.subtract(self._hold_lengths, self._trajectory.lengths[0], out=self.start_offset)
            self._blend_time = min(self.config.start_blend_time, self._duration)
            self._transition(event)
        elif event is ControllerEvent.STOP:
            if self.state is ControllerState.TRACKING:
                self._begin_stop(t)
            self.stop_latched = True
            self._transition(event)
        elif event is ControllerEvent.RESUME:
            self.stop_latched = False
            self._transition(event)
        elif event is ControllerEvent.RESET:
            self._transition(event)
            self.fault = FaultKind.NONE
            self._trajectory = None
            self.torque[:] = 0.0
            self._previous_torque[:] = 0.0
        elif event is ControllerEvent.ESTOP:
            if self.config.estop_mode is EStopMode.HOLD and self.state is not ControllerState.IDLE:
                self.torque[:] = self._event_holding()
            else:
                self.torque[:] = 0.0
            self._trajectory = None
            self._transition(event, message='emergency stop')

    def _transition(self, event, fault=FaultKind.NONE, cable=-1, message=''):
        previous = self.state
        self.state = TRANSITIONS[(previous, event)]
        self.events.append(EventRecord(self.time, event, previous, self.state, fault, cable,
                                       message))

    def _current_pose(self):
        # Pose of the reference (updated lazily: only events need it).
        if self._trajectory is not None and self.state is ControllerState.TRACKING:
            self.reference_pose[:] = self._trajectory.q[self._index]
        return self.reference_pose

    def _holding_at(self, k):
        # Holding torques at trajectory sample k (precomputed table or the callable).
        if self._hold_table is not None:
            return self._hold_table[k]
        return self._safe_holding(self._trajectory.q[k])

    def _event_holding(self):
        # Holding torques of the reference pose at an event (stop, e-stop, fault).
        self._current_pose()
        if self._trajectory is not None and self.state in (ControllerState.TRACKING,
                                                           ControllerState.STOPPING):
            return self._holding_at(self._index)
        return self._hold_torque.copy()

    def _fault(self, t, kind, cable, message):
        if (self.state, ControllerEvent.FAULT) not in TRANSITIONS:
            return
        self.fault = kind
        self._ramp_start[:] = self._previous_torque
        self._ramp_cycles = 0
        self._hold_torque[:] = self._event_holding()
        self._trajectory = None
        self._transition(ControllerEvent.FAULT, kind, cable, message)

    def _safe_holding(self, pose):
        torque = np.asarray(self._holding(pose), dtype=float)
        if torque.shape != (N_CABLES,) or not np.all(np.isfinite(torque)):
            return np.zeros(N_CABLES)
        return np.clip(torque, -self.config.torque_max, self.config.torque_max)

    def _set_hold(self, lengths, hold_torque, projector):
        self._hold_lengths[:] = lengths
        self._hold_torque[:] = hold_torque
        self._hold_tensions[:] = -hold_torque / self.r_w
        self._ref[:] = 0.0
        self.projector[:] = projector
        self.reference_lengths[:] = lengths
        self.reference_tensions[:] = self._hold_tensions
        self._feedforward[:] = hold_torque

    def _ramp_to_hold(self):
        # The torque of the n-th cycle since the fault: a linear ramp over
        # fault_ramp_time, one period per cycle (not the clock: it may be what failed).
        ramp = self.config.fault_ramp_time
        n = self._ramp_cycles
        self._ramp_cycles = n + 1
        alpha = 1.0 if ramp <= 0.0 else min(1.0, n * self.period / ramp)
        np.subtract(self._hold_torque, self._ramp_start, out=self.torque)
        self.torque *= alpha
        self.torque += self._ramp_start
        self._previous_torque[:] = self.torque

    def _grid(self, virtual_time):
        # The table row of the reference at virtual_time and the fraction of the way
        # to the next row (0.0: on the sample grid, or within 1e-6 of it); at or
        # beyond the end, the last row and end = True.
        x = virtual_time * self._rate
        if x < 0.0:
            # Not reached (the time never goes back while engaged), but the kernel
            # does not check bounds: a negative row would read outside the table.
            x = 0.0
        k = int(x)
        last = self._last
        if k >= last:
            return last, 0.0, True
        frac = x - k
        if frac < 1e-6:
            return k, 0.0, False
        if frac > 1.0 - 1e-6:
            return k + 1, 0.0, False
        return k, frac, False

    def _finish_trajectory(self):
        # The last sample is at rest: its feedforward tensions are static ones.
        traj = self._trajectory
        self._index = self._last
        self.reference_pose[:] = traj.q[-1]
        self._set_hold(traj.lengths[-1], -self.r_w * traj.tensions[-1],
                       self._table[-1, ck.PROJECTOR:])
        self._trajectory = None
        self._virtual_time = traj.duration
        self._transition(ControllerEvent.TRAJECTORY_DONE)

    def _begin_stop(self, t):
        traj = self._trajectory
        ramp = self.config.stop_ramp_time
        elapsed = t - self._t0
        self._stop_start = elapsed
        end = min(traj.duration, elapsed + 0.5 * ramp)
        k_end = min(len(traj) - 1, int(round(end * traj.rate)))
        self._stop_end_index = k_end
        self._hold_torque[:] = self._holding_at(k_end)
        self._hold_tensions[:] = -self._hold_torque / self.r_w
        self._stop_t = t

    def _finish_stop(self):
        traj = self._trajectory
        k = self._stop_end_index if traj is not None else 0
        if traj is not None:
            tau = k / traj.rate
            weight = _start_blend(tau, self._blend_time)[0] if tau < self._blend_time else 0.0
            lengths = traj.lengths[k] + weight * self.start_offset
        else:
            lengths = self.reference_lengths.copy()
        projector = self._table[k, ck.PROJECTOR:] if traj is not None else \
            self.projector.copy()
        if traj is not None:
            self.reference_pose[:] = traj.q[k]
        self._set_hold(lengths, self._hold_torque.copy(), projector)
        self._trajectory = None
        self._transition(ControllerEvent.STOP_DONE)

    def _tension_fault(self, t, k):
        self._fault(t, FaultKind.TENSION_LIMIT, k,
                    'commanded torque implies %.2f N on cable %d, allowed [%.2f, %.2f] N'
                    % (self.implied_tensions[k], k, self.f_low[k], self.f_high[k]))
        self._ramp_cycles = 1        # this cycle's torque is the ramp's start

    # ------------------------------------------------ numpy reference of the kernel
    def _cycle_numpy(self, table, measure, mode, k, frac, rate, control, blend, blend_rate,
                     blend_acceleration):
        # control_kernel.control_cycle with numpy operations on the same buffers.
        if measure == ck.MEASURED:
            # Plausible on every axis (a NaN fails every comparison).
            lengths = self._lengths
            if not ((lengths >= self.length_low).all() and (lengths <= self.length_high).all()
                    and (np.abs(self._velocities) <= RATE_BOUND).all()):
                return ck.IMPLAUSIBLE
        elif measure == ck.EXTRAPOLATE:
            np.multiply(self._velocities, self.period, out=self._tmp)
            self._lengths += self._tmp
        if not control:
            return ck.OK
        if mode != ck.REF_HOLD:
            # Reference: the table row or a linear interpolation between two rows.
            if frac == 0.0:
                self._ref[:] = table[k]
            else:
                np.subtract(table[k + 1], table[k], out=self._ref)
                self._ref *= frac
                self._ref += table[k]
            if blend != 0.0 or blend_rate != 0.0 or blend_acceleration != 0.0:
                self.reference_lengths += self.start_offset * blend
                self.reference_velocities += self.start_offset * blend_rate
                self.reference_accelerations += self.start_offset * blend_acceleration
                if mode == ck.REF_SAMPLE:
                    self._drive_feedforward_numpy()
        if mode == ck.REF_STOP:
            self._stop_ramp_numpy(rate)
        self._control_numpy()
        return self._tension_guard_numpy()

    def _stop_ramp_numpy(self, rate):
        ramp = self.config.stop_ramp_time
        # d/dt of l(tau(t)): l_dot tau_dot, l_ddot tau_dot^2 + l_dot tau_ddot.
        self.reference_accelerations *= rate * rate
        np.multiply(self.reference_velocities, -1.0 / ramp, out=self._tmp)
        self.reference_accelerations += self._tmp
        self.reference_velocities *= rate
        # Blend the tension feedforward into the static tensions at the rest point.
        self.reference_tensions *= rate
        np.multiply(self._hold_tensions, 1.0 - rate, out=self._tmp)
        self.reference_tensions += self._tmp
        # Feedforward of the time-scaled motion, Eq. (60).
        self._drive_feedforward_numpy()

    def _drive_feedforward_numpy(self):
        # Eq. (60) of the reference: drive-train part and the whole feedforward.
        cfg = self.config
        if cfg.drive_feedforward:
            self.drive.drive_torques(self.reference_velocities, self.reference_accelerations,
                                     self._drive)
        else:
            self._drive[:] = 0.0
        self._feedforward[:] = self._drive
        if cfg.tension_feedforward:
            np.multiply(self.r_w, self.reference_tensions, out=self._tmp)
            self._feedforward -= self._tmp

    def _control_numpy(self):
        cfg = self.config
        ff = self._feedforward
        np.subtract(self.reference_lengths, self._lengths, out=self._error)
        np.subtract(self.reference_velocities, self._velocities, out=self._error_rate)
        if self._project:
            # e_P = P e, e_dot_P = P e_dot; the integral kept in range(P).
            self._error[:] = self.projector @ self._error
            self._error_rate[:] = self.projector @ self._error_rate
            self.pid.integral[:] = self.projector @ self.pid.integral
        # Torque bound and torque-rate bound around the previous output.
        np.subtract(self._previous_torque, self._dtau, out=self._lower)
        np.maximum(self._lower, -cfg.torque_max, out=self._lower)
        np.add(self._previous_torque, self._dtau, out=self._upper)
        np.minimum(self._upper, cfg.torque_max, out=self._upper)
        self.pid.update(self._error, self._lengths, ff, self._lower, self._upper,
                        error_rate=self._error_rate, measurement_rate=self._velocities,
                        out=self.torque)
        self._previous_torque[:] = self.torque

    def _tension_guard_numpy(self):
        # Eq. (59): f = (I_m/r_w l_ddot + K_c sgn + K_v/r_w l_dot - tau) / r_w, with the
        # drive part of the desired motion (zero while holding).
        implied = self.implied_tensions
        np.subtract(self._drive, self.torque, out=implied)
        implied *= self._inv_r_w
        tmp = self._tmp
        np.subtract(implied, self._f_mid, out=tmp)
        np.abs(tmp, out=tmp)
        tmp -= self._f_half
        if tmp.max() > 0.0:
            return int(np.argmax(tmp))
        return ck.OK
