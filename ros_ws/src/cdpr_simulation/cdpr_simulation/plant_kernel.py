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
Compiled substeps of the simulated robot (:mod:`cdpr_simulation.simulated_robot`).

The plant runs inside the 1 kHz loop of the simulated drives: a few substeps
of semi-implicit Euler per millisecond, each a few hundred floating-point
operations on the 8 actuated cables. Interpreted, that is ~100 us per 1 ms
step; these kernels do it in a few microseconds. They are compiled by numba
with :func:`cdpr_kinematics.jit.loop_kernel` (``cache=True``, the GIL held: they
run on the loop thread; numpy error model, no ``fastmath``: IEEE arithmetic in the
order written).

They mirror the pure-Python reference implementation of the simulated robot
(``simulated_robot._cable_forces``, ``_integrate`` and
``SimulatedRobot._stiffness``) operation by operation, in the same order, so
that both give the same results to rounding; a test compares them.

Model (see :mod:`cdpr_simulation.simulated_robot` for the assumptions):

- pose q = (x, y, z, psi, theta) [m, m, m, rad, rad]; sub-platform angles
  ``theta_1,2 = psi -/+ theta / 2`` (Eq. 4-5) and lever arms
  ``b_k = R_z(theta_sub) 0b_k`` (Eq. 3);
- cable k: ``d_k = a_k - p - b_k`` from B_k to A_k, length ``|d_k|`` (Eq. 9);
  a pair of parallel cables is one actuated cable of two strands at the
  midpoints (Eq. 30), its force the sum of both (Eq. 33);
- strands elastic and unilateral, ``f = max(0, k (l - l0) + d (l_dot - l0_dot))``
  with ``l0 = r_w theta_m + offset``, ``k = EA / (l0 + l_dead)``, ``d = beta k``;
- platform, the 5 free coordinates of Eq. (55) with the physical sign:
  ``q_ddot = M^-1 (-J^T f_c - c - G)``, M^-1 and c + G frozen over a step;
- drive trains, Eq. (59): ``I_m theta_m_ddot = tau_m + r_w f_c - K_c sign(theta_m_dot)
  - K_v theta_m_dot``, the Coulomb part set-valued and integrated implicitly
  (a motor sticks while it can absorb the velocity change);
- semi-implicit (symplectic) Euler: velocities from the forces at the current
  state, then positions from the new velocities.

