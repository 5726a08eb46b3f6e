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
Self-calibration of the geometry from the redundancy of the 8 cable lengths (no ROS).

Model (SI units), per actuated cable k = 0..7 (``names.JOINT_NAMES`` order)::

    L_k(q) = | a_k + Da_k - p - R_z(theta_sub(k)) (b_k + Db_k) |            (Eq. 9, 30)
    l_k(q) = L_k(q) + delta_k - (f_k / n_k) (c1 L_k(q) + c0)               (encoder)

with a_k, b_k the nominal anchors of
:class:`cdpr_kinematics.geometry.ActuatedCableGeometry` (pair midpoints for
k = 0..3), theta_sub from Eq. (4)-(5), q = (x, y, z, psi, theta), p = (x, y, z).
The parameters are ``theta = (Da (8, 3), Db (8, 3), delta (8,))`` (56 numbers,
row-major, metres): the robot parameter keys ``robot.calibration.base_anchor_offsets``,
``platform_anchor_offsets`` and ``length_offsets``. The last term is the elastic
stretch of the cable (the encoder measures the unstretched paid-out length): the
strand stiffness is ``EA / (l + L_dead)`` (the dead length from drum to exit
point stretches too), so a strand of tension f_s stretches ``f_s (c1 L + c0)``
with ``c1 = 1 / EA`` and ``c0 = L_dead / EA``; a pair (k = 0..3, n_k = 2) has two
strands sharing the actuated tension f_k, a single (n_k = 1) one. The tension of
a motor at rest follows from Eq. (59): ``f_k = -tau_k / r_w``, off by the
drive's unknown part of the Coulomb band; :func:`static_tensions` removes 5 of
its 8 dimensions with the statics of the platform at rest (in the simulation,
the tension error from 0.77 N to 0.37 N rms, the residual at the true
parameters from 25 um to 12 um rms). Samples taken while every drive creeps in
a known direction (:mod:`cdpr_planning.excitation` with ``creep_speed``;
``dwell_samples(creep=True)``) have the friction of a sliding drive, ``K_c
sign(w) + K_v w``, off by the error of the model's K_c only, which the statics
fit per drive (``static_tensions`` with ``signs``).

Identification: the lengths of N quasi-static samples; unknowns N poses and the
56 parameters. Gauss-Newton with the poses eliminated (Schur complement): per
sample, ``Q_i`` (8, 3) spans the complement of the range of the pose Jacobian
``J_q,i`` (8, 5), and the reduced problem is::

    J_red = stack_i Q_i^T J_theta,i        (3N, 56),   r_red = stack_i Q_i^T r_i

(``Q_i Q_i^T = I - J_q J_q^+``). Its SVD ``J_red = U S V^T`` separates the
parameter directions the lengths see (``s_j`` above a threshold) from those they
do not; the update is the minimum-norm solution in the identifiable subspace, so
that the unidentifiable directions stay at nominal (zero). The standard
deviation of a parameter direction is ``sigma_noise / s_j``: the threshold is
``noise_std / max_std`` (a direction whose estimate would scatter more than
``max_std`` is not identified), and never below ``1e-4 s_max``.

Gauges: 14 directions no length measurement can see (:func:`gauge_basis`): the
common translation of all Da (3; moves p), the rotation of all base anchors
about the vertical axis through the origin (1; moves p and psi), the rotation of
each sub-platform's Db about its local z axis (2; moves theta1, theta2), and per
cable the same vertical shift of both anchors (8: R_z keeps e_z, so the cable
vector is unchanged; their sum contains the common vertical shift of all Db).
The first seven are the pose gauges; the last eight change nothing at all.

