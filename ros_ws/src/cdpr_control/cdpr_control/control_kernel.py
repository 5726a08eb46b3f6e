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
Compiled control cycle of the joint-space controller (:mod:`cdpr_control.controller`).

One cycle of the 1 kHz loop is some 300 floating-point operations on the 8
actuated cables; done with numpy, each of its ~40 array operations costs 1 to
3 us of call overhead, the whole cycle ~100 us (median) on a slow 2-core PC.
These kernels do the arithmetic of a cycle in one compiled call (~10 us for
the whole ``update``, most of it Python and call overhead), with the settings of
:func:`cdpr_kinematics.jit.loop_kernel` (``cache=True``, the GIL held: they run on
the loop thread; numpy error model, no ``fastmath``: IEEE arithmetic in the order
written).

Per cycle, in the states that track a reference (:func:`control_cycle`):

1. measurement: check that the new one is plausible (every length within
   ``[LENGTH_LOW, LENGTH_HIGH]``, every rate within ``+-RATE_BOUND``; NaN fails
   both comparisons), or extrapolate the last one with its rate, ``l += l_dot T``;
2. reference: a row of the trajectory's table or a linear interpolation
   between two rows, plus the start offset times the blend weight w(tau) while
   a trajectory starts (a set point off the first sample by up to the start
   tolerance is blended out, never stepped); while stopping, scaled to the
   slowed-down reference time tau(t) (``d/dt l(tau) = l_dot tau_dot``,
   ``l_ddot tau_dot^2 + l_dot tau_ddot``) with the tension feedforward blended
   into the static tensions of the rest point, and the feedforward of Eq. (60)
   recomputed;
3. control, Eq. (60):
   ``tau = clip_rate(clip(tau_ff + PID(P (l_d - l), P (l_dot_d - l_dot))))``, the
   bounds tightened around the previous output by the torque-rate limit
   (:func:`pid_step`); P projects onto the lengths a pose can produce (rows
   PROJECTOR of the reference, :mod:`cdpr_control.error_projection`; the
   identity when the projection is off), and the integral is projected with it;
4. tension guard, Eq. (59): ``f = (I_m/r_w l_ddot + K_c sgn + K_v/r_w l_dot - tau) / r_w``
   must lie within ``[f_min - tol, f_max + tol]``.

The state machine, the events and their messages stay in Python; a kernel
returns a status code and the caller acts on it. The kernels mirror the
numpy reference implementation (``Pid.update`` and the controller's
``compiled=False`` path) operation by operation, in the same order, so that
both give the same results to rounding; the tests compare them.