Every kernel has exactly one signature: the callers pass C-ordered writable
float64 arrays (:func:`cdpr_kinematics.jit.kernel_array`), Python floats and a
Python int. :class:`~cdpr_simulation.simulated_robot.SimulatedRobot` runs
:func:`advance` and :func:`actuated_tensions` once at construction, so that
the compilation (or the load from numba's cache) never happens in the loop.
"""

import math

from cdpr_kinematics.dynamics import _terms_one
from cdpr_kinematics.jit import loop_kernel
from cdpr_kinematics.small_linalg import solve_in_place
import numpy as np

__all__ = ['CABLE_COLUMNS', 'DRIVE_COLUMNS', 'actuated_tensions', 'advance', 'cable_forces',
           'encoder_lengths', 'integrate', 'rigid_body_terms', 'step', 'step_packed',
           'strand_laws', 'SENSOR_COLUMNS', 'STATE_COLUMNS',
           'STEP_OK', 'STEP_BAD_TORQUE', 'STEP_DIVERGED', 'STEP_OUTSIDE']

#: Packed plant state of :func:`step_packed`: (first, last) columns of q, q_dot, q_ddot,
#: theta_m, theta_m_dot.
STATE_COLUMNS = {'q': (0, 5), 'qd': (5, 10), 'qdd': (10, 15), 'angle': (15, 23),
                 'rate': (23, 31)}
#: Packed sensors of :func:`step_packed`: encoder lengths, drive rates, pose, tensions.
SENSOR_COLUMNS = {'lengths': (0, 8), 'velocities': (8, 16), 'pose': (16, 21),
                  'tensions': (21, 29)}

#: Return codes of :func:`step`.
STEP_OK, STEP_BAD_TORQUE, STEP_DIVERGED, STEP_OUTSIDE = 0, 1, 2, 3

#: Coordinates of X (Eq. 7) that are free in the Schoenflies model.
_POSE_COLUMNS = (0, 1, 2, 5, 6)

#: Columns of the cable rows (one row per actuated cable, names.JOINT_NAMES order).
CABLE_COLUMNS = ('a_x', 'a_y', 'a_z', 'b_x', 'b_y', 'b_z', 'sigma', 'strands', 'r_w', 'offset')
#: Columns of the drive rows for a substep h (one row per motor).
DRIVE_COLUMNS = ('r_w', 'h/I_m', 'h K_c/I_m', '1/(1 + h K_v/I_m)')


@loop_kernel
def strand_laws(cables, ea, dead, beta, angle, k, d):
    """
    Fill the per-strand stiffness and damping at the motor angles ``angle``.

    Parameters
    ----------
    cables : ndarray, shape (8, 10)
        Cable rows, columns :data:`CABLE_COLUMNS`: base anchor a_k [m] (in T_A),
        platform anchor 0b_k [m] (sub-platform frame), sigma =
        d(theta_sub)/d(theta) (-1/2 or +1/2, Eq. 4-5), strands (2 for a pair,
        Eq. 33, else 1), drum radius r_w [m], unstretched-length offset [m]
        (``l0 = r_w theta_m + offset``).
    ea : float
        Axial stiffness EA of a strand [N].
    dead : float
        Cable length between drum and exit point l_dead [m].
    beta : float
        Kelvin-Voigt damping time [s].
    angle : ndarray, shape (8,)
        Motor angles theta_m [rad].
    k, d : ndarray, shape (8,)
        Output: ``k = EA / (l0 + l_dead)`` [N/m] and ``d = beta k`` [N s/m].

    """
    for i in range(cables.shape[0]):
        k[i] = ea / (cables[i, 8] * angle[i] + cables[i, 9] + dead)
        d[i] = beta * k[i]


@loop_kernel
def cable_forces(cables, k, d, q, qd, angle, rate, force):
    """
    Actuated cable tensions and the generalized cable force at one state.

    Parameters
    ----------
    cables : ndarray, shape (8, 10)
        Cable rows, see :func:`strand_laws`.
    k, d : ndarray, shape (8,)
        Per-strand stiffness [N/m] and damping [N s/m].
    q, qd : ndarray, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad] and its rate [m/s, rad/s].
    angle, rate : ndarray, shape (8,)
        Motor angles theta_m [rad] and rates [rad/s].
    force : ndarray, shape (8,)
        Output: actuated tensions f_c [N] (strands summed, Eq. 33); 0 for a
        slack cable.

    Returns
    -------
    tuple of 5 floats
        Generalized cable force -J^T f_c on (x, y, z, psi, theta)
        [N, N, N, N m, N m] (pose columns of Eq. 32, physical sign of Eq. 55).

    """
    x, y, z, psi, theta = q[0], q[1], q[2], q[3], q[4]
    vx, vy, vz, vpsi, vtheta = qd[0], qd[1], qd[2], qd[3], qd[4]
    c1, s1 = math.cos(psi - 0.5 * theta), math.sin(psi - 0.5 * theta)      # Eq. (4)
    c2, s2 = math.cos(psi + 0.5 * theta), math.sin(psi + 0.5 * theta)      # Eq. (5)
    w1, w2 = vpsi - 0.5 * vtheta, vpsi + 0.5 * vtheta                       # theta_sub rates
    gx = gy = gz = gpsi = gtheta = 0.0
    for i in range(cables.shape[0]):
        ax, ay, az = cables[i, 0], cables[i, 1], cables[i, 2]
        bx, by, bz = cables[i, 3], cables[i, 4], cables[i, 5]
        sigma, strands, r_w, offset = cables[i, 6], cables[i, 7], cables[i, 8], cables[i, 9]
        if sigma < 0.0:                             # b = R_z(theta_sub) 0b, Eq. (3)
            rx, ry, w = c1 * bx - s1 * by, s1 * bx + c1 * by, w1
        else:
            rx, ry, w = c2 * bx - s2 * by, s2 * bx + c2 * by, w2
        dx = ax - x - rx
        dy = ay - y - ry
        dz = az - z - bz
        length = math.sqrt(dx * dx + dy * dy + dz * dz)                    # Eq. (9)
        inv = 1.0 / length
        torsion = (dx * ry - dy * rx) * inv         # dl/dtheta_sub = -(b x s) . z
        stretch_rate = torsion * w - (dx * vx + dy * vy + dz * vz) * inv - r_w * rate[i]
        f = k[i] * (length - r_w * angle[i] - offset) + d[i] * stretch_rate
        if f > 0.0:                                 # unilateral: slack carries nothing
            f *= strands
            fi = f * inv
            gx += dx * fi                           # f s, s = d / |d| from B to A
            gy += dy * fi
            gz += dz * fi
            gpsi -= torsion * f
            gtheta -= sigma * torsion * f
        else:
            f = 0.0
        force[i] = f
    return gx, gy, gz, gpsi, gtheta


@loop_kernel
def integrate(cables, drives, inv_mass, bias, k, d, tau, n, h, q, qd, qdd, angle, rate, force):
    """
    Run ``n`` semi-implicit Euler substeps of length ``h`` in place on the state.

    Each substep: cable forces at the current state (:func:`cable_forces`),
    platform rates from Eq. (55), motor rates from Eq. (59) with the Coulomb
    friction implicit, then the positions from the new rates.

    Parameters
    ----------
    cables : ndarray, shape (8, 10)
        Cable rows, see :func:`strand_laws`.
    drives : ndarray, shape (8, 4)
        Drive rows for this ``h``, columns :data:`DRIVE_COLUMNS`: r_w [m],
        h / I_m [s/(kg m^2)], h K_c / I_m [rad/s], 1 / (1 + h K_v / I_m) [-].
    inv_mass : ndarray, shape (5, 5)
        Inverse of the mass matrix of the 5 free coordinates [1/kg, 1/(kg m),
        1/(kg m^2)] (Eq. 56), frozen over the call.
    bias : ndarray, shape (5,)
        c + G of the 5 free coordinates [N, N, N, N m, N m] (Eq. 57-58), frozen.
    k, d : ndarray, shape (8,)
        Per-strand stiffness [N/m] and damping [N s/m], frozen.
    tau : ndarray, shape (8,)
        Motor torques tau_m [N m].
    n : int
        Number of substeps (>= 1).
    h : float
        Substep [s].
    q, qd : ndarray, shape (5,)
        In: pose [m, m, m, rad, rad] and rate [m/s, rad/s] at the start; out:
        at the end.
    qdd : ndarray, shape (5,)
        Output: acceleration of the last substep [m/s^2, rad/s^2].
    angle, rate : ndarray, shape (8,)
        In: motor angles theta_m [rad] and rates [rad/s] at the start; out: at
        the end.
    force : ndarray, shape (8,)
        Output: actuated tensions f_c [N] of the last substep (at its start).

    """
    residual = np.empty(5)
    for _ in range(n):
        generalized = cable_forces(cables, k, d, q, qd, angle, rate, force)
        for r in range(5):                                  # -J^T f - c - G, Eq. (55)
            residual[r] = generalized[r] - bias[r]
        for r in range(5):
            qdd[r] = (inv_mass[r, 0] * residual[0] + inv_mass[r, 1] * residual[1]
                      + inv_mass[r, 2] * residual[2] + inv_mass[r, 3] * residual[3]
                      + inv_mass[r, 4] * residual[4])
            qd[r] += h * qdd[r]
        # Eq. (59): I_m theta_m_ddot = tau_m + tau_f + r_w f_c, the Coulomb part
        # set-valued and implicit (stick if it can absorb the velocity change).
        for i in range(angle.shape[0]):
            r_w, h_over_inertia, stick, viscous = (drives[i, 0], drives[i, 1], drives[i, 2],
                                                   drives[i, 3])
            free = rate[i] + h_over_inertia * (tau[i] + r_w * force[i])
            if free > stick:
                rate[i] = (free - stick) * viscous
            elif free < -stick:
                rate[i] = (free + stick) * viscous
            else:
                rate[i] = 0.0
            angle[i] += h * rate[i]
        for r in range(5):
            q[r] += h * qd[r]


@loop_kernel
def rigid_body_terms(q, qd, bodies, gravity, inv_mass, bias):
    """
    Fill the inverse mass matrix and the bias c + G of the 5 free coordinates (Eq. 56-58).

    The model library's compiled M, c, G (``cdpr_kinematics.dynamics``, the kernel
    behind ``dynamics_terms``) restricted to rows/columns (x, y, z, psi, theta) of
    X (Eq. 7), and M^-1 by Gaussian elimination with partial pivoting on the
    identity (:func:`cdpr_kinematics.small_linalg.solve_in_place`, as numpy's
    ``inv`` does with LAPACK).

    Parameters
    ----------
    q, qd : ndarray, shape (5,)
        Pose [m, m, m, rad, rad] and rate [m/s, rad/s].
    bodies, gravity : ndarray
        Body rows and gravity vector of the PLANT's parameters, as
        ``cdpr_kinematics.dynamics`` caches them (``_body_array``, ``_gravity``).
    inv_mass : ndarray, shape (5, 5)
        Output: M^-1 [1/kg, 1/(kg m^2)].
    bias : ndarray, shape (5,)
        Output: c + G [N, N m].

    Returns
    -------
    bool
        False if M, c or G is not finite or M is singular.

    """
    m_full = np.empty((7, 7))
    c_full = np.empty(7)
    g_full = np.empty(7)
    _terms_one(q[3], q[4], qd, bodies, gravity, True, True, m_full, c_full, g_full)
    mass = np.empty((5, 5))
    total = 0.0
    for r in range(5):
        i = _POSE_COLUMNS[r]
        bias[r] = c_full[i] + g_full[i]
        total += bias[r]
        for c in range(5):
            mass[r, c] = m_full[i, _POSE_COLUMNS[c]]
            inv_mass[r, c] = 1.0 if r == c else 0.0
            total += mass[r, c]
    if not math.isfinite(total):
        return False
    return solve_in_place(mass, inv_mass)


@loop_kernel
def _sum(values):
    """Return the sum of ``values`` from left to right, as Python's ``sum``."""
    total = 0.0
    for value in values:
        total += value
    return total