The IMU yaw is not used for the geometry: it sees ``phi = (1 - eta) theta1 +
eta theta2`` (Eq. 4-6) plus its own unknown bias, i.e. one combination of the two
sub-platform rotation gauges together with the bias, so it cannot resolve either;
:func:`imu_yaw_offset` reports the offset between the IMU and the calibrated
model's phi (bias plus that gauge combination), which a consumer of the IMU
needs with the calibrated model.
"""

import dataclasses
import math

from cdpr_kinematics import geometry
from cdpr_kinematics.validation import real, real_array
import numpy as np

__all__ = [
    'CalibrationError', 'CalibrationResult', 'DwellSamples', 'N_PARAMETERS', 'PARAMETER_NAMES',
    'STRANDS', 'calibrated_params', 'dwell_samples', 'gauge_basis', 'identify', 'imu_yaw_offset',
    'join_parameters', 'nominal_params',
    'model_jacobians', 'model_lengths', 'reduced_problem', 'split_parameters',
    'static_tensions', 'truth_comparison',
]

#: Number of identified parameters: Da (8, 3), Db (8, 3), delta (8).
N_PARAMETERS = 56
#: Strands per actuated cable (pairs: two cables on one motor, Eq. 30, 33).
STRANDS = np.array([2.0, 2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 1.0])
#: Default cable compliance of the shipped plant: EA [N] and dead length [m].
DEFAULT_CABLE_STIFFNESS = 5.0e4
DEFAULT_DEAD_LENGTH = 1.0
#: Default noise of one quasi-static length sample [m]: the friction band of Eq. (60)
#: (K_c / r_w = 1.4 N, uniform: 0.8 N std) times the compliance (1.7 m / 5e4 N) is
#: 27 um, the encoder quantisation (19 um, uniform) 5.4 um.
DEFAULT_NOISE_STD = 3.0e-5
#: Directions with s_j <= SEEN_RELATIVE s_max are not fitted at all (their standard
#: deviation would be above 1e4 times that of the best one).
SEEN_RELATIVE = 1e-4
#: Fewest degrees of freedom of the residual for the noise estimate to set the threshold.
MIN_NOISE_DOF = 30
#: Default smallest tension of a cable that is used [N]: below it, it may be slack
#: (the friction band alone is 1.4 N).
DEFAULT_MIN_TENSION = 2.0
#: Default build tolerance of one anchor coordinate or home length [m]: the prior of the
#: maximum a posteriori estimate (:func:`identify`). A hand-built frame is off by
#: millimetres; 2 mm is weaker than the 1.3 mm per coordinate of the geometry-3mm preset
#: (uniform in a 3 mm ball), so that it does not pull a real offset back to nominal.
DEFAULT_PRIOR_STD = 2.0e-3
#: Largest statics correction of a tension that is believed [N]: twice the Coulomb band
#: K_c / r_w of the shipped drives (1.4 N); more means the sample's pose is doubtful.
MAX_STATIC_CORRECTION = 3.0
#: Default largest accepted standard deviation of an identified direction [m].
DEFAULT_MAX_STD = 5.0e-5


def _names():
    out = []
    for group, what in (('base_anchor_offsets', 'xyz'), ('platform_anchor_offsets', 'xyz')):
        for k in range(8):
            out.extend('%s[%d].%s' % (group, k, c) for c in what)
    out.extend('length_offsets[%d]' % k for k in range(8))
    return tuple(out)


#: Names of the 56 parameters, in the order of the parameter vector.
PARAMETER_NAMES = _names()


class CalibrationError(ValueError):
    """The calibration data are unusable (too few samples, wrong shapes, no convergence)."""


def split_parameters(theta):
    """
    Split a parameter vector into its blocks.

    Parameters
    ----------
    theta : array_like, shape (56,)
        Parameter vector [m].

    Returns
    -------
    base : ndarray, shape (8, 3)
        Da [m].
    platform : ndarray, shape (8, 3)
        Db [m] (sub-platform frame).
    lengths : ndarray, shape (8,)
        delta [m].

    """
    theta = real_array('calibration parameters', theta, shape=(N_PARAMETERS,),
                       error=CalibrationError)
    return theta[:24].reshape(8, 3), theta[24:48].reshape(8, 3), theta[48:].copy()


def join_parameters(base=None, platform=None, lengths=None):
    """Return the parameter vector (56,) of Da (8, 3), Db (8, 3), delta (8,) [m] (None = 0)."""
    base = np.zeros((8, 3)) if base is None else real_array(
        'base anchor offsets', base, shape=(8, 3), error=CalibrationError)
    platform = np.zeros((8, 3)) if platform is None else real_array(
        'platform anchor offsets', platform, shape=(8, 3), error=CalibrationError)
    lengths = np.zeros(8) if lengths is None else real_array(
        'length offsets', lengths, shape=(8,), error=CalibrationError)
    return np.concatenate([base.ravel(), platform.ravel(), lengths])


def _stretch_factors(tensions, n_samples, compliance):
    """Per-sample strand load (N, 8) [N] and the compliance (c1 [1/N], c0 [m/N])."""
    c1, c0 = compliance
    if tensions is None:
        return np.zeros((n_samples, 8)), float(c1), float(c0)
    load = np.asarray(tensions, dtype=float).reshape(n_samples, 8) / STRANDS
    return load, float(c1), float(c0)


def _cable_vectors(q, theta, params):
    """Cable vectors d (N, 8, 3), R b (N, 8, 3) and sub-platform rotations (N, 8, 3, 3)."""
    cables = geometry.actuated_cable_geometry(params)
    base, platform, _ = split_parameters(theta)
    a = cables.a + base
    b = cables.b_local + platform
    t1, t2 = geometry.subplatform_angles(q[:, 3], q[:, 4])               # Eq. (4)-(5)
    angles = np.where(cables.sub[None, :] == 0, t1[:, None], t2[:, None])  # (N, 8)
    rot = geometry.rotation_z(angles)                                     # (N, 8, 3, 3)
    rb = np.einsum('nkij,kj->nki', rot, b)
    d = a[None] - q[:, None, :3] - rb
    return d, rb, rot, cables.sigma


def model_lengths(q, theta, params, tensions=None, compliance=(0.0, 0.0)):
    """
    Return the encoder lengths predicted by the calibration model (module docstring).

    Parameters
    ----------
    q : array_like, shape (N, 5)
        Poses [m, m, m, rad, rad].
    theta : array_like, shape (56,)
        Parameters [m].
    params : RobotParams
        Nominal robot parameters.
    tensions : array_like, shape (N, 8), optional
        Actuated tensions f_k [N] (pairs: sum of both strands); None: no stretch.
    compliance : (float, float)
        (c1 [1/N], c0 [m/N]) = (1 / EA, L_dead / EA).

    Returns
    -------
    ndarray, shape (N, 8)
        l_k [m].

    """
    q = np.asarray(q, dtype=float).reshape(-1, 5)
    d = _cable_vectors(q, theta, params)[0]
    length = np.linalg.norm(d, axis=-1)
    load, c1, c0 = _stretch_factors(tensions, len(q), compliance)
    return length * (1.0 - c1 * load) + theta[48:][None, :] - c0 * load


def model_jacobians(q, theta, params, tensions=None, compliance=(0.0, 0.0)):
    """
    Predicted lengths and their analytic derivatives in the poses and the parameters.

    Returns
    -------
    lengths : ndarray, shape (N, 8)
        l_k [m] (:func:`model_lengths`).
    jac_q : ndarray, shape (N, 8, 5)
        dl_k / dq: ``-u`` for p, ``-u . (e_z x R b)`` times (1, sigma_k) for (psi, theta).
    jac_theta : ndarray, shape (N, 8, 56)
        dl_k / dtheta: ``u`` for Da_k, ``-R^T u`` for Db_k, 1 for delta_k (each times
        the stretch factor ``1 - c1 f_k / n_k``, except delta).

    """
    q = np.asarray(q, dtype=float).reshape(-1, 5)
    n = len(q)
    d, rb, rot, sigma = _cable_vectors(q, theta, params)
    length = np.linalg.norm(d, axis=-1)
    u = d / length[..., None]
    load, c1, c0 = _stretch_factors(tensions, n, compliance)
    scale = 1.0 - c1 * load                                              # (N, 8)
    lengths = length * scale + theta[48:][None, :] - c0 * load
    # d(R b)/d theta_sub = e_z x (R b).
    drb = np.stack([-rb[..., 1], rb[..., 0], np.zeros_like(rb[..., 0])], axis=-1)
    dtheta_sub = -np.einsum('nki,nki->nk', u, drb)
    jac_q = np.empty((n, 8, 5))
    jac_q[..., :3] = -u
    jac_q[..., 3] = dtheta_sub                                           # Eq. (4)-(5)
    jac_q[..., 4] = dtheta_sub * sigma[None, :]
    jac_q *= scale[..., None]
    jac_theta = np.zeros((n, 8, N_PARAMETERS))
    rows = np.arange(8)
    for c in range(3):
        jac_theta[:, rows, 3 * rows + c] = u[..., c] * scale
    ru = np.einsum('nkji,nkj->nki', rot, u)                              # R^T u
    for c in range(3):
        jac_theta[:, rows, 24 + 3 * rows + c] = -ru[..., c] * scale
    jac_theta[:, rows, 48 + rows] = 1.0
    return lengths, jac_q, jac_theta


def gauge_basis(params):
    """
    Return an orthonormal basis of the 14 gauge directions of the parameter space.

    Directions that change no length at any pose (exact invariances of the model),
    before orthonormalisation: the common translation of all Da along x, y, z (3;
    equivalent to moving p); the rotation of all base anchors about the vertical
    axis through O (1, Da_k = e_z x a_k; moves p and psi); the rotation of the Db of
    sub-platform 1, then 2, about the local z axis (2, Db_k = e_z x b_k; moves
    theta1, theta2); and, per cable, the same vertical shift of both its anchors
    (8, Da_k,z = Db_k,z: R_z keeps e_z, so a_k - R b_k is unchanged). The sum of
    the last 8 is the common vertical shift of all Db plus the z translation.

    Returns
    -------
    ndarray, shape (56, 14)

    """
    cables = geometry.actuated_cable_geometry(params)
    g = np.zeros((N_PARAMETERS, 14))
    for k in range(8):
        for c in range(3):
            g[3 * k + c, c] = 1.0
        g[3 * k:3 * k + 3, 3] = np.cross((0.0, 0.0, 1.0), cables.a[k])
        rotation = np.cross((0.0, 0.0, 1.0), cables.b_local[k])
        g[24 + 3 * k:24 + 3 * k + 3, 4 + cables.sub[k]] = rotation
        g[3 * k + 2, 6 + k] = 1.0
        g[24 + 3 * k + 2, 6 + k] = 1.0
    basis, _ = np.linalg.qr(g)
    return basis


def _complements(jac_q):
    """Orthonormal complements (N, 8, 3) of the column spaces of jac_q (N, 8, 5)."""
    full, _ = np.linalg.qr(jac_q, mode='complete')
    return full[..., 5:]


def reduced_problem(residual, jac_q, jac_theta):
    """
    Eliminate the poses: reduced residual and identification Jacobian.

    Parameters
    ----------
    residual : ndarray, shape (N, 8)
        Model minus measured lengths [m].
    jac_q : ndarray, shape (N, 8, 5)
        Derivatives in the poses.
    jac_theta : ndarray, shape (N, 8, P)
        Derivatives in the parameters.

    Returns
    -------
    r_red : ndarray, shape (3N,)
        ``Q_i^T r_i`` stacked.
    j_red : ndarray, shape (3N, P)
        ``Q_i^T J_theta,i`` stacked; ``Q_i Q_i^T = I - J_q,i J_q,i^+``.

    """
    comp = _complements(jac_q)
    r_red = np.einsum('nki,nk->ni', comp, residual).reshape(-1)
    j_red = np.einsum('nki,nkp->nip', comp, jac_theta).reshape(-1, jac_theta.shape[-1])
    return r_red, j_red


@dataclasses.dataclass(frozen=True, eq=False)
class DwellSamples:
    """
    Quasi-static samples of a recording: means over the end of each dwell.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Mid time of each averaging window [s].
    lengths : ndarray, shape (N, 8)
        Mean encoder lengths [m].
    tensions : ndarray, shape (N, 8)
        Mean actuated tensions from the motor torques, ``-(tau + tau_f) / r_w``
        (Eq. 59 without acceleration; a stuck drive's part of the Coulomb band
        K_c / r_w is the uncertainty; for a sliding drive, the error of the model's
        K_c) [N].
    spread : ndarray, shape (N,)
        Largest range of a length within the window [m].
    signs : ndarray, shape (N, 8)
        Sign of each drive's rate in the window (creep samples), 0 at rest.

    """

    t: np.ndarray
    lengths: np.ndarray
    tensions: np.ndarray
    spread: np.ndarray
    signs: np.ndarray = None

    def __len__(self):
        """Return the number of samples N."""
        return len(self.t)


def dwell_samples(t, lengths, velocities, torques, winch_radius, coulomb=None, viscous=None,
                  window=0.1, min_dwell=0.3, speed_tolerance=2e-3, settle=0.02, creep=False,
                  min_creep_rate=2e-4, max_creep_rate=1e-2):
    """
    Find the dwells (all 8 drives at rest) of a recording and average their ends.

    With ``creep``, the samples are the ends of the creeps instead
    (:mod:`cdpr_planning.excitation`): stretches in which every drive turns, at
    ``min_creep_rate <= |rate| <= max_creep_rate`` (the moves between the poses
    are faster but for a moment), with the same sign pattern of the 8 rates
    throughout; the friction torque of Eq. (60) is then that of a sliding drive,
    known to the error of ``coulomb`` and ``viscous``.

    Parameters
    ----------
    t : array_like, shape (M,)
        Times [s], increasing.
    lengths, velocities, torques : array_like, shape (M, 8)
        Encoder lengths [m], drive rates [m/s] (NaN: estimated from the lengths)
        and commanded motor torques [N m].
    winch_radius : array_like, shape (8,)
        r_w [m].
    coulomb, viscous : array_like, shape (8,), optional
        K_c [N m] and K_v [N m s/rad] of Eq. (60): a drive that creeps (the
        integral action of a controller moving it slowly) has the friction torque
        ``-K_c sign(w) - K_v w``; a drive at rest the unknown part of [-K_c, K_c]
        (taken as 0). None: no friction term.
    window : float
        Averaging window at the end of each dwell [s].
    min_dwell : float
        Shortest stretch at rest that counts as a dwell [s].
    speed_tolerance : float
        Largest |rate| of a drive in a quasi-static sample [m/s] (2 mm/s: the
        creep of a drive under integral action; the moves run at up to 0.5 m/s).
    settle : float
        Time left out at the end of a dwell (before the next move starts) [s].
    creep : bool
        Sample the creeps (every drive moving, one sign pattern) instead of the dwells.
    min_creep_rate, max_creep_rate : float
        Smallest and largest |rate| of a creeping drive [m/s] (with ``creep``).

    Returns
    -------
    DwellSamples

    Raises
    ------
    CalibrationError
        Shapes or values that do not fit.

    """
    t = real_array('time', t, error=CalibrationError)
    if t.ndim != 1 or len(t) < 2 or np.any(np.diff(t) <= 0.0):
        raise CalibrationError('time must be an increasing vector of >= 2 samples')
    m = len(t)
    lengths = real_array('lengths', lengths, shape=(m, 8), error=CalibrationError)
    torques = real_array('torques', torques, shape=(m, 8), error=CalibrationError)
    velocities = real_array('velocities', velocities, shape=(m, 8), error=CalibrationError,
                            finite=False)
    r_w = real_array('winch radius', winch_radius, shape=(8,), error=CalibrationError,
                     low=0.0)
    window = real('window', window, CalibrationError, low=0.0, low_open=True)
    min_dwell = real('min_dwell', min_dwell, CalibrationError, low=window)
    if not np.all(np.isfinite(velocities)):
        velocities = np.gradient(lengths, t, axis=0)
    omega = velocities / r_w
    friction = np.zeros_like(torques)                                      # Eq. (60)
    if coulomb is not None:
        friction -= real_array('coulomb', coulomb, shape=(8,), error=CalibrationError,
                               low=0.0) * np.sign(omega)
    if viscous is not None:
        friction -= real_array('viscous', viscous, shape=(8,), error=CalibrationError,
                               low=0.0) * omega
    tension = -(torques + friction) / r_w                                  # Eq. (59), rest
    if creep:
        min_creep_rate = real('min_creep_rate', min_creep_rate, CalibrationError, low=0.0,
                              low_open=True)
        max_creep_rate = real('max_creep_rate', max_creep_rate, CalibrationError,
                              low=min_creep_rate)
        # Label of a cycle: its sign pattern (1..255 + 1) if every drive creeps, else 0.
        speed = np.abs(velocities)
        moving = np.all((speed >= min_creep_rate) & (speed <= max_creep_rate), axis=1)
        label = np.where(moving, 1 + (velocities > 0.0) @ (2 ** np.arange(8)), 0)
    else:
        label = np.all(np.abs(velocities) <= speed_tolerance, axis=1).astype(int)
    change = np.flatnonzero(np.diff(label)) + 1
    bounds = np.concatenate([[0], change, [m]])
    stretches = [(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if label[a]]
    out_t, out_l, out_f, out_s, out_sign = [], [], [], [], []
    for start, stop in stretches:
        t_end = t[stop - 1] - settle
        if t_end - t[start] < min_dwell - settle:
            continue
        pick = np.flatnonzero((t >= t_end - window) & (t <= t_end))
        pick = pick[(pick >= start) & (pick < stop)]
        if len(pick) < 2:
            continue
        out_t.append(float(np.mean(t[pick])))
        out_l.append(lengths[pick].mean(axis=0))
        out_f.append(tension[pick].mean(axis=0))
        out_s.append(float(np.max(np.ptp(lengths[pick], axis=0))))
        out_sign.append(np.sign(velocities[pick[-1]]) if creep else np.zeros(8))
    return DwellSamples(t=np.array(out_t), lengths=np.array(out_l).reshape(-1, 8),
                        tensions=np.array(out_f).reshape(-1, 8), spread=np.array(out_s),
                        signs=np.array(out_sign).reshape(-1, 8))


@dataclasses.dataclass(frozen=True, eq=False)
class CalibrationResult:
    """
    Identified parameters and the diagnostics of the identification.

    Attributes
    ----------
    theta : ndarray, shape (56,)
        Identified parameters [m] (unidentifiable directions at zero).
    base_offsets, platform_offsets : ndarray, shape (8, 3)
        Da, Db [m]. length_offsets : ndarray, shape (8,), delta [m].
    poses : ndarray, shape (N, 5)
        Estimated pose of each used sample [m, m, m, rad, rad].
    singular_values : ndarray, shape (56,)
        Of the reduced identification Jacobian at the solution, decreasing [m/m].
    threshold : float
        Singular values above it are identifiable.
    rank : int
        Number of identifiable directions.
    condition : float
        s_max / s_rank of the identifiable part.
    basis : ndarray, shape (56, rank)
        Orthonormal basis V_r of the identifiable subspace.
    residual_before, residual_after : ndarray, shape (N, 8)
        Model minus measured lengths with the nominal and the identified
        parameters, each with its own best poses [m]; NaN where a length was left
        out (slack).
    residual_fit : ndarray, shape (N, 8)
        The same with the least-squares solution over every direction the lengths
        see (stage 1 of :func:`identify`): the noise alone, if the model is right.
        ``residual_after`` also holds the effect of the directions left nominal.
    noise_std : float
        Residual standard deviation of the least-squares fit over every direction
        the lengths see, sqrt(|r_red|^2 / (3N - rank_seen)) [m].
    parameter_std : ndarray, shape (56,)
        Standard deviation of each identified parameter from noise_std and the SVD [m].
    iterations : int
    converged : bool
    compliance : (float, float)
        (c1 [1/N], c0 [m/N]) used for the stretch.
    theta_fit : ndarray, shape (56,)
        The least-squares solution of stage 1 over every seen direction [m]
        (weak directions with their large scatter; ``theta`` is its projection).
    used : ndarray of bool, shape (M,)
        Which of the M given samples were used (>= 6 taut cables).
    valid : ndarray of bool, shape (M, 8)
        Which lengths were used.
    all_samples : tuple
        The given (lengths (M, 8), initial poses (M, 5), tensions (M, 8) or None).

    """

    theta: np.ndarray
    poses: np.ndarray
    singular_values: np.ndarray
    threshold: float
    rank: int
    condition: float
    basis: np.ndarray
    residual_before: np.ndarray
    residual_fit: np.ndarray
    residual_after: np.ndarray
    noise_std: float
    parameter_std: np.ndarray
    iterations: int
    converged: bool
    compliance: tuple
    theta_fit: np.ndarray = None
    used: np.ndarray = None
    valid: np.ndarray = None
    all_samples: tuple = None

    @property
    def base_offsets(self):
        """Da (8, 3) [m]."""
        return self.theta[:24].reshape(8, 3)

    @property
    def platform_offsets(self):
        """Db (8, 3) [m]."""
        return self.theta[24:48].reshape(8, 3)

    @property
    def length_offsets(self):
        """Length offsets delta (8,) [m]."""
        return self.theta[48:]

    @staticmethod
    def rms_per_cable(residual):
        """RMS over the samples of each cable's residual (8,) [m]."""
        return np.sqrt(np.nanmean(np.asarray(residual) ** 2, axis=0))


