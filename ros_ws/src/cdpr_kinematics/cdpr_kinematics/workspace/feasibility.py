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
The complete workspace criterion of Eq. (63): base, theta range, tensions, collisions.

:class:`WorkspaceCriterion` evaluates batches of poses (the hull, the grid, the
planner's trajectory samples); :func:`is_feasible` checks one pose and says why
it fails. Checks, in order (the first failure is the reason):

1. finite numbers (``NOT_FINITE``);
2. P inside the base cuboid (``OUTSIDE_BASE``) and theta within
   [theta_min, theta_max] of the robot parameters (``THETA_RANGE``);
3. J^T of rank 7 (``SINGULAR``) and, for every vertex of the acceleration
   box, tensions within [f_min, f_max] (``TENSION_LIMITS``), Eq. (61)-(63);
4. no collision, n_c = 0 (``CABLE_COLLISION``, ``PLATFORM_COLLISION``,
   ``CABLE_CROSSING``), see :mod:`cdpr_kinematics.workspace.collision`.
"""

import dataclasses
import math

from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.workspace.acceleration_box import AccelerationBox
from cdpr_kinematics.workspace.collision import (
    CollisionModel, DEFAULT_CLEARANCE, resolve_clearance)
from cdpr_kinematics.workspace.criterion import (
    check_box, FEASIBILITY_TOLERANCE, required_wrench_terms, single_pose_margin,
    tension_feasibility, tension_limits, wrench_feasibility)
from cdpr_kinematics.workspace.errors import WorkspaceError
from cdpr_kinematics.workspace.reasons import Reason
import numpy as np

#: Reference pose of the crossing test when none is given: base centre, psi = 0,
#: theta = pi/2 (the orientation of the paper's Section 5) [m, m, m, rad, rad].
DEFAULT_REFERENCE_POSE = (0.0, 0.0, 0.0, 0.0, 0.5 * np.pi)
#: The static box (zero acceleration); boxes are immutable, so one serves every call.
_STATIC_BOX = AccelerationBox.static()


def collision_model(params, clearance=DEFAULT_CLEARANCE, reference_pose=None):
    """Return a :class:`CollisionModel`, memoised on ``params`` per clearance and reference."""
    reference = DEFAULT_REFERENCE_POSE if reference_pose is None else tuple(
        float(v) for v in np.asarray(reference_pose, dtype=float))
    key = ('workspace.collision_model', resolve_clearance(params, clearance), reference)
    model = params.cache.get(key)
    if model is None:
        model = CollisionModel(params, clearance, reference)
        params.cache[key] = model
    return model


def _poses(name, q):
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError) as error:
        raise WorkspaceError('%s must be numbers (x, y, z, psi, theta) [m, rad], got %r'
                             % (name, q)) from error
    if q.ndim == 0 or q.shape[-1] != 5:
        raise WorkspaceError('%s must have shape (..., 5) = (x, y, z, psi, theta) [m, rad], '
                             'got %s' % (name, q.shape))
    return q


@dataclasses.dataclass(frozen=True)
class BatchFeasibility:
    """
    Criterion of Eq. (63) for a batch of poses.

    Attributes
    ----------
    feasible : ndarray of bool, shape (...)
        True where the pose is in the dynamic feasible workspace.
    reason : ndarray of int8, shape (...)
        :class:`Reason` code of the first failing check (0 = feasible).
    margin : ndarray, shape (...) or None
        Tension margin [N] (NaN where not evaluated); None unless asked for.
    clearance : ndarray, shape (...) or None
        Smallest cable-cable or cable-plate distance [m] (NaN where not
        evaluated); None without collision checks.

    """

    feasible: np.ndarray
    reason: np.ndarray
    margin: object = None
    clearance: object = None


@dataclasses.dataclass(frozen=True)
class FeasibilityResult:
    """
    Workspace check of one pose.

    Attributes
    ----------
    feasible : bool
        True if the pose is in the dynamic feasible workspace.
    margin : float
        Tension margin [N]: the smallest distance of the best tensions to their
        bounds over the box vertices; negative when infeasible by tensions,
        ``nan`` when the tension check did not run, ``-inf`` at a singular pose.
    reason : str
        ``'feasible'`` or what failed, with numbers, for messages.
    code : Reason
        The failing check (``Reason.FEASIBLE`` if none).
    clearance : float
        Smallest cable-cable or cable-plate distance [m] (``nan`` if not checked).

    """

    feasible: bool
    margin: float
    reason: str
    code: Reason
    clearance: float = float('nan')

    def __bool__(self):
        """Return :attr:`feasible`."""
        return self.feasible


class WorkspaceCriterion:
    """
    Workspace criterion for one robot, acceleration box, tension limits and clearance.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    box : AccelerationBox, optional
        Required accelerations, Eq. (61); default: static (zero).
    f_min, f_max : float or array_like, shape (8,), optional
        Tension bounds [N], Eq. (62); default from ``params``.
    collisions : bool
        Include the collision tests (n_c = 0 of Eq. 63).
    clearance : float or None
        Smallest distance of two cable axes [m] (half of it to a plate); None:
        the robot's cable diameter; 0: the paper's centre lines.
    reference_pose : array_like, shape (5,), optional
        Start of the crossing test's path (the workspace centre).

    """

    def __init__(self, params, box=None, f_min=None, f_max=None, collisions=True,
                 clearance=DEFAULT_CLEARANCE, reference_pose=None):
        """Validate the settings and prepare the collision model."""
        self.params = params
        self.box = _STATIC_BOX if box is None else check_box(box)
        self.f_min, self.f_max = tension_limits(params, f_min, f_max)
        half_base = params.cache.get('workspace.half_base')
        if half_base is None:
            array = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
            array.setflags(write=False)
            half_base = params.cache['workspace.half_base'] = (
                array, tuple(float(v) for v in array))
        self.half_base, self._half_base = half_base
        self.collisions = collision_model(params, clearance, reference_pose) \
            if collisions else None

    def _admissible(self, q, reason):
        """Set NOT_FINITE, OUTSIDE_BASE, THETA_RANGE; return the mask still to check."""
        finite = np.all(np.isfinite(q), axis=-1)
        reason[~finite] = Reason.NOT_FINITE
        with np.errstate(invalid='ignore'):
            inside = np.all(np.abs(q[..., :3]) <= self.half_base, axis=-1)
            theta_ok = (q[..., 4] >= self.params.theta_min) & (q[..., 4] <= self.params.theta_max)
        reason[finite & ~inside] = Reason.OUTSIDE_BASE
        reason[finite & inside & ~theta_ok] = Reason.THETA_RANGE
        return finite & inside & theta_ok

    def _admissible_one(self, q):
        values = q.tolist()
        if not all(map(math.isfinite, values)):
            return Reason.NOT_FINITE
        x, y, z, _, theta = values
        hx, hy, hz = self._half_base
        if abs(x) > hx or abs(y) > hy or abs(z) > hz:
            return Reason.OUTSIDE_BASE
        if not self.params.theta_min <= theta <= self.params.theta_max:
            return Reason.THETA_RANGE
        return Reason.FEASIBLE

    def evaluate(self, q, qd=None, with_margin=False, accelerations=None):
        """
        Evaluate the criterion for a batch of poses.

        Parameters
        ----------
        q : array_like, shape (..., 5)
            Poses [m, m, m, rad, rad].
        qd : array_like, shape (..., 5), optional
            Pose rates [m/s, rad/s] for the velocity terms; None: at rest.
        with_margin : bool
            Also compute the tension margins [N].
        accelerations : array_like, shape (..., K, 5), optional
            Per-pose acceleration vertices [m/s^2, rad/s^2] instead of the box's
            (e.g. a trajectory's planned acceleration plus the box as offsets).

        Returns
        -------
        BatchFeasibility
            Per-pose result.

        """
        q = _poses('pose q', q)
        shape = q.shape[:-1]
        flat = q.reshape(-1, 5)
        reason = np.zeros(flat.shape[0], dtype=np.int8)
        todo = self._admissible(flat, reason)
        margin = np.full(flat.shape[0], np.nan) if with_margin else None
        clearance = np.full(flat.shape[0], np.nan) if self.collisions is not None else None
        rates = None
        if qd is not None:
            rates = np.broadcast_to(_poses('pose rate qd', qd), q.shape).reshape(-1, 5)
            bad = todo & ~np.all(np.isfinite(rates), axis=-1)
            reason[bad] = Reason.NOT_FINITE
            todo &= ~bad
        vertices = None
        if accelerations is not None:
            vertices = np.asarray(accelerations, dtype=float)
            vertices = np.broadcast_to(vertices, shape + vertices.shape[-2:]).reshape(
                (-1,) + vertices.shape[-2:])
        index = np.flatnonzero(todo)
        if index.size:
            tension = self._tension(flat[index], None if rates is None else rates[index],
                                    with_margin, None if vertices is None else vertices[index])
            reason[index[tension.singular]] = Reason.SINGULAR
            reason[index[~tension.feasible & ~tension.singular]] = Reason.TENSION_LIMITS
            if with_margin:
                margin[index] = tension.margin
            index = index[tension.feasible]
        if index.size and self.collisions is not None:
            result = self.collisions.check(flat[index])
            clearance[index] = np.minimum(result.cable_distance, result.platform_distance)
            reason[index[result.crossing]] = Reason.CABLE_CROSSING
            reason[index[result.platform_collision]] = Reason.PLATFORM_COLLISION
            reason[index[result.cable_collision]] = Reason.CABLE_COLLISION
        feasible = reason == Reason.FEASIBLE
        return BatchFeasibility(
            feasible=feasible.reshape(shape), reason=reason.reshape(shape),
            margin=None if margin is None else margin.reshape(shape),
            clearance=None if clearance is None else clearance.reshape(shape))

    def _tension(self, q, qd, with_margin, vertices):
        if vertices is None:
            return tension_feasibility(q, self.box, self.params, qd=qd, f_min=self.f_min,
                                       f_max=self.f_max, with_margin=with_margin)
        wrench0, wrench_matrix = required_wrench_terms(q, self.params, qd)
        return wrench_feasibility(jacobian(q, self.params), wrench0, wrench_matrix, vertices,
                                  self.f_min, self.f_max, with_margin=with_margin)

    def check(self, q, qd=None):
        """
        Check one pose; return a :class:`FeasibilityResult` with the reason.

        Parameters
        ----------
        q : array_like, shape (5,)
            Pose [m, m, m, rad, rad].
        qd : array_like, shape (5,), optional
            Pose rates [m/s, rad/s]; None: at rest.

        """
        q = _poses('pose q', q)
        if q.shape != (5,):
            raise WorkspaceError('check() takes one pose of shape (5,), got %s; use evaluate() '
                                 'for batches' % (q.shape,))
        if qd is not None:
            qd = _poses('pose rate qd', qd).reshape(5)
            if not np.all(np.isfinite(qd)):
                return FeasibilityResult(False, float('nan'), 'pose rate is not finite: %s'
                                         % qd.tolist(), Reason.NOT_FINITE)
        code = self._admissible_one(q)
        if code != Reason.FEASIBLE:
            return FeasibilityResult(False, float('nan'), self._describe(code, q), code)
        wrench0, wrench_matrix = required_wrench_terms(q, self.params, qd)
        margin = single_pose_margin(jacobian(q, self.params), wrench0, wrench_matrix,
                                    self.box.vertices(), self.f_min, self.f_max)
        if margin == -np.inf:
            return FeasibilityResult(False, margin, 'singular pose: J^T has rank < 7',
                                     Reason.SINGULAR)
        if margin < -FEASIBILITY_TOLERANCE:
            return FeasibilityResult(
                False, margin, 'no tensions within [f_min, f_max] for every acceleration of '
                'the box (margin %.3g N)' % margin, Reason.TENSION_LIMITS)
        if self.collisions is None:
            return FeasibilityResult(True, margin, 'feasible', Reason.FEASIBLE)
        # The single-pose collision path (same values as self.collisions.check(q)).
        cable_distance, platform_distance, crossing = self.collisions.check_one(q)
        distance = min(cable_distance, platform_distance)
        limit = self.collisions.clearance
        if cable_distance < limit:
            return FeasibilityResult(False, margin, 'two cables %.4g m apart, clearance %.4g m'
                                     % (cable_distance, limit), Reason.CABLE_COLLISION,
                                     distance)
        if platform_distance < self.collisions.plate_clearance:
            return FeasibilityResult(False, margin, 'a cable %.4g m from the other sub-platform,'
                                     ' clearance %.4g m' % (platform_distance,
                                                            self.collisions.plate_clearance),
                                     Reason.PLATFORM_COLLISION, distance)
        if crossing:
            return FeasibilityResult(False, margin, 'cables pass through each other on the way '
                                     'from the reference pose %s'
                                     % self.collisions.reference_pose.round(4).tolist(),
                                     Reason.CABLE_CROSSING, distance)
        return FeasibilityResult(True, margin, 'feasible', Reason.FEASIBLE, distance)

    def _describe(self, code, q):
        if code == Reason.NOT_FINITE:
            return 'pose is not finite: %s' % q.tolist()
        if code == Reason.OUTSIDE_BASE:
            return 'P = %s m is outside the base cuboid |x, y, z| <= %s m' % (
                np.round(q[:3], 4).tolist(), self.half_base.tolist())
        return 'theta = %.4g rad outside [%.4g, %.4g] rad' % (
            q[4], self.params.theta_min, self.params.theta_max)

    def point_predicate(self, psi, theta, qd=None):
        """
        Return ``predicate(points (N, 3)) -> bool (N,)`` at a fixed orientation.

        Parameters
        ----------
        psi, theta : float
            Orientation [rad].
        qd : array_like, shape (5,), optional
            Common pose rate [m/s, rad/s].

        """
        def predicate(points):
            q = np.empty(points.shape[:-1] + (5,))
            q[..., :3] = points
            q[..., 3] = psi
            q[..., 4] = theta
            return self.evaluate(q, qd=qd).feasible
        return predicate


def is_feasible(q, acc_box, params, qd=None, f_min=None, f_max=None, collisions=True,
                clearance=DEFAULT_CLEARANCE, reference_pose=None):
    """
    Check one pose against the dynamic feasible workspace, Eq. (63).

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    acc_box : AccelerationBox or None
        Required accelerations, Eq. (61); None: static.
    params : RobotParams
        Model parameters.
    qd : array_like, shape (5,), optional
        Pose rates [m/s, rad/s] for the velocity terms; None: at rest.
    f_min, f_max : float or array_like, shape (8,), optional
        Tension bounds [N]; default from ``params``.
    collisions : bool
        Include the collision tests.
    clearance : float or None
        Smallest distance of two cable axes [m] (half of it to a plate); None:
        the robot's cable diameter ``params.cable_diameter``.
    reference_pose : array_like, shape (5,), optional
        Start of the crossing test's path; default :data:`DEFAULT_REFERENCE_POSE`.

    Returns
    -------
    FeasibilityResult
        ``feasible``, tension ``margin`` [N], ``reason`` text and ``code``.

    Raises
    ------
    WorkspaceError
        For a malformed pose, box, tension limits or clearance (NaN in the pose
        gives an infeasible result with ``Reason.NOT_FINITE`` instead).

    """
    criterion = WorkspaceCriterion(params, acc_box, f_min, f_max, collisions, clearance,
                                   reference_pose)
    return criterion.check(q, qd)


def trajectory_feasibility(q, qd, qdd, params, acceleration_margin=None, f_min=None,
                           f_max=None, collisions=True, clearance=DEFAULT_CLEARANCE,
                           reference_pose=None, with_margin=True):
    """
    Check the samples of a planned motion in one vectorised call.

    At sample k the required accelerations are the box
    ``qdd[k] +- acceleration_margin`` (its vertices), with the velocity terms at
    ``qd[k]``; the same criterion as :func:`is_feasible` per sample, at a fraction
    of the cost per pose.

    Parameters
    ----------
    q, qd, qdd : array_like, shape (N, 5)
        Poses [m, rad], rates [m/s, rad/s], accelerations [m/s^2, rad/s^2].
    params : RobotParams
        Model parameters.
    acceleration_margin : array_like, shape (5,), optional
        Half-width of the box around each planned acceleration (>= 0); default 0.
    f_min, f_max, collisions, clearance, reference_pose
        As :func:`is_feasible`.
    with_margin : bool
        Also return the tension margins [N].

    Returns
    -------
    BatchFeasibility
        Per-sample ``feasible``, ``reason`` codes, ``margin``, ``clearance``.

    """
    q = _poses('pose q', q)
    qdd = _poses('pose acceleration qdd', qdd)
    half = np.zeros(5) if acceleration_margin is None else \
        np.asarray(acceleration_margin, dtype=float)
    offsets = AccelerationBox(0.0 - half, half).vertices()
    criterion = WorkspaceCriterion(params, None, f_min, f_max, collisions, clearance,
                                   reference_pose)
    return criterion.evaluate(q, qd=qd, with_margin=with_margin,
                              accelerations=qdd[..., None, :] + offsets)