@loop_kernel
def advance(cables, drives, inv_mass, bias, ea, dead, beta, tau, n, h, q, qd, angle, rate,
            q_out, qd_out, qdd_out, angle_out, rate_out):
    """
    Advance the plant by ``n`` substeps ``h`` under constant torques (one plant step).

    The strand laws are evaluated at the motor angles of the start and frozen
    over the step (:func:`strand_laws`); the state is copied to the outputs,
    and :func:`integrate` runs on them.

    Parameters
    ----------
    cables, drives, inv_mass, bias : ndarray
        Constants and rigid-body terms, see :func:`integrate`.
    ea, dead, beta : float
        EA [N], l_dead [m] and the damping time [s], see :func:`strand_laws`.
    tau : ndarray, shape (8,)
        Motor torques tau_m [N m].
    n : int
        Number of substeps (>= 1).
    h : float
        Substep [s].
    q, qd : ndarray, shape (5,)
        Pose [m, m, m, rad, rad] and rate [m/s, rad/s] at the start.
    angle, rate : ndarray, shape (8,)
        Motor angles theta_m [rad] and rates [rad/s] at the start.
    q_out, qd_out, qdd_out : ndarray, shape (5,)
        Output: pose, rate, and the acceleration of the last substep
        [m/s^2, rad/s^2] at the end. May be the input arrays themselves.
    angle_out, rate_out : ndarray, shape (8,)
        Output: motor angles and rates at the end. May be the inputs.

    Returns
    -------
    bool
        False if the state at the end has a NaN or an infinity (the sum of
        its components is not finite: the plant diverged).

    """
    m = angle.shape[0]
    k = np.empty(m)
    d = np.empty(m)
    strand_laws(cables, ea, dead, beta, angle, k, d)
    q_out[:] = q
    qd_out[:] = qd
    angle_out[:] = angle
    rate_out[:] = rate
    qdd_out[:] = 0.0
    force = np.zeros(m)
    integrate(cables, drives, inv_mass, bias, k, d, tau, n, h, q_out, qd_out, qdd_out,
              angle_out, rate_out, force)
    return math.isfinite(_sum(q_out) + _sum(qd_out) + _sum(angle_out) + _sum(rate_out))