def _weighted(weight, lengths, jac_q, jac_theta, measured):
    """Residual (N, 8) and Jacobians with the rows of left-out lengths zeroed."""
    return ((lengths - measured) * weight, jac_q * weight[..., None],
            jac_theta * weight[..., None])


def _solve_poses(q, measured, theta, params, tensions, compliance, weight=None,
                 iterations=50):
    """
    Gauss-Newton on the poses alone (parameters fixed); return (q, residual (N, 8)).

    Per sample, a step that does not lower that sample's squared residual is
    halved (up to 10 times), so that a poor starting pose does not diverge.
    """
    q = q.copy()
    if weight is None:
        weight = np.ones_like(measured)

    def costs(q_):
        lengths_ = model_lengths(q_, theta, params, tensions, compliance)
        return np.sum(((lengths_ - measured) * weight) ** 2, axis=1)

    current = costs(q)
    for _ in range(iterations):
        residual, jac_q, _ = _weighted(weight, *model_jacobians(
            q, theta, params, tensions, compliance), measured)
        step = _batch_lstsq(jac_q, residual)
        for _ in range(10):
            trial = costs(q - step)
            worse = trial > current * (1.0 + 1e-12) + 1e-30
            if not np.any(worse):
                break
            step[worse] *= 0.5
        better = ~worse
        q[better] -= step[better]
        current[better] = trial[better]
        if np.max(np.abs(step)) < 1e-12:
            break
    lengths = model_lengths(q, theta, params, tensions, compliance)
    return q, lengths - measured