The arrays are preallocated by their owners and passed every cycle, packed
into a few 2-D arrays whose rows are named by the constants below (one column
per cable). Every kernel has exactly one signature: C-ordered writable
float64 arrays (:func:`cdpr_kinematics.jit.kernel_array`), the read-only
C-ordered trajectory table, Python ints, floats and bools.
:func:`warm_up` compiles (or loads) them on scratch buffers; the controller
calls it in its constructor, so that no compilation ever happens in the loop.
"""

import math
import time

from cdpr_kinematics.jit import kernel_array, loop_kernel
import numpy as np

__all__ = ['control_cycle', 'pid_step', 'warm_up']

# Rows of the controller's work array, shape (WORK_ROWS, n).
#: Reference of the cycle, in the row order of the trajectory table: l_d [m],
#: l_dot_d [m/s], l_ddot_d [m/s^2], f_ff [N], tau_ff [N m] (Eq. 60) and its
#: drive-train part I_m/r_w l_ddot + K_c tanh(l_dot/v) + K_v/r_w l_dot [N m];
#: then the 8 rows of the error projector P onto the range of dl/dq at the
#: reference pose [1] (:mod:`cdpr_control.error_projection`).
LENGTH, VELOCITY, ACCELERATION, TENSION, FEEDFORWARD, DRIVE = range(6)
PROJECTOR = 6
REFERENCE_ROWS = PROJECTOR + 8
#: Measured cable lengths [m] and rates [m/s].
MEASURED_LENGTH, MEASURED_VELOCITY = 14, 15
#: Output torque and that of the previous cycle [N m].
TORQUE, PREVIOUS_TORQUE = 16, 17
#: PID inputs: e = P (l_d - l) [m], e_dot = P (l_dot_d - l_dot) [m/s], saturation
#: bounds of the cycle [N m].
ERROR, ERROR_RATE, LOWER, UPPER = 18, 19, 20, 21
#: Tensions implied by the command (Eq. 59) [N] and static tensions of the rest point [N].
IMPLIED, HOLD_TENSION = 22, 23
#: Work rows (the unsaturated PID output; the error and its rate before the projection).
SCRATCH, RAW_ERROR, RAW_ERROR_RATE = 24, 25, 26
#: Offset of the hold set point from the trajectory's first sample [m], blended out
#: at the start of a trajectory (``l_d = l(tau) + offset w(tau)``).
START_OFFSET = 27
WORK_ROWS = 28

# Rows of the controller's constant array, shape (CONSTANT_ROWS, n).
#: 1 / r_w [1/m], r_w [m], centre and half width of [f_min - tol, f_max + tol] [N],
#: I_m / r_w [kg m], K_c [N m], K_v / r_w [N s], and the plausible range of a
#: measured cable length [LENGTH_LOW, LENGTH_HIGH] [m].
INV_R_W, R_W, F_MID, F_HALF, INERTIA, COULOMB, VISCOUS = range(7)
LENGTH_LOW, LENGTH_HIGH = 7, 8
CONSTANT_ROWS = 9

# Slots of the controller's settings vector, shape (SETTINGS,).
#: Control period T [s], largest torque step per cycle [N m], torque bound [N m],
#: stop ramp time [s], v_eps of tanh(l_dot / v_eps) [m/s], the feedforward
#: switches (1.0 = on, 0.0 = off), the bound of a plausible measured |l_dot| [m/s]
#: and the switch of the error projection (1.0: the PID acts on P e; 0.0: on e).
PERIOD, TORQUE_STEP, TORQUE_MAX, STOP_RAMP_TIME, FRICTION_VELOCITY = range(5)
DRIVE_FEEDFORWARD, TENSION_FEEDFORWARD, RATE_BOUND, PROJECT = 5, 6, 7, 8
SETTINGS = 9

# Rows of the PID gains, shape (GAIN_ROWS, n): kp, ki dt, kd, bound of |I|.
KP, KI_DT, KD, INTEGRAL_LIMIT = range(4)
GAIN_ROWS = 4
# Rows of the PID memory, shape (MEMORY_ROWS, n): I, filtered d, previous signal.
INTEGRAL, DERIVATIVE, PREVIOUS = range(3)
MEMORY_ROWS = 3
# Slots of the PID settings, shape (PID_SETTINGS,): filter gain dt / (T_f + dt),
# dt [s], dt / T_t, sign of the differentiated signal (+1 error, -1 measurement),
# 1.0 for conditional integration (else back-calculation).
PID_ALPHA, PID_DT, PID_TRACKING, PID_SIGN, PID_CONDITIONAL = range(5)
PID_SETTINGS = 5

#: Measurement of the cycle: none (already used), a new one in the work array, or
#: none new (extrapolate the last one).
NO_MEASUREMENT, MEASURED, EXTRAPOLATE = range(3)
#: Reference of the cycle: the one in the work array (holding), a table sample,
#: a table sample on the stop ramp.
REF_HOLD, REF_SAMPLE, REF_STOP = range(3)
#: Status of :func:`control_cycle` (a value >= 0 is the cable that violates the
#: tension guard). IMPLAUSIBLE: the measurement is NaN, infinite or out of its
#: plausible range (NON_FINITE is its former name).
OK, IMPLAUSIBLE = -1, -2
NON_FINITE = IMPLAUSIBLE


@loop_kernel
def _maximum(a, b):
    # np.maximum: NaN propagates.
    return a if (a >= b or a != a) else b


@loop_kernel
def _minimum(a, b):
    # np.minimum: NaN propagates.
    return a if (a <= b or a != a) else b


@loop_kernel
def _clip(x, lower, upper):
    # np.clip = min(max(x, lower), upper), NaN propagating as in numpy.
    y = x if (x != x or x > lower) else lower
    return y if (y != y or y < upper) else upper


@loop_kernel
def pid_step(gains, memory, settings, error, measurement, error_rate, measurement_rate,
             use_rate, have_previous, bias, lower, upper, out, scratch):
    """
    Run one step of the PID with anti-windup (the compiled ``Pid.update``).

    Per axis, with the error e and the bias b (the feedforward):
    ``u = b + kp e + I + kd d`` and ``u_sat = clip(u, lower, upper)``; d is the
    filtered derivative of e (or of -y), ``d += alpha (raw - d)``; I integrates
    ``ki e dt`` with conditional integration or back-calculation
    (see :mod:`cdpr_control.pid`) and is clamped to ``+-integral_limit``.

    Parameters
    ----------
    gains : ndarray, shape (GAIN_ROWS, n)
        Rows KP, KI_DT, KD, INTEGRAL_LIMIT [output per error, per error, per
        error/s, output units].
    memory : ndarray, shape (MEMORY_ROWS, n)
        Rows INTEGRAL, DERIVATIVE, PREVIOUS, updated in place.
    settings : ndarray, shape (PID_SETTINGS,)
        PID_ALPHA, PID_DT [s], PID_TRACKING, PID_SIGN, PID_CONDITIONAL.
    error, measurement : ndarray, shape (n,)
        e = r - y and y.
    error_rate, measurement_rate : ndarray, shape (n,)
        de/dt and dy/dt; the one of the differentiated signal is used if
        ``use_rate``, else a backward difference of the signal.
    use_rate, have_previous : bool
        Whether the rate is given; whether PREVIOUS holds last step's signal.
    bias, lower, upper : ndarray, shape (n,)
        Feedforward added before saturation and the saturation bounds.
    out : ndarray, shape (n,)
        Output: the saturated output u_sat.
    scratch : ndarray, shape (n,)
        Work array (receives the unsaturated output u).

    Returns
    -------
    bool
        The new ``have_previous``: True after a backward difference, False when
        the rate was given.

    """
    n = out.shape[0]
    alpha = settings[PID_ALPHA]
    sign = settings[PID_SIGN]
    if sign > 0.0:
        signal, rate = error, error_rate
    else:
        signal, rate = measurement, measurement_rate
    scale = sign / settings[PID_DT]
    saturated = False
    for i in range(n):
        d = memory[DERIVATIVE, i]
        # Raw derivative of e (or of -y): the given rate, else a backward difference.
        if use_rate:
            if sign > 0.0:
                diff = rate[i] - d
            else:
                diff = -(rate[i] + d)
        else:
            raw = (signal[i] - memory[PREVIOUS, i]) * scale if have_previous else 0.0
            memory[PREVIOUS, i] = signal[i]
            diff = raw - d
        # First-order filter, backward Euler: d += alpha (raw - d).
        d = d + diff * alpha
        memory[DERIVATIVE, i] = d
        # Unsaturated output u = b + kp e + I + kd d, and u_sat.
        u = gains[KP, i] * error[i]
        u = u + memory[INTEGRAL, i]
        u = u + gains[KD, i] * d
        u = u + bias[i]
        u_sat = _clip(u, lower[i], upper[i])
        scratch[i] = u
        out[i] = u_sat
        if u_sat != u:
            saturated = True
    conditional = settings[PID_CONDITIONAL] != 0.0
    correction = settings[PID_TRACKING]
    for i in range(n):
        step = gains[KI_DT, i] * error[i]                  # ki e dt
        integral = memory[INTEGRAL, i]
        if not saturated:
            # Not saturated: plain integration.
            integral = integral + step
        elif conditional:
            # Saturated: no integration on the axes pushed further into saturation.
            u = scratch[i]
            if (u > upper[i] and error[i] > 0.0) or (u < lower[i] and error[i] < 0.0):
                step = 0.0
            integral = integral + step
        else:
            # Back-calculation: c = (u_sat - u) dt / T_t bleeds I towards zero but
            # never through it.
            c = (out[i] - scratch[i]) * correction
            integral = integral + step
            bleed = integral
            integral = integral + c
            if bleed * integral < 0.0 and c != 0.0:
                integral = 0.0
        limit = gains[INTEGRAL_LIMIT, i]
        memory[INTEGRAL, i] = _clip(integral, -limit, limit)
    return not use_rate


@loop_kernel
def _drive_feedforward(work, constants, settings, i):
    # Eq. (60) of the reference of cable i: the drive-train part into DRIVE, the
    # whole feedforward into FEEDFORWARD.
    velocity = work[VELOCITY, i]
    drive = 0.0
    if settings[DRIVE_FEEDFORWARD] != 0.0:
        drive = constants[INERTIA, i] * work[ACCELERATION, i]
        drive = drive + math.tanh(velocity / settings[FRICTION_VELOCITY]) \
            * constants[COULOMB, i]
        drive = drive + constants[VISCOUS, i] * velocity
    work[DRIVE, i] = drive
    if settings[TENSION_FEEDFORWARD] != 0.0:
        drive = drive - constants[R_W, i] * work[TENSION, i]
    work[FEEDFORWARD, i] = drive


@loop_kernel
def control_cycle(work, constants, settings, gains, memory, pid_settings, table, measure,
                  mode, k, frac, rate, control, blend, blend_rate, blend_acceleration):
    """
    Run the arithmetic of one control cycle of the joint-space controller.

    Parameters
    ----------
    work : ndarray, shape (WORK_ROWS, n)
        The controller's state and buffers (rows LENGTH ... SCRATCH), updated in
        place: the reference rows (REF_SAMPLE, REF_STOP), MEASURED_LENGTH
        (EXTRAPOLATE), and with ``control`` ERROR, ERROR_RATE, LOWER, UPPER,
        TORQUE, PREVIOUS_TORQUE, IMPLIED and SCRATCH. MEASURED_LENGTH and
        MEASURED_VELOCITY hold the measurement [m, m/s]; HOLD_TENSION the static
        tensions of the rest point of a stop [N].
    constants : ndarray, shape (CONSTANT_ROWS, n)
        Rows INV_R_W [1/m], R_W [m], F_MID, F_HALF [N], INERTIA [kg m],
        COULOMB [N m], VISCOUS [N s], LENGTH_LOW, LENGTH_HIGH [m].
    settings : ndarray, shape (SETTINGS,)
        PERIOD [s], TORQUE_STEP [N m], TORQUE_MAX [N m], STOP_RAMP_TIME [s],
        FRICTION_VELOCITY [m/s], DRIVE_FEEDFORWARD, TENSION_FEEDFORWARD (1.0 on),
        RATE_BOUND [m/s].
    gains, memory, pid_settings : ndarray
        The PID's, see :func:`pid_step`.
    table : ndarray, shape (N, REFERENCE_ROWS, n), read-only
        Reference per trajectory sample, rows as the reference rows of ``work``.
    measure : int
        NO_MEASUREMENT, MEASURED (check it is plausible) or EXTRAPOLATE.
    mode : int
        REF_HOLD (keep the reference), REF_SAMPLE or REF_STOP.
    k : int
        Table row of the reference (REF_SAMPLE, REF_STOP).
    frac : float
        0.0: row k; else the fraction in (0, 1) of the way to row k + 1.
    rate : float
        Reference time rate tau_dot in (0, 1] on the stop ramp (REF_STOP).
    control : bool
        Run the reference, control and guard stages (else the measurement only).
    blend, blend_rate, blend_acceleration : float
        Weight w(tau) [1] of the row START_OFFSET added to the table's lengths, and
        its first and second derivatives in tau [1/s, 1/s^2] (all 0.0: none), for
        REF_SAMPLE and REF_STOP.

    Returns
    -------
    int
        IMPLAUSIBLE (a length outside [LENGTH_LOW, LENGTH_HIGH], a rate beyond
        +-RATE_BOUND, or a NaN; nothing else done), the
        first cable whose implied tension is the farthest outside the allowed
        band (tension guard), or OK.

    """
    n = work.shape[1]
    # Measurement: plausible on every axis (a NaN fails every comparison, +-inf
    # the bounds), or extrapolated.
    if measure == MEASURED:
        bound = settings[RATE_BOUND]
        for i in range(n):
            length = work[MEASURED_LENGTH, i]
            if not (constants[LENGTH_LOW, i] <= length <= constants[LENGTH_HIGH, i]
                    and abs(work[MEASURED_VELOCITY, i]) <= bound):
                return IMPLAUSIBLE
    elif measure == EXTRAPOLATE:
        period = settings[PERIOD]
        for i in range(n):
            work[MEASURED_LENGTH, i] += work[MEASURED_VELOCITY, i] * period
    if not control:
        return OK
    # Reference: table row k, or linear interpolation towards row k + 1.
    if mode != REF_HOLD:
        if frac == 0.0:
            for r in range(REFERENCE_ROWS):
                for i in range(n):
                    work[r, i] = table[k, r, i]
        else:
            for r in range(REFERENCE_ROWS):
                for i in range(n):
                    work[r, i] = (table[k + 1, r, i] - table[k, r, i]) * frac + table[k, r, i]
        if blend != 0.0 or blend_rate != 0.0 or blend_acceleration != 0.0:
            # The start offset, blended out: l + o w, l_dot + o w', l_ddot + o w''
            # (derivatives in tau; the stop ramp below scales them like the path).
            for i in range(n):
                offset = work[START_OFFSET, i]
                work[LENGTH, i] = work[LENGTH, i] + offset * blend
                work[VELOCITY, i] = work[VELOCITY, i] + offset * blend_rate
                work[ACCELERATION, i] = work[ACCELERATION, i] + offset * blend_acceleration
                if mode == REF_SAMPLE:
                    _drive_feedforward(work, constants, settings, i)
    if mode == REF_STOP:
        # d/dt of l(tau(t)): l_dot tau_dot, l_ddot tau_dot^2 + l_dot tau_ddot, with
        # tau_ddot = -1 / T_stop; the tensions blend into the static ones at rest.
        square = rate * rate
        slow = -1.0 / settings[STOP_RAMP_TIME]
        rest = 1.0 - rate
        for i in range(n):
            velocity = work[VELOCITY, i]
            acceleration = work[ACCELERATION, i] * square + velocity * slow
            velocity = velocity * rate
            tension = work[TENSION, i] * rate + work[HOLD_TENSION, i] * rest
            work[ACCELERATION, i] = acceleration
            work[VELOCITY, i] = velocity
            work[TENSION, i] = tension
            # Feedforward of the time-scaled motion, Eq. (60).
            _drive_feedforward(work, constants, settings, i)
    # Control, Eq. (60): the torque bound and the torque-rate bound around the
    # previous output, then the PID on the feedforward.
    step = settings[TORQUE_STEP]
    bound = settings[TORQUE_MAX]
    for i in range(n):
        work[RAW_ERROR, i] = work[LENGTH, i] - work[MEASURED_LENGTH, i]
        work[RAW_ERROR_RATE, i] = work[VELOCITY, i] - work[MEASURED_VELOCITY, i]
        previous = work[PREVIOUS_TORQUE, i]
        work[LOWER, i] = _maximum(previous - step, -bound)
        work[UPPER, i] = _minimum(previous + step, bound)
    if settings[PROJECT] != 0.0:
        # The PID sees only what a pose can produce: e_P = P e, e_dot_P = P e_dot,
        # and its integral is kept in range(P) (error_projection, Eq. *).
        for i in range(n):
            error = 0.0
            error_rate = 0.0
            integral = 0.0
            for j in range(n):
                p = work[PROJECTOR + i, j]
                error = error + p * work[RAW_ERROR, j]
                error_rate = error_rate + p * work[RAW_ERROR_RATE, j]
                integral = integral + p * memory[INTEGRAL, j]
            work[ERROR, i] = error
            work[ERROR_RATE, i] = error_rate
            work[SCRATCH, i] = integral
        for i in range(n):
            memory[INTEGRAL, i] = work[SCRATCH, i]
    else:
        for i in range(n):
            work[ERROR, i] = work[RAW_ERROR, i]
            work[ERROR_RATE, i] = work[RAW_ERROR_RATE, i]
    # The rates are measured: no backward difference (``control`` is True here; a
    # variable, not a literal, so that pid_step keeps its one signature).
    rates_given = control
    pid_step(gains, memory, pid_settings, work[ERROR], work[MEASURED_LENGTH], work[ERROR_RATE],
             work[MEASURED_VELOCITY], rates_given, not rates_given, work[FEEDFORWARD],
             work[LOWER], work[UPPER], work[TORQUE], work[SCRATCH])
    # Tension guard, Eq. (59): f = (drive part - tau) / r_w within [f_low, f_high],
    # i.e. |f - f_mid| - f_half <= 0; a NaN defeats the test as in numpy's max.
    worst = -math.inf
    cable = OK
    nan = False
    for i in range(n):
        work[PREVIOUS_TORQUE, i] = work[TORQUE, i]
        implied = (work[DRIVE, i] - work[TORQUE, i]) * constants[INV_R_W, i]
        work[IMPLIED, i] = implied
        excess = abs(implied - constants[F_MID, i]) - constants[F_HALF, i]
        if excess != excess:
            nan = True
        elif excess > worst:
            worst, cable = excess, i
    if nan or not worst > 0.0:
        return OK
    return cable


def warm_up(n=8):
    """
    Compile (or load from numba's cache) both kernels on scratch buffers.

    Parameters
    ----------
    n : int
        Number of cables (columns); the signature does not depend on it.

    Returns
    -------
    float
        Time taken [s].

    """
    start = time.perf_counter()
    work = kernel_array(np.zeros((WORK_ROWS, n)))
    constants = kernel_array(np.ones((CONSTANT_ROWS, n)))
    constants[LENGTH_LOW] = -1.0             # the zero measurement is plausible
    settings = kernel_array(np.ones(SETTINGS))
    gains = kernel_array(np.ones((GAIN_ROWS, n)))
    memory = kernel_array(np.zeros((MEMORY_ROWS, n)))
    pid_settings = kernel_array([0.5, 1e-3, 0.05, 1.0, 0.0])
    table = np.zeros((2, REFERENCE_ROWS, n))
    table.setflags(write=False)
    control_cycle(work, constants, settings, gains, memory, pid_settings, table, MEASURED,
                  REF_STOP, 0, 0.5, 0.5, True, 0.5, 0.1, 0.1)
    rows = [kernel_array(np.zeros(n)) for _ in range(9)]
    pid_step(gains, memory, pid_settings, rows[0], rows[1], rows[2], rows[3], True, False,
             rows[4], rows[5], rows[6], rows[7], rows[8])
    return time.perf_counter() - start