@loop_kernel
def actuated_tensions(cables, ea, dead, beta, q, qd, angle, rate, force):
    """
    Fill the actuated cable tensions f_c at one state (Eq. 33), strand laws at ``angle``.

    Parameters
    ----------
    cables : ndarray, shape (8, 10)
        Cable rows, see :func:`strand_laws`.
    ea, dead, beta : float
        EA [N], l_dead [m] and the damping time [s].
    q, qd : ndarray, shape (5,)
        Pose [m, m, m, rad, rad] and rate [m/s, rad/s].
    angle, rate : ndarray, shape (8,)
        Motor angles theta_m [rad] and rates [rad/s].
    force : ndarray, shape (8,)
        Output: tensions f_c [N], pair strands summed; 0 for a slack cable.

    """
    m = angle.shape[0]
    k = np.empty(m)
    d = np.empty(m)
    strand_laws(cables, ea, dead, beta, angle, k, d)
    cable_forces(cables, k, d, q, qd, angle, rate, force)


@loop_kernel
def encoder_lengths(angle, counts_per_rad, length_per_count, delta, out):
    """
    Fill the encoder cable lengths ``rint(theta_m counts_per_rad) length_per_count + delta``.

    Parameters
    ----------
    angle : ndarray, shape (8,)
        Motor angles theta_m [rad].
    counts_per_rad : float
        Encoder counts per radian [1/rad].
    length_per_count, delta : ndarray, shape (8,)
        Cable length per count r_w * 2 pi / counts [m] and encoder zero errors [m].
    out : ndarray, shape (8,)
        Output: lengths [m] (the operations of ``SimulatedRobot.cable_lengths``,
        in its order: the same bits).

    """
    for i in range(angle.shape[0]):
        out[i] = np.rint(angle[i] * counts_per_rad) * length_per_count[i] + delta[i]