def _batch_lstsq(jac, rhs):
    """Least-squares solutions (N, 5) of jac (N, 8, 5) x = rhs (N, 8) (pseudo-inverse)."""
    return np.einsum('nik,nk->ni', np.linalg.pinv(jac), rhs)


def static_tensions(q, tensions, params, theta=None, valid=None, signs=None):
    """
    Make the tensions of platforms at rest consistent with their statics (least change).

    A platform at rest is in equilibrium; its generalised forces (virtual work of
    the cable forces, ``-J_q^T f``, and of gravity) balance. The Schoenflies
    rotations (psi, theta) are about vertical axes, so gravity does work along z
    only, whatever the centre of mass::

        J_q,i^T f_i = -W e_z            (5 equations per sample i, W the weight [N])

    ``f = -tau / r_w`` of a drive at rest is off by its unknown part of the Coulomb
    band (Eq. 60): the smallest change that satisfies the five equations,
    ``f_i - J_i (J_i^T J_i)^-1 (J_i^T f_i + W e_z)``, removes 5 of the 8
    dimensions of that error. W is the least-squares weight over all samples (in
    the metric of that change), so that the model's mass need not be right. Cables
    taken as slack (``valid`` False) keep their tension, which still counts in the
    statics.

    Samples of sliding drives (``signs``, the creeps of
    :mod:`cdpr_planning.excitation`) are off by ``-s_k e_k`` instead, e_k the
    drive's error of the model's Coulomb friction ``(K_c,true - K_c) / r_w``
    (Eq. 59-60), the same in every sample: e (8,) is fitted with W (least
    squares in the same metric; the signs vary over the samples, so that it is
    observable), ``s_i e`` added to the tensions, and the rest corrected as above.

    Parameters
    ----------
    q : array_like, shape (N, 5)
        Poses [m, m, m, rad, rad].
    tensions : array_like, shape (N, 8)
        Actuated tensions from the motor torques [N] (pairs: sum).
    params : RobotParams
        Nominal model.
    theta : array_like, shape (56,), optional
        Geometry parameters (default zero).
    valid : array_like of bool, shape (N, 8), optional
        Cables taken as taut (default all).
    signs : array_like, shape (N, 8), optional
        Sign of each drive's rate, 0 at rest (default: all at rest).

    Returns
    -------
    tensions : ndarray, shape (N, 8)
        The corrected tensions [N].
    weight : float
        The fitted weight W [N].
    coulomb_error : ndarray, shape (8,)
        The fitted e [N] (zero without ``signs``).

    """
    q = np.asarray(q, dtype=float)
    f = np.asarray(tensions, dtype=float)
    theta = np.zeros(N_PARAMETERS) if theta is None else np.asarray(theta, dtype=float)
    mask = np.ones(f.shape, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    _, jac_q, _ = model_jacobians(q, theta, params)
    jac_taut = jac_q * mask[..., None]                       # only taut cables are changed
    metric = np.linalg.inv(np.einsum('nki,nkj->nij', jac_taut, jac_taut))
    # Imbalance r_i = J_i^T (f_i + s_i e) + W e_z = A_i x + b_i, x = (e, W): minimise
    # sum_i r_i^T M_i r_i (the squared size of the least changes below).
    signs = np.zeros_like(f) if signs is None else np.asarray(signs, dtype=float)
    fitted = np.any(signs != 0.0, axis=0)                    # drives seen sliding
    columns = np.concatenate([(jac_q * signs[..., None]).transpose(0, 2, 1)[:, :, fitted],
                              np.broadcast_to(np.eye(5)[2][None, :, None],
                                              (len(f), 5, 1))], axis=2)    # A_i (5, m + 1)
    generalised = np.einsum('nki,nk->ni', jac_q, f)          # b_i = J^T f, (N, 5)
    normal = np.einsum('nia,nij,njb->ab', columns, metric, columns)
    x = -np.linalg.solve(normal, np.einsum('nia,nij,nj->a', columns, metric, generalised))
    coulomb_error = np.zeros(8)
    coulomb_error[fitted] = x[:-1]
    weight = x[-1]
    f = f + signs * coulomb_error
    imbalance = generalised + np.einsum('nia,a->ni', columns, x)
    corrected = f - np.einsum('nki,nij,nj->nk', jac_taut, metric, imbalance)
    return corrected, float(weight), coulomb_error


def _initial_poses(measured, params, tensions, compliance, guesses=None):
    """
    Return the starting pose of every sample: nominal-model FK (Eq. 10-23, refined).

    With ``guesses`` (N, 5) (the commanded poses), each sample starts from
    whichever of the FK pose and its guess fits its 8 lengths better after
    Gauss-Newton: near the top of the workspace the FK's most plausible branch can
    be 0.1 m off in z with a residual of only 0.1 mm.

    The closed form ranks its branches by plausibility (theta in its range, the
    platform below the base); its best is taken. A sample whose lengths it refuses
    (a triangle inequality broken by the geometric errors) starts from whichever
    of the previous sample's pose and the centre of the workspace fits its 8
    lengths better after Gauss-Newton (:func:`_solve_poses`).
    """
    from cdpr_kinematics.forward_kinematics import forward_kinematics, NoRealSolutionError
    centre = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * math.pi])
    poses = np.empty((len(measured), 5))
    for i, lengths in enumerate(measured):
        try:
            poses[i] = forward_kinematics(lengths, params, tolerance=0.02).pose
            continue
        except NoRealSolutionError:
            pass
        starts = np.array([poses[i - 1] if i else centre, centre])
        load = None if tensions is None else np.repeat(tensions[i:i + 1], 2, axis=0)
        solved, residual = _solve_poses(starts, np.repeat(measured[i:i + 1], 2, axis=0),
                                        np.zeros(N_PARAMETERS), params, load, compliance)
        poses[i] = solved[int(np.argmin(np.sum(residual ** 2, axis=1)))]
    if guesses is None:
        return poses
    zero = np.zeros(N_PARAMETERS)
    from_fk, residual_fk = _solve_poses(poses, measured, zero, params, tensions, compliance)
    from_guess, residual_guess = _solve_poses(guesses, measured, zero, params, tensions,
                                              compliance)
    better = np.sum(residual_guess ** 2, axis=1) < np.sum(residual_fk ** 2, axis=1)
    return np.where(better[:, None], from_guess, from_fk)


