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
Closed-form forward kinematics of the Schoenflies CDPR, Eq. (10)-(23).

Each sub-platform is solved on its own from four cable lengths:

- sub-platform 1: B12 hangs from A12 (l1) and A13 = A32 (l13); B32 hangs from
  A32 (l3) and A33 = A12 (l33);
- sub-platform 2: B22 hangs from A22 (l2) and A23 = A42 (l23); B42 hangs from
  A42 (l4) and A43 = A22 (l43).

Projecting along the base diagonal n1 (Eq. 15-16) gives a triangle whose two
mirror images (the +/- of Eq. 20-21, symmetric about the vertical plane of
the diagonal) are the two branches of each sub-platform. The true pose is
the pair of branches whose positions coincide (the sub-platforms are
articulated at P); for noisy lengths the closest pair is averaged and
optionally refined by Gauss-Newton steps on all 8 lengths (the compiled kernel
of :mod:`cdpr_kinematics.fk_refinement`).

Branch choice: candidates are ranked first by plausibility (internal angle
0 < theta < pi, the sub-platforms cannot pass through each other, and
|psi| < pi/2, a platform turned half a turn would cross its cables) and then
by the distance between the two sub-platform positions. Both mirrored
branches may reproduce all 8 lengths exactly on the planes x = +/- y (for a
square base), which is why plausibility comes first.
Solutions with the platform above the base anchors are not generated: the
paper's arccos choice (Eq. 18-21) keeps the suspended platform below them.