@loop_kernel
def step(cables, drives, inv_mass, bias, ea, dead, beta, tau, n, h, q, qd, angle, rate,
         q_out, qd_out, qdd_out, angle_out, rate_out, half, counts_per_rad, length_per_count,
         delta, lengths_out, velocities_out, pose_out, force_out):
    """
    One plant step with its sensors: :func:`advance`, then the encoders and tensions.

    Parameters
    ----------
    cables, drives, inv_mass, bias, ea, dead, beta, tau, n, h, q, qd, angle, rate
        As :func:`advance`.
    q_out, qd_out, qdd_out, angle_out, rate_out : ndarray
        Outputs as :func:`advance`.
    half : ndarray, shape (3,)
        Half sizes of the base cuboid [m]: the platform must stay within |x|, |y|, |z|.
    counts_per_rad, length_per_count, delta
        Encoder constants, see :func:`encoder_lengths`.
    lengths_out, velocities_out : ndarray, shape (8,)
        Output: encoder lengths [m] and drive cable rates r_w theta_m_dot [m/s] at the
        end state.
    pose_out : ndarray, shape (5,)
        Output: a copy of the end pose [m, m, m, rad, rad].
    force_out : ndarray, shape (8,)
        Output: actuated tensions f_c at the end state [N] (:func:`actuated_tensions`).

    Returns
    -------
    int
        :data:`STEP_OK`; :data:`STEP_BAD_TORQUE` (a torque not finite, nothing
        done), :data:`STEP_DIVERGED` (the state is not finite) or
        :data:`STEP_OUTSIDE` (the platform left the base cuboid); the sensors
        are filled only for STEP_OK.

    """
    if not math.isfinite(_sum(tau)):
        return STEP_BAD_TORQUE
    if not advance(cables, drives, inv_mass, bias, ea, dead, beta, tau, n, h, q, qd, angle,
                   rate, q_out, qd_out, qdd_out, angle_out, rate_out):
        return STEP_DIVERGED
    if abs(q_out[0]) > half[0] or abs(q_out[1]) > half[1] or abs(q_out[2]) > half[2]:
        return STEP_OUTSIDE
    encoder_lengths(angle_out, counts_per_rad, length_per_count, delta, lengths_out)
    for i in range(angle_out.shape[0]):
        velocities_out[i] = drives[i, 0] * rate_out[i]          # r_w theta_m_dot
    pose_out[:] = q_out
    actuated_tensions(cables, ea, dead, beta, q_out, qd_out, angle_out, rate_out, force_out)
    return STEP_OK