def identify(lengths, params, tensions=None, cable_stiffness=DEFAULT_CABLE_STIFFNESS,
             dead_length=DEFAULT_DEAD_LENGTH, initial_poses=None, noise_std=None,
             max_std=DEFAULT_MAX_STD, min_tension=DEFAULT_MIN_TENSION, valid=None,
             max_iterations=30, tolerance=1e-10, prior_std=None, statics=True,
             pose_guesses=None, signs=None):
    """
    Identify Da, Db, delta from quasi-static length samples (module docstring).

    Two stages: (1) Gauss-Newton on poses and parameters, the poses eliminated,
    over every direction the lengths see at all (singular values above
    ``1e-4 s_max``: the gauges excluded), with a backtracking line search,
    which converges to the nonlinear least-squares solution theta_LS with a
    residual of pure noise, giving the noise estimate
    ``sqrt(|r_red|^2 / (3N - rank))``; (2) the identifiable directions are
    those with ``s_j > noise / max_std`` (their standard deviation
    ``noise / s_j`` is below ``max_std``), and the result is the
    projection ``V_r V_r^T theta_LS``: the other directions stay at nominal.

    With ``prior_std`` (the build tolerance sigma_p of one coordinate, the prior
    theta ~ N(0, sigma_p^2 I)), the result is instead the maximum a posteriori
    estimate of the linearised problem, ``argmin |J_red (theta - theta_LS)|^2 /
    sigma^2 + |theta|^2 / sigma_p^2``: in the SVD basis each seen direction of
    theta_LS is shrunk by ``s_j^2 / (s_j^2 + sigma^2 / sigma_p^2)`` (Tikhonov).
    A well-seen direction keeps its least-squares value, one seen far worse than
    the tolerance stays near nominal, and those in between are weighted by what
    the data say, where the projection would throw them away. The gauges stay
    zero. ``rank``, ``threshold`` and ``basis`` still report the identifiable
    directions (standard deviation below ``max_std``).

    Parameters
    ----------
    lengths : array_like, shape (N, 8)
        Encoder lengths of the samples [m]; N >= 12.
    params : RobotParams
        Nominal robot parameters.
    tensions : array_like, shape (N, 8), optional
        Actuated tensions [N] (pairs: sum); None: no stretch correction.
    cable_stiffness : float
        EA of one strand [N]; ``math.inf`` for rigid cables.
    dead_length : float
        Cable length from the drum to the exit point [m].
    initial_poses : array_like, shape (N, 5), optional
        Starting poses (default: FK of the nominal model).
    pose_guesses : array_like, shape (N, 5), optional
        Other starting poses (the commanded ones): per sample, the better fit of
        these and the FK's is the start (ignored with ``initial_poses``).
    min_tension : float
        A cable whose tension is below it [N] may be slack (its encoder then pays
        out more than the geometric length): its length is left out of that sample.
    valid : array_like of bool, shape (N, 8), optional
        Lengths to use (default: all, or those with ``tensions >= min_tension``).
        A sample with fewer than 6 valid lengths (no redundancy) is left out.
    noise_std : float, optional
        Standard deviation of one length sample [m] for the threshold; None: the
        residual estimate of stage (1), or DEFAULT_NOISE_STD when the residual has
        fewer than MIN_NOISE_DOF degrees of freedom.
    max_std : float
        Largest standard deviation accepted for an identified direction [m].
    prior_std : float, optional
        Standard deviation of one parameter coordinate before calibration [m] (the
        build tolerance); None: the projection on the identifiable directions.
    statics : bool
        Correct the tensions with the statics of the platform at rest
        (:func:`static_tensions`, at the poses that fit the nominal model) before
        the stretch is computed; a sample whose correction exceeds
        ``MAX_STATIC_CORRECTION`` or makes a taut cable's tension negative (its pose
        is doubtful) keeps its tensions.
        False: use them as given.
    signs : array_like, shape (N, 8), optional
        Sign of each drive's rate in each sample, 0 at rest (``DwellSamples.signs``):
        the statics also fit each sliding drive's error of the model's Coulomb
        friction (:func:`static_tensions`). None: all at rest.
    max_iterations : int
        Largest number of Gauss-Newton iterations.
    tolerance : float
        Convergence bound on the largest parameter step [m].

    Returns
    -------
    CalibrationResult

    Raises
    ------
    CalibrationError
        Too few samples, bad shapes or values, FK failure at the start.

    """
    measured = real_array('lengths', lengths, error=CalibrationError)
    if measured.ndim != 2 or measured.shape[1] != 8:
        raise CalibrationError('lengths must have shape (N, 8), got %s' % (measured.shape,))
    n = len(measured)
    if n < 12:
        raise CalibrationError('%d quasi-static samples: at least 12 are needed for the 56 '
                               'parameters (3 redundant lengths per sample)' % n)
    if tensions is not None:
        tensions = real_array('tensions', tensions, shape=(n, 8), error=CalibrationError)
    min_tension = real('min_tension', min_tension, CalibrationError)
    if valid is None:
        valid = np.ones((n, 8), dtype=bool) if tensions is None else tensions >= min_tension
    valid = np.asarray(valid, dtype=bool)
    if valid.shape != (n, 8):
        raise CalibrationError('valid must have shape (%d, 8), got %s' % (n, valid.shape))
    used = np.sum(valid, axis=1) >= 6
    if np.sum(used) < 12:
        raise CalibrationError('%d samples with at least 6 taut cables: at least 12 are needed'
                               % np.sum(used))
    ea = real('cable_stiffness', cable_stiffness, CalibrationError, low=0.0, low_open=True,
              finite=False)
    dead = real('dead_length', dead_length, CalibrationError, low=0.0)
    if noise_std is not None:
        noise_std = real('noise_std', noise_std, CalibrationError, low=0.0, low_open=True)
    max_std = real('max_std', max_std, CalibrationError, low=0.0, low_open=True)
    if prior_std is not None:
        prior_std = real('prior_std', prior_std, CalibrationError, low=0.0, low_open=True)
    compliance = (0.0, 0.0) if math.isinf(ea) or tensions is None else (1.0 / ea, dead / ea)
    if initial_poses is None:
        if pose_guesses is not None:
            pose_guesses = real_array('pose_guesses', pose_guesses, shape=(n, 5),
                                      error=CalibrationError)
        q = _initial_poses(measured, params, tensions, compliance, pose_guesses)
    else:
        q = real_array('initial poses', initial_poses, shape=(n, 5), error=CalibrationError)
    all_measured, all_q, all_tensions = measured, q, tensions
    measured, q = measured[used], q[used]
    tensions = None if tensions is None else tensions[used]
    weight = valid[used].astype(float)                                   # (N_used, 8)
    theta = np.zeros(N_PARAMETERS)
    q, before = _solve_poses(q, measured, theta, params, tensions, compliance, weight)
    if tensions is not None and statics:
        if signs is not None:
            signs = real_array('signs', signs, shape=(n, 8), error=CalibrationError)[used]
        balanced, _, _ = static_tensions(q, tensions, params, valid=valid[used], signs=signs)
        plausible = ((np.max(np.abs(balanced - tensions), axis=1) <= MAX_STATIC_CORRECTION)
                     & np.all((balanced >= 0.0) | ~valid[used], axis=1))
        tensions = np.where(plausible[:, None], balanced, tensions)
        q, before = _solve_poses(q, measured, theta, params, tensions, compliance, weight)
    converged = False
    iterations = 0

    def cost(theta_, q_):
        lengths_ = model_lengths(q_, theta_, params, tensions, compliance)
        return float(np.sum(((lengths_ - measured) * weight) ** 2))

    current = cost(theta, q)
    for iterations in range(1, max_iterations + 1):
        residual, jac_q, jac_theta = _weighted(weight, *model_jacobians(
            q, theta, params, tensions, compliance), measured)
        r_red, j_red = reduced_problem(residual, jac_q, jac_theta)
        u, s, vt = np.linalg.svd(j_red, full_matrices=False)
        rank = int(np.sum(s > SEEN_RELATIVE * s[0]))
        # Minimum-norm parameters of the linearised problem: theta_new = V c,
        # |r_red + J_red (theta_new - theta)| minimal (gauge components zero).
        c = -(u[:, :rank].T @ (r_red - j_red @ theta)) / s[:rank]
        step_theta = vt[:rank].T @ c - theta
        # Poses: Gauss-Newton step of the full problem, given the parameter step.
        step_q = _batch_lstsq(jac_q, residual + jac_theta @ step_theta)
        # Backtracking: halve the step until the cost decreases.
        for _ in range(12):
            trial = cost(theta + step_theta, q - step_q)
            if trial <= current * (1.0 + 1e-12):
                break
            step_theta, step_q = 0.5 * step_theta, 0.5 * step_q
        else:
            converged = True            # no decrease along the step: at the minimum
            break
        theta, q, current = theta + step_theta, q - step_q, trial
        if np.max(np.abs(step_theta)) < tolerance and np.max(np.abs(step_q)) < 1e-9:
            converged = True
            break
    residual, jac_q, jac_theta = _weighted(weight, *model_jacobians(
        q, theta, params, tensions, compliance), measured)
    r_red, j_red = reduced_problem(residual, jac_q, jac_theta)
    _, s, vt = np.linalg.svd(j_red, full_matrices=False)
    seen = int(np.sum(s > SEEN_RELATIVE * s[0]))
    redundant = int(np.sum(weight)) - 5 * len(q)
    sigma = float(np.sqrt(np.sum(r_red ** 2) / max(redundant - seen, 1)))
    if noise_std is None:
        # Too few redundant lengths for a noise estimate: the documented default.
        noise_std = sigma if redundant - seen >= MIN_NOISE_DOF else DEFAULT_NOISE_STD
    threshold = max(noise_std / max_std, SEEN_RELATIVE * s[0])
    rank = int(np.sum(s > threshold))
    basis = vt[:rank].T
    theta_fit = theta
    if prior_std is None:
        theta = basis @ (basis.T @ theta)
        std = sigma * np.sqrt(np.sum((basis / s[:rank]) ** 2, axis=1))
    else:
        # MAP of the linearised problem (docstring): Tikhonov shrinkage per direction.
        seen_basis, s_seen = vt[:seen].T, s[:seen]
        ridge = (noise_std / prior_std) ** 2
        theta = seen_basis @ (s_seen ** 2 / (s_seen ** 2 + ridge) * (seen_basis.T @ theta))
        # Posterior standard deviation: noise through (J^T J + ridge I)^-1 over the seen
        # directions, the prior itself in the unseen ones (the gauges).
        posterior = np.sum(seen_basis ** 2 * (noise_std ** 2 / (s_seen ** 2 + ridge)), axis=1)
        unseen = np.clip(1.0 - np.sum(seen_basis ** 2, axis=1), 0.0, None)
        std = np.sqrt(posterior + unseen * prior_std ** 2)
    q, after = _solve_poses(q, measured, theta, params, tensions, compliance, weight)
    return CalibrationResult(
        theta=theta, poses=q, singular_values=s, threshold=float(threshold), rank=rank,
        condition=float(s[0] / s[rank - 1]) if rank else math.inf, basis=basis,
        residual_before=np.where(weight > 0, before, np.nan),
        residual_fit=np.where(weight > 0, residual, np.nan), theta_fit=theta_fit,
        residual_after=np.where(weight > 0, after, np.nan), noise_std=sigma,
        parameter_std=std, iterations=iterations, converged=converged, compliance=compliance,
        used=used, valid=valid, all_samples=(all_measured, all_q, all_tensions))