Calibration (:mod:`cdpr_kinematics.params`): the closed form needs the
nominal structure (a_13 = a_32 and the like, Eq. 1; planar anchors, Eq. 2),
which calibration offsets break by millimetres. It is therefore solved with
the nominal geometry for the lengths minus the length offsets delta_k, and
the Gauss-Newton steps (on the calibrated model: anchors, 0b_y and delta_k)
take that start onto the calibrated pose. For calibrated parameters the
refinement is done even with ``refine=False``: the closed form alone would
be a pose of the wrong geometry, off by about the offsets.
"""

from dataclasses import dataclass, field
import math

from cdpr_kinematics.fk_refinement import refine_pose
from cdpr_kinematics.geometry import actuated_cable_geometry, base_attachment_points, wrap_angle
from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.jacobian import pose_jacobian
from cdpr_kinematics.validation import as_batch, ModelInputError
import numpy as np

__all__ = ['FKBatchResult', 'FKCandidate', 'FKResult', 'NoRealSolutionError',
           'forward_kinematics', 'forward_kinematics_batch', 'forward_kinematics_candidates']


class NoRealSolutionError(ValueError):
    """The cable lengths admit no real pose (a triangle inequality is violated)."""


@dataclass(frozen=True)
class FKCandidate:
    """
    One closed-form combination of sub-platform branches.

    Attributes
    ----------
    pose : ndarray, shape (5,)
        (x, y, z, psi, theta) [m, m, m, rad, rad], position averaged over
        the two sub-platforms.
    branch : tuple of int
        (+1 or -1, +1 or -1): sign of Eq. (20) for sub-platform 1 and 2.
    mismatch : float
        Distance between the positions of P from the two sub-platforms [m]
        (zero for consistent lengths and the true branch pair).
    plausible : bool
        0 < theta < pi and |psi| < pi/2.

    """

    pose: np.ndarray
    branch: tuple
    mismatch: float
    plausible: bool


@dataclass(frozen=True)
class FKResult:
    """
    Result of :func:`forward_kinematics`.

    Attributes
    ----------
    pose : ndarray, shape (5,)
        (x, y, z, psi, theta) [m, m, m, rad, rad].
    residual : ndarray, shape (8,)
        ``cable_lengths(pose) - lengths`` [m].
    rms : float
        Root mean square of ``residual`` [m].
    mismatch : float
        Closed-form disagreement of the two sub-platform positions [m]
        (of the nominal structure: with calibration offsets not zero even
        for exact lengths).
    branch : tuple of int
        Chosen signs of Eq. (20) for sub-platform 1 and 2.
    iterations : int
        Gauss-Newton iterations done (0: closed form was exact).
    phi : float
        End-effector angle, Eq. (6) [rad].
    candidates : tuple of FKCandidate
        All closed-form branch combinations, best first (built on access
        from ``raw_candidates``, the sorted tuples kept by the solver).

    """

    pose: np.ndarray
    residual: np.ndarray
    rms: float
    mismatch: float
    branch: tuple
    iterations: int
    phi: float
    raw_candidates: list = field(repr=False, compare=False)

    @property
    def candidates(self):
        """Return every closed-form branch combination, best first (tuple of FKCandidate)."""
        return _as_candidates(self.raw_candidates)


def _configuration(theta1, theta2):
    """Return (psi, theta) from (theta1, theta2), inverse of Eq. (4)-(5), wrapped."""
    theta = wrap_angle(theta2 - theta1)
    return wrap_angle(theta1 + 0.5 * theta), theta


class _SubplatformConstants:
    __slots__ = ('anchor', 'n1', 'n2', 'z_offset', 'cables', 'name')

    def __init__(self, anchor, other, z_offset, cables, name):
        d = [o - a for o, a in zip(other, anchor)]
        length = math.sqrt(sum(v * v for v in d))
        self.anchor = tuple(float(v) for v in anchor)
        self.n1 = tuple(v / length for v in d)                          # Eq. (15)
        self.n2 = (self.n1[1], -self.n1[0], 0.0)                         # Eq. (16): n1 x z
        self.z_offset = float(z_offset)
        self.cables = cables
        self.name = name


def _fk_constants(params):
    const = params.cache.get('fk_constants')
    if const is None:
        a = base_attachment_points(params)          # nominal structure, Eq. (1)
        la4 = math.hypot(params.L_A1, params.L_A2)                      # Eq. (10)
        # cables: indices into the 8 lengths of (B_a to first, B_a to second,
        # B_b to first, B_b to second) anchors.
        sub1 = _SubplatformConstants(a[0, 1], a[2, 1], 0.5 * params.L_B2, (0, 4, 6, 2),
                                     'sub-platform 1 (l1, l13, l33, l3)')
        sub2 = _SubplatformConstants(a[1, 1], a[3, 1], 0.5 * params.L_B2 - params.dL_B,
                                     (1, 5, 7, 3), 'sub-platform 2 (l2, l23, l43, l4)')
        const = (la4, sub1, sub2)
        params.cache['fk_constants'] = const
    return const


def _height(first, second, la4, tol, what):
    """Return (w, h) of a cable triangle over the diagonal, Eq. (11)-(14)."""
    w = (first * first + la4 * la4 - second * second) / (2.0 * la4)
    h2 = first * first - w * w
    if h2 < -2.0 * first * tol:
        raise NoRealSolutionError(
            'cable lengths admit no real solution: %s; triangle inequality violated by '
            '%.3g m (allowed %.3g m)' % (what, math.sqrt(-h2), tol))
    return w, math.sqrt(max(h2, 0.0))


def _solve_subplatform(lengths, sub, la4, lb1, tol):
    """Return the two branches [(sign, p (3,), angle)] of one sub-platform."""
    ia, ja, ib, jb = sub.cables
    w_a, h_a = _height(lengths[ia], lengths[ja], la4, tol, sub.name + ', first point')
    w_b, h_b = _height(lengths[ib], lengths[jb], la4, tol, sub.name + ', second point')
    dw = w_a - w_b
    h13_2 = lb1 * lb1 - dw * dw                                           # Eq. (17)
    if h13_2 < -2.0 * lb1 * tol:
        raise NoRealSolutionError(
            'cable lengths admit no real solution: %s; the attachment points would be '
            '%.4g m apart along the diagonal, more than L_B1 = %.4g m'
            % (sub.name, abs(dw), lb1))
    h13 = math.sqrt(max(h13_2, 0.0))
    if h13 < 1e-9 or h_a < 1e-9 or h_b < 1e-9:
        raise NoRealSolutionError(
            'cable lengths of %s give a singular configuration (platform line parallel '
            'to the base diagonal or a point on the diagonal): pose not determined' % sub.name)
    # Triangle A' B_a' B_b' in the projection plane (Eq. 18-19), with tolerance.
    if abs(h_a - h_b) > h13 + tol or h13 > h_a + h_b + tol:
        raise NoRealSolutionError(
            'cable lengths admit no real solution: %s; projected triangle (%.4g, %.4g, '
            '%.4g) m violates the triangle inequality' % (sub.name, h_a, h_b, h13))
    cos_a = min(1.0, max(-1.0, (h_a * h_a + h13 * h13 - h_b * h_b) / (2.0 * h_a * h13)))
    cos_b = min(1.0, max(-1.0, (h_b * h_b + h13 * h13 - h_a * h_a) / (2.0 * h_b * h13)))
    sin_a = math.sqrt(1.0 - cos_a * cos_a)                                # xi_1, Eq. (18)
    sin_b = math.sqrt(1.0 - cos_b * cos_b)                                # xi_3, Eq. (19)
    ax, ay, az = sub.anchor
    n1x, n1y, _ = sub.n1
    n2x, n2y, _ = sub.n2
    out = []
    for sign in (1, -1):
        ua = sign * h_a * cos_a                                           # Eq. (20)
        ub = -sign * h_b * cos_b                                          # Eq. (21)
        rax = ax + w_a * n1x + ua * n2x
        ray = ay + w_a * n1y + ua * n2y
        raz = az - h_a * sin_a
        rbx = ax + w_b * n1x + ub * n2x
        rby = ay + w_b * n1y + ub * n2y
        rbz = az - h_b * sin_b
        p = (0.5 * (rax + rbx), 0.5 * (ray + rby), 0.5 * (raz + rbz) + sub.z_offset)  # (22)
        angle = math.atan2(ray - rby, rax - rbx)                          # Eq. (23)
        out.append((sign, p, angle))
    return out


def _check_lengths(lengths):
    try:
        array = np.asarray(lengths, dtype=float)
    except (TypeError, ValueError) as error:
        raise ModelInputError('cable lengths must be 8 numbers [m], got %r'
                              % (lengths,)) from error
    if array.shape != (8,):
        raise ModelInputError('cable lengths must have shape (8,), got %s' % (array.shape,))
    values = array.tolist()
    if not all(map(math.isfinite, values)):
        raise ModelInputError('cable lengths contain NaN or infinite values: %s' % values)
    if min(values) <= 0.0:
        raise NoRealSolutionError('cable lengths must be > 0 m, got %s' % values)
    return values


def forward_kinematics_candidates(lengths, params, tolerance=1e-3):
    """
    Return every closed-form branch combination, best first (Eq. 10-23).

    Parameters
    ----------
    lengths : array_like, shape (8,)
        Actuated cable lengths (l1, l2, l3, l4, l13, l23, l33, l43) [m].
    params : RobotParams
        Robot parameters.
    tolerance : float
        Slack [m] allowed in the triangle inequalities (measurement noise,
        encoder quantisation); beyond it the lengths are rejected.

    Returns
    -------
    tuple of FKCandidate
        Four combinations (2 branches x 2 sub-platforms), ranked by
        plausibility, then by mismatch. With calibration offsets: of the
        nominal structure for ``lengths - delta`` (see the module doc).

    Raises
    ------
    NoRealSolutionError
        Non-finite or non-positive lengths, wrong shape, violated triangle
        inequalities, singular configuration.

    """
    return _candidates(_check_lengths(lengths), params, tolerance)


def _nominal_lengths(values, geo):
    """Return the lengths the closed form solves: ``values - delta`` (values if nominal)."""
    if not geo.calibrated:
        return values
    return [v - d for v, d in zip(values, geo.delta.tolist())]


def _raw_candidates(values, params, tolerance):
    """Return the four combinations as sorted tuples (implausible, mismatch, pose, branch)."""
    values = _nominal_lengths(values, actuated_cable_geometry(params))
    la4, sub1, sub2 = _fk_constants(params)
    first = _solve_subplatform(values, sub1, la4, params.L_B1, tolerance)
    second = _solve_subplatform(values, sub2, la4, params.L_B1, tolerance)
    raw = []
    for s1, p1, t1 in first:
        for s2, p2, t2 in second:
            psi, theta = _configuration(t1, t2)
            plausible = 0.0 < theta < math.pi and abs(psi) < 0.5 * math.pi
            pose = [0.5 * (p1[0] + p2[0]), 0.5 * (p1[1] + p2[1]), 0.5 * (p1[2] + p2[2]),
                    psi, theta]
            raw.append((not plausible, math.dist(p1, p2), pose, (s1, s2)))
    raw.sort(key=lambda c: (c[0], c[1]))
    return raw


def _as_candidates(raw):
    return tuple(FKCandidate(np.array(pose), branch, mismatch, not implausible)
                 for implausible, mismatch, pose, branch in raw)


def _candidates(values, params, tolerance):
    return _as_candidates(_raw_candidates(values, params, tolerance))


def forward_kinematics(lengths, params, refine=True, tolerance=1e-3, max_iterations=8):
    """
    Return the pose that produces the given cable lengths (closed form, Eq. 10-23).

    Parameters
    ----------
    lengths : array_like, shape (8,)
        Actuated cable lengths (l1, l2, l3, l4, l13, l23, l33, l43) [m],
        e.g. measured by the encoders.
    params : RobotParams
        Robot parameters.
    refine : bool
        If True, Gauss-Newton steps on all 8 lengths (least squares) refine
        the closed-form pose when the lengths are not exactly consistent.
        Calibrated ``params`` are always refined (see the module doc).
    tolerance : float
        Slack [m] allowed in the triangle inequalities.
    max_iterations : int
        Maximum number of Gauss-Newton iterations.

    Returns
    -------
    FKResult

    Raises
    ------
    NoRealSolutionError
        If the lengths admit no real solution (see
        :func:`forward_kinematics_candidates`). Never returns NaN.

    """
    values = _check_lengths(lengths)
    raw = _raw_candidates(values, params, tolerance)
    _, mismatch, start, branch = raw[0]
    if not refine and actuated_cable_geometry(params).calibrated:
        refine = True                   # the closed form is of the nominal structure
    # Compiled Gauss-Newton; with 0 iterations the residual of the closed form only.
    pose, residual, cost, iterations = refine_pose(start, values, params,
                                                   max_iterations if refine else 0)
    q = pose.tolist()
    if not (math.isfinite(cost) and all(map(math.isfinite, q))):
        raise NoRealSolutionError('forward kinematics did not converge for lengths %s'
                                  % values)
    psi, theta = _configuration(q[3] - 0.5 * q[4], q[3] + 0.5 * q[4])
    pose[3] = psi
    pose[4] = theta
    rms = math.sqrt(cost / 8.0)
    # Eq. (6)
    phi = psi + (params.eta - 0.5) * theta + (params.phi0 - params.theta10) \
        - params.eta * (params.theta20 - params.theta10)
    return FKResult(pose, residual, rms, mismatch, branch, iterations, phi, raw)


@dataclass(frozen=True)
class FKBatchResult:
    """
    Result of :func:`forward_kinematics_batch`.

    Attributes
    ----------
    pose : ndarray, shape (..., 5)
        (x, y, z, psi, theta) [m, m, m, rad, rad]; NaN only where ``ok`` is
        False (``on_error='mask'``).
    rms : ndarray, shape (...)
        Root mean square residual of the 8 lengths [m].
    mismatch : ndarray, shape (...)
        Closed-form disagreement of the two sub-platform positions [m].
    ok : ndarray of bool, shape (...)
        False where the lengths admit no real solution.

    """

    pose: np.ndarray
    rms: np.ndarray
    mismatch: np.ndarray
    ok: np.ndarray


def _subplatform_batch(lengths, sub, la4, lb1, tol):
    """Vectorised :func:`_solve_subplatform`: branches (2, N, 3) positions, (2, N) angles, ok."""
    ia, ja, ib, jb = sub.cables
    la, sa, lb, sb = lengths[:, ia], lengths[:, ja], lengths[:, ib], lengths[:, jb]
    w_a = (la * la + la4 * la4 - sa * sa) / (2.0 * la4)                    # Eq. (11)
    w_b = (lb * lb + la4 * la4 - sb * sb) / (2.0 * la4)                    # Eq. (13)
    ha2 = la * la - w_a * w_a                                              # Eq. (12)
    hb2 = lb * lb - w_b * w_b                                              # Eq. (14)
    h13_2 = lb1 * lb1 - (w_a - w_b) ** 2                                   # Eq. (17)
    ok = (ha2 >= -2.0 * la * tol) & (hb2 >= -2.0 * lb * tol) & (h13_2 >= -2.0 * lb1 * tol)
    h_a = np.sqrt(np.maximum(ha2, 0.0))
    h_b = np.sqrt(np.maximum(hb2, 0.0))
    h13 = np.sqrt(np.maximum(h13_2, 0.0))
    ok &= (h13 >= 1e-9) & (h_a >= 1e-9) & (h_b >= 1e-9)
    ok &= (np.abs(h_a - h_b) <= h13 + tol) & (h13 <= h_a + h_b + tol)
    safe = np.where(ok, 1.0, 0.0)
    den_a = np.where(ok, 2.0 * h_a * h13, 1.0)
    den_b = np.where(ok, 2.0 * h_b * h13, 1.0)
    cos_a = np.clip((h_a * h_a + h13 * h13 - h_b * h_b) / den_a * safe, -1.0, 1.0)   # (18)
    cos_b = np.clip((h_b * h_b + h13 * h13 - h_a * h_a) / den_b * safe, -1.0, 1.0)   # (19)
    sin_a = np.sqrt(1.0 - cos_a * cos_a)
    sin_b = np.sqrt(1.0 - cos_b * cos_b)
    anchor = np.array(sub.anchor)
    n1 = np.array(sub.n1)
    n2 = np.array(sub.n2)
    z = np.array([0.0, 0.0, 1.0])
    positions = np.empty((2,) + la.shape + (3,))
    angles = np.empty((2,) + la.shape)
    for index, sign in enumerate((1.0, -1.0)):
        r_a = (anchor + (w_a[:, None] * n1) + (sign * h_a * cos_a)[:, None] * n2
               - (h_a * sin_a)[:, None] * z)                               # Eq. (20)
        r_b = (anchor + (w_b[:, None] * n1) - (sign * h_b * cos_b)[:, None] * n2
               - (h_b * sin_b)[:, None] * z)                               # Eq. (21)
        positions[index] = 0.5 * (r_a + r_b) + sub.z_offset * z             # Eq. (22)
        d = r_a - r_b
        angles[index] = np.arctan2(d[:, 1], d[:, 0])                       # Eq. (23)
    return positions, angles, ok


def forward_kinematics_batch(lengths, params, refine=True, tolerance=1e-3, max_iterations=8,
                             on_error='raise'):
    """
    Return the poses of many sets of cable lengths in one vectorised call.

    Same method as :func:`forward_kinematics` (closed form for both branches
    of both sub-platforms, plausibility then consistency, Gauss-Newton on all
    8 lengths), for post-processing whole experiments (e.g. the paper's
    Figure 9).

    Parameters
    ----------
    lengths : array_like, shape (..., 8)
        Actuated cable lengths [m].
    params : RobotParams
        Robot parameters.
    refine : bool
        Gauss-Newton refinement on all 8 lengths (always for calibrated ``params``).
    tolerance : float
        Slack [m] allowed in the triangle inequalities.
    max_iterations : int
        Maximum number of Gauss-Newton iterations.
    on_error : {'raise', 'mask'}
        ``'raise'``: :class:`NoRealSolutionError` naming the first bad sample;
        ``'mask'``: ``ok`` False and NaN pose for the bad samples.

    Returns
    -------
    FKBatchResult

    """
    if on_error not in ('raise', 'mask'):
        raise ModelInputError("on_error must be 'raise' or 'mask', got %r" % (on_error,))
    array = as_batch('cable lengths', lengths, (8,))
    shape = array.shape[:-1]
    flat = array.reshape(-1, 8)
    geo = actuated_cable_geometry(params)
    nominal = flat - geo.delta if geo.calibrated else flat       # closed form: see module
    refine = refine or geo.calibrated
    la4, sub1, sub2 = _fk_constants(params)
    p1, t1, ok1 = _subplatform_batch(nominal, sub1, la4, params.L_B1, tolerance)
    p2, t2, ok2 = _subplatform_batch(nominal, sub2, la4, params.L_B1, tolerance)
    ok = ok1 & ok2 & np.all(flat > 0.0, axis=-1)
    if on_error == 'raise' and not ok.all():
        bad = int(np.argmin(ok))
        try:
            forward_kinematics_candidates(flat[bad], params, tolerance)
        except NoRealSolutionError as error:
            raise NoRealSolutionError('sample %d: %s' % (bad, error)) from error
        raise NoRealSolutionError('sample %d: cable lengths admit no real solution' % bad)
    # All four combinations (i: sub-platform 1 branch, j: sub-platform 2 branch).
    mismatch = np.linalg.norm(p1[:, None] - p2[None, :], axis=-1)          # (2, 2, N)
    theta = wrap_angle(t2[None, :] - t1[:, None])
    psi = wrap_angle(t1[:, None] + 0.5 * theta)
    plausible = (theta > 0.0) & (theta < np.pi) & (np.abs(psi) < 0.5 * np.pi)
    score = np.where(plausible, 0.0, 1e6) + mismatch
    best = np.argmin(score.reshape(4, -1), axis=0)
    i, j = best // 2, best % 2
    n = np.arange(flat.shape[0])
    pose = np.empty((flat.shape[0], 5))
    pose[:, :3] = 0.5 * (p1[i, n] + p2[j, n])
    pose[:, 3] = psi[i, j, n]
    pose[:, 4] = theta[i, j, n]
    best_mismatch = mismatch[i, j, n]
    pose[~ok] = (0.0, 0.0, 0.0, 0.0, 0.5 * np.pi)       # placeholder, masked below
    residual = cable_lengths(pose, params) - flat
    cost = np.sum(residual * residual, axis=-1)
    if refine:
        for _ in range(max_iterations):
            jac = pose_jacobian(pose, params)
            jtj = np.einsum('nki,nkj->nij', jac, jac)
            jtr = np.einsum('nki,nk->ni', jac, residual)
            step = np.linalg.solve(jtj, jtr[..., None])[..., 0]
            trial = pose - step
            trial_res = cable_lengths(trial, params) - flat
            trial_cost = np.sum(trial_res * trial_res, axis=-1)
            better = trial_cost < cost
            pose = np.where(better[:, None], trial, pose)
            residual = np.where(better[:, None], trial_res, residual)
            cost = np.where(better, trial_cost, cost)
            if not np.any(better & (np.abs(step).max(axis=-1) >= 1e-6)):
                break
    theta = wrap_angle(pose[:, 4])
    pose[:, 3] = wrap_angle(pose[:, 3])
    pose[:, 4] = theta
    rms = np.sqrt(cost / 8.0)
    pose[~ok] = np.nan
    rms[~ok] = np.nan
    best_mismatch[~ok] = np.nan
    return FKBatchResult(pose.reshape(shape + (5,)), rms.reshape(shape),
                         best_mismatch.reshape(shape), ok.reshape(shape))