@loop_kernel
def step_packed(cables, drives, rigid, consts, encoder, tau, state, state_out, sensors):
    """
    :func:`step` on packed arrays (fewer arguments: each costs the call ~0.1-1 us).

    Parameters
    ----------
    cables, drives : ndarray
        As :func:`advance`.
    rigid : ndarray, shape (5, 6)
        M^-1 (columns 0-4) and c + G (column 5) of the 5 free coordinates.
    consts : ndarray, shape (9,)
        (EA [N], l_dead [m], damping time [s], substep h [s], substeps n, encoder
        counts per radian, half sizes of the base cuboid x, y, z [m]).
    encoder : ndarray, shape (2, 8)
        Length per count [m] and encoder zero errors delta [m] per cable.
    tau : ndarray, shape (8,)
        Motor torques [N m].
    state, state_out : ndarray, shape (31,)
        Packed state at the start and at the end, columns :data:`STATE_COLUMNS`.
    sensors : ndarray, shape (29,)
        Output: packed sensors of the end state, columns :data:`SENSOR_COLUMNS`.

    Returns
    -------
    int
        As :func:`step`.

    """
    q, qd, angle, rate = np.empty(5), np.empty(5), np.empty(8), np.empty(8)
    q_out, qd_out, qdd_out = np.empty(5), np.empty(5), np.empty(5)
    angle_out, rate_out = np.empty(8), np.empty(8)
    q[:] = state[0:5]
    qd[:] = state[5:10]
    angle[:] = state[15:23]
    rate[:] = state[23:31]
    inv_mass = np.empty((5, 5))
    bias = np.empty(5)
    for r in range(5):
        for c in range(5):
            inv_mass[r, c] = rigid[r, c]
        bias[r] = rigid[r, 5]
    half = np.empty(3)
    half[:] = consts[6:9]
    length_per_count, delta = np.empty(8), np.empty(8)
    length_per_count[:] = encoder[0]
    delta[:] = encoder[1]
    lengths, velocities, pose, force = np.empty(8), np.empty(8), np.empty(5), np.empty(8)
    status = step(cables, drives, inv_mass, bias, consts[0], consts[1], consts[2], tau,
                  int(consts[4]), consts[3], q, qd, angle, rate, q_out, qd_out, qdd_out,
                  angle_out, rate_out, half, consts[5], length_per_count, delta, lengths,
                  velocities, pose, force)
    state_out[0:5] = q_out
    state_out[5:10] = qd_out
    state_out[10:15] = qdd_out
    state_out[15:23] = angle_out
    state_out[23:31] = rate_out
    if status == STEP_OK:
        sensors[0:8] = lengths
        sensors[8:16] = velocities
        sensors[16:21] = pose
        sensors[21:29] = force
    return status