def imu_yaw_offset(poses, sample_times, imu_times, imu_yaw, params, window=0.1):
    """
    Offset between the IMU yaw and phi of the calibrated poses (Eq. 6).

    The mean over the samples of ``wrap(yaw - phi(q_i))``, the yaw averaged over
    ``window`` around each sample: the IMU bias plus the combination
    ``(1 - eta) eps1 + eta eps2`` of the sub-platform rotation gauges.

    Returns
    -------
    offset : float
        [rad], or NaN without IMU samples.
    spread : float
        Standard deviation of the per-sample offsets [rad].

    """
    imu_times = np.asarray(imu_times, dtype=float)
    imu_yaw = np.asarray(imu_yaw, dtype=float)
    if imu_times.size == 0:
        return math.nan, math.nan
    phi = geometry.end_effector_angle(poses[:, 3], poses[:, 4], params)
    offsets = []
    for t_i, phi_i in zip(np.asarray(sample_times, dtype=float), phi):
        pick = np.abs(imu_times - t_i) <= 0.5 * window
        if np.any(pick):
            diff = geometry.wrap_angle(imu_yaw[pick] - phi_i)
            offsets.append(math.atan2(np.mean(np.sin(diff)), np.mean(np.cos(diff))))
    if not offsets:
        return math.nan, math.nan
    offsets = np.array(offsets)
    mean = math.atan2(np.mean(np.sin(offsets)), np.mean(np.cos(offsets)))
    return float(mean), float(np.std(geometry.wrap_angle(offsets - mean)))


def truth_comparison(result, truth):
    """
    Compare identified and true parameters, against the truth and its identifiable part.

    Parameters
    ----------
    result : CalibrationResult
        The identification.
    truth : array_like, shape (56,)
        True parameters [m] (a simulation's record).

    Returns
    -------
    dict
        ``error`` (56,) identified - true; ``error_projected`` (56,) its identifiable
        part ``V_r V_r^T (identified - true)`` (for the projection estimate, identified
        minus ``V_r V_r^T`` true; the maximum a posteriori estimate also moves the weak
        directions, whose error is in ``error`` only); ``max_error``,
        ``max_error_projected`` [m]; ``truth_outside`` the norm of the truth outside the
        identifiable subspace [m].

    """
    truth = real_array('true parameters', truth, shape=(N_PARAMETERS,), error=CalibrationError)
    projected = result.basis @ (result.basis.T @ truth)
    error = result.theta - truth
    error_projected = result.basis @ (result.basis.T @ error)
    return {'error': error, 'error_projected': error_projected,
            'max_error': float(np.max(np.abs(error))),
            'max_error_projected': float(np.max(np.abs(error_projected))),
            'truth_outside': float(np.linalg.norm(truth - projected))}


def nominal_params(params):
    """Return ``params`` without calibration offsets (the nominal structure, Eq. 1-2)."""
    if not geometry.actuated_cable_geometry(params).calibrated:
        return params
    return params.replace(base_anchor_offsets=np.zeros((8, 3)),
                          platform_anchor_offsets=np.zeros((8, 3)),
                          length_offsets=np.zeros(8))


def calibrated_params(params, result):
    """Return the nominal ``params`` with the identified offsets of ``result``."""
    return nominal_params(params).replace(base_anchor_offsets=result.base_offsets,
                                          platform_anchor_offsets=result.platform_offsets,
                                          length_offsets=result.length_offsets)
