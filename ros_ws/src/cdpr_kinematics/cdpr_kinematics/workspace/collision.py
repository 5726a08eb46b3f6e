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
Collisions inside the robot: cable-cable and cable-platform, the n_c of Eq. (63).

Model (after the distance tests the paper cites, its ref. [28]):

- Cables are the 12 straight segments A_ij B_ij (massless, inelastic, Sec. 3),
  in the order of ``names.PHYSICAL_CABLE_NAMES``.
- Cables sharing an end point (a_12 = a_33 and the like on the base,
  b_i2 = b_i3 on the platform) meet only at that point and are left out. The
  two cables of a parallel pair stay parallel (a parallelogram) and never cross,
  but they come together as the cable turns vertical (distance
  ``|B_i1 B_i2| sin(angle to the vertical)``), so their distance is tested.
- Each sub-platform is the planar rectangle spanned by its attachment points
  (sub-platform 1: b_1j, b_3j; sub-platform 2: b_2j, b_4j; Eq. 2-3). A cable is
  tested against the rectangle of the other sub-platform. Its own rectangle is
  left out: a cable leaving a corner of a convex plate can touch it elsewhere
  only while lying in its plane. The end-effector hangs below P, away from the
  cables, and is not modelled.
- A pose collides when two cable axes are closer than the clearance ``c``, or a
  cable axis is closer than ``c / 2`` to a plate: ``c`` is the diameter of the
  cables (two radii between two axes, one radius between an axis and the plane
  of a plate; the plate's thickness is not modelled). ``c = 0`` is the paper's
  n_c of Eq. (63), which gives no cable diameter: centre lines that touch each
  other or the platform (the Table 2 presets of ``config/workspace.yaml``).
  The default (``clearance=None``) is the robot's cable diameter
  ``robot.cables.diameter``, the physical criterion of the planner's goal check
  and the controller's admission: a real robot must not let its cables rub.
- Crossing test: two thin cables can pass through each other between two
  probes without ever being close at a probe. The sign of the triple product
  ``(d_1 x d_2) . (B_2 - B_1)`` (d = A - B) changes exactly when the two cable
  lines become coplanar. A pair whose sign at the pose differs from the sign
  at the reference pose (the workspace centre) is followed along the straight
  path from the reference to the pose (13 samples): at each sign change the lines
  meet, and the parameters of their closest points, interpolated there, tell
  whether they meet inside both segments (the cables crossed) or on their
  extensions (no contact). Pairs too far apart at both ends to meet on a path of
  that length (their distance changes at most by ``|dp| + 2 |d theta_sub| L_B1/2``)
  are skipped. The platform plates are wide, so a cable sweeping through one is
  caught by the distance test at the probes of the hull search.
- Calibration offsets (:mod:`cdpr_kinematics.params`) move the cable end
  points (``ActuatedCableGeometry.a_all``/``b_all``); which cables share an end
  point and the plates are those of the nominal structure (Eq. 1-2).
"""

import dataclasses
import math

from cdpr_kinematics.geometry import (
    actuated_cable_geometry, base_attachment_points, platform_attachment_points,
    platform_attachment_points_local, rotation_z, subplatform_angles)
from cdpr_kinematics.jit import kernel_array
from cdpr_kinematics.workspace.collision_kernel import (
    collision_many, collision_one, CollisionArrays)
from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

#: Default clearance: None, the robot's cable diameter (``RobotParams.cable_diameter``).
DEFAULT_CLEARANCE = None
#: Clearance of the paper's criterion (Table 2, Fig. 6): cable centre lines [m].
PAPER_CLEARANCE = 0.0
#: Largest clearance accepted [m].
MAX_CLEARANCE = 0.1
#: Path parameters at which the crossing test samples the way from the reference.
_PATH_SAMPLES = np.linspace(0.0, 1.0, 13)
#: Triple products smaller than this [m^3] at the reference count as coplanar.
_COPLANAR = 1e-12
#: Sub-platform (0 or 1) of cable row i (i = 1..4 -> index 0..3), Sec. 2.2.
SUBPLATFORM_OF_ROW = (0, 1, 0, 1)


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _cross(a, b):
    """Return a x b over the last axis (np.cross without its axis handling)."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = ay * bz - az * by
    out[..., 1] = az * bx - ax * bz
    out[..., 2] = ax * by - ay * bx
    return out


def segment_distances(p, u, r, v):
    """
    Return the distances between segments [p, p + u] and [r, r + v].

    Parameters
    ----------
    p, r : ndarray, shape (..., 3)
        Segment start points [m].
    u, v : ndarray, shape (..., 3)
        Segment vectors (end minus start) [m], non-zero.

    Returns
    -------
    ndarray, shape (...)
        Smallest distance between the two segments [m].

    """
    w = p - r
    a = _dot(u, u)
    b = _dot(u, v)
    c = _dot(v, v)
    d = _dot(u, w)
    e = _dot(v, w)
    denom = a * c - b * b
    parallel = denom <= 1e-14 * a * c
    s = np.where(parallel, 0.0, (b * e - c * d) / np.where(parallel, 1.0, denom))
    s = np.clip(s, 0.0, 1.0)
    t = (b * s + e) / c
    # Clamp t to [0, 1] and recompute s for the clamped t.
    s = np.where(t < 0.0, np.clip(-d / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - d) / a,
                                                                               0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    gap = w + s[..., None] * u - t[..., None] * v
    return np.sqrt(_dot(gap, gap))


def _line_parameters(p, u, r, v):
    """Return (s, t) of the closest points p + s u, r + t v of two lines (NaN if parallel)."""
    w = p - r
    a = _dot(u, u)
    b = _dot(u, v)
    c = _dot(v, v)
    d = _dot(u, w)
    e = _dot(v, w)
    denom = a * c - b * b
    ok = denom > 1e-14 * a * c
    safe = np.where(ok, denom, 1.0)
    s = np.where(ok, (b * e - c * d) / safe, np.nan)
    t = np.where(ok, (a * e - b * d) / safe, np.nan)
    return s, t


def triple_products(p, u, r, v):
    """Return ``(u x v) . (r - p)`` for cable lines p + s u and r + t v, shape (...) [m^3]."""
    return _dot(_cross(u, v), r - p)


def segment_rectangle_distances(p, u, corner, edge1, edge2):
    """
    Return the distances between segments and planar rectangles.

    Parameters
    ----------
    p, u : ndarray, shape (..., 3)
        Segment start and vector [m].
    corner : ndarray, shape (..., 3)
        One corner of the rectangle [m].
    edge1, edge2 : ndarray, shape (..., 3)
        Orthogonal edge vectors from ``corner`` [m].

    Returns
    -------
    ndarray, shape (...)
        Smallest distance [m]; 0 where the segment pierces the rectangle.

    """
    normal = _cross(edge1, edge2)
    normal = normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    h0 = _dot(p - corner, normal)
    h1 = h0 + _dot(u, normal)
    crosses = (h0 * h1 <= 0.0) & (h0 != h1)
    s = np.where(crosses, h0 / np.where(h0 != h1, h0 - h1, 1.0), 0.0)
    hit = p + s[..., None] * u - corner
    e1 = _dot(hit, edge1) / _dot(edge1, edge1)
    e2 = _dot(hit, edge2) / _dot(edge2, edge2)
    pierces = crosses & (e1 >= 0.0) & (e1 <= 1.0) & (e2 >= 0.0) & (e2 <= 1.0)
    # Otherwise the closest points are on the rectangle's boundary or at an end point.
    ends = np.stack([p, p + u], axis=-2)                                    # (..., 2, 3)
    to_ends = _point_rectangle_distances(ends, corner[..., None, :], edge1[..., None, :],
                                         edge2[..., None, :]).min(axis=-1)
    starts = np.stack([corner, corner, corner + edge1, corner + edge2], axis=-2)
    edges = np.stack([edge1, edge2, edge2, edge1], axis=-2)                # (..., 4, 3)
    to_edges = segment_distances(p[..., None, :], u[..., None, :], starts, edges).min(axis=-1)
    return np.where(pierces, 0.0, np.minimum(to_ends, to_edges))


def _point_rectangle_distances(x, corner, edge1, edge2):
    rel = x - corner
    k1 = np.clip(_dot(rel, edge1)
                 / _dot(edge1, edge1), 0.0, 1.0)
    k2 = np.clip(_dot(rel, edge2)
                 / _dot(edge2, edge2), 0.0, 1.0)
    closest = k1[..., None] * edge1 + k2[..., None] * edge2
    return np.linalg.norm(rel - closest, axis=-1)


def resolve_clearance(params, clearance=DEFAULT_CLEARANCE):
    """
    Return the cable-axis clearance [m]: ``clearance``, or the cable diameter if None.

    Raises
    ------
    WorkspaceError
        Unless it is a number in [0, MAX_CLEARANCE].

    """
    if clearance is None:
        clearance = params.cable_diameter
    if isinstance(clearance, bool) or not isinstance(clearance, (int, float, np.floating,
                                                                 np.integer)) \
            or not (math.isfinite(clearance) and 0.0 <= clearance <= MAX_CLEARANCE):
        raise WorkspaceError('collision clearance must be in [0, %g] m, got %r'
                             % (MAX_CLEARANCE, clearance))
    return float(clearance)


def _cable_pairs(params):
    """Return the (k, l) index pairs of the 12 cables that can collide, shape (P, 2)."""
    # Nominal structure: calibration offsets do not separate the shared points.
    a = base_attachment_points(params).reshape(12, 3)
    b = platform_attachment_points_local(params).reshape(12, 3)
    row = np.repeat(np.arange(4), 3)
    pairs = []
    for k in range(12):
        for m in range(k + 1, 12):
            same_body = SUBPLATFORM_OF_ROW[row[k]] == SUBPLATFORM_OF_ROW[row[m]]
            shared_base = np.allclose(a[k], a[m])
            shared_platform = same_body and np.allclose(b[k], b[m])
            if not (shared_base or shared_platform):
                pairs.append((k, m))
    return np.array(pairs, dtype=np.intp)


@dataclasses.dataclass(frozen=True)
class CollisionResult:
    """
    Collision state of a batch of poses.

    Attributes
    ----------
    cable_distance : ndarray, shape (...)
        Smallest distance between two cables that can collide [m].
    platform_distance : ndarray, shape (...)
        Smallest distance between a cable and the other sub-platform [m].
    cable_collision, platform_collision, crossing : ndarray of bool, shape (...)
        Distance below the clearance, or cables crossed since the reference pose.

    """

    cable_distance: np.ndarray
    platform_distance: np.ndarray
    cable_collision: np.ndarray
    platform_collision: np.ndarray
    crossing: np.ndarray

    @property
    def collides(self):
        """Return True where any of the three tests fails, shape (...)."""
        return self.cable_collision | self.platform_collision | self.crossing


class CollisionModel:
    """
    Cable and platform collision tests for one robot, clearance and reference pose.

    Parameters
    ----------
    params : RobotParams
        Geometry (Eq. 1-3).
    clearance : float or None
        Smallest allowed distance of two cable axes [m], in [0, MAX_CLEARANCE]
        (the cable diameter); a cable axis and a plate need half of it. None:
        ``params.cable_diameter``.
    reference_pose : array_like, shape (5,)
        Collision-free pose from which the crossing test follows the path
        (the workspace centre) [m, m, m, rad, rad].

    Raises
    ------
    WorkspaceError
        For a bad clearance or a reference pose that is not finite or collides.

    """

    def __init__(self, params, clearance=DEFAULT_CLEARANCE, reference_pose=None):
        """Precompute the cable pairs, the plates and the reference signs."""
        self.params = params
        self.clearance = resolve_clearance(params, clearance)
        #: Smallest allowed distance of a cable axis to a plate [m]: one cable radius.
        self.plate_clearance = 0.5 * self.clearance
        geo = actuated_cable_geometry(params)                  # with the calibration
        self.anchors = np.array(geo.a_all).reshape(12, 3)
        self.pairs = _cable_pairs(params)
        b0 = platform_attachment_points_local(params)
        # Plate of sub-platform s: rows i with SUBPLATFORM_OF_ROW[i] == s (rows s and s + 2).
        # Corner at (-L_B1/2, 0, low), edges along x (L_B1) and z (up to L_B2/2).
        self._plate_local = np.array([
            [b0[s + 2, 1], b0[s, 1] - b0[s + 2, 1], b0[s + 2, 0] - b0[s + 2, 1]]
            for s in (0, 1)])                                   # (2, 3 vectors, 3)
        rows = np.repeat(np.arange(4), 3)
        # Index of the plate a cable is tested against: the other sub-platform's.
        self._cable_plate = np.array([1 - SUBPLATFORM_OF_ROW[i] for i in rows], dtype=np.intp)
        if reference_pose is None:
            reference_pose = (0.0, 0.0, 0.0, 0.0, 0.5 * np.pi)
        reference = np.array(reference_pose, dtype=float)
        if reference.shape != (5,) or not np.all(np.isfinite(reference)):
            raise WorkspaceError('collision reference pose must be 5 finite numbers, got %r'
                                 % (reference_pose,))
        self.reference_pose = reference
        self._b_local = np.array(geo.b_all).reshape(12, 3)
        self._b_radius = float(np.max(np.linalg.norm(self._b_local[:, :2], axis=-1)))
        p, u = self.cable_segments(reference)
        pair_distances, platform = self._distances(p, u, reference)
        self.reference_distances = pair_distances
        ref = (float(pair_distances.min()), float(platform))
        if ref[0] < self.clearance or ref[1] < self.plate_clearance:
            raise WorkspaceError(
                'collision reference pose %s collides (cable distance %.4g m, platform %.4g m, '
                'clearance %.4g m); choose a collision-free workspace centre'
                % (reference.tolist(), ref[0], ref[1], self.clearance))
        sigma = triple_products(p[self.pairs[:, 0]], u[self.pairs[:, 0]],
                                p[self.pairs[:, 1]], u[self.pairs[:, 1]])
        self.reference_signs = np.where(np.abs(sigma) > _COPLANAR, np.sign(sigma), 0.0)
        self._prepare_kernel_arrays()

    def _prepare_kernel_arrays(self):
        """Collect the constant arrays of the compiled kernel (check, check_one)."""
        self._arrays = CollisionArrays(
            anchors=np.ascontiguousarray(self.anchors), b_local=self._b_local.copy(),
            plate_local=np.ascontiguousarray(self._plate_local),
            cable_plate=self._cable_plate.astype(np.int64),
            pairs=self.pairs.astype(np.int64), reference_pose=self.reference_pose.copy(),
            reference_distances=np.ascontiguousarray(self.reference_distances),
            reference_signs=np.ascontiguousarray(self.reference_signs, dtype=float),
            path_samples=_PATH_SAMPLES.copy(), b_radius=self._b_radius,
            clearance=self.clearance)

    def cable_segments(self, q):
        """
        Return the cable segments of poses q.

        Parameters
        ----------
        q : ndarray, shape (..., 5)
            Poses [m, m, m, rad, rad].

        Returns
        -------
        start : ndarray, shape (..., 12, 3)
            Platform points B_ij in T_A [m].
        vector : ndarray, shape (..., 12, 3)
            A_ij - B_ij [m].

        """
        q = np.asarray(q, dtype=float)
        b = platform_attachment_points(q, self.params).reshape(q.shape[:-1] + (12, 3))
        start = b + q[..., None, :3]
        return start, self.anchors - start

    def plates(self, q):
        """
        Return the sub-platform rectangles of poses q.

        Returns
        -------
        ndarray, shape (..., 2, 3, 3)
            Per sub-platform: corner [m] in T_A, edge along its x, edge along z [m].

        """
        q = np.asarray(q, dtype=float)
        theta1, theta2 = subplatform_angles(q[..., 3], q[..., 4])
        R = rotation_z(np.stack([theta1, theta2], axis=-1))     # (..., 2, 3, 3)
        plates = np.einsum('...sij,svj->...svi', R, self._plate_local)
        plates[..., 0, :] += q[..., None, :3]
        return plates

    def _pair_distances(self, p, u):
        k, m = self.pairs[:, 0], self.pairs[:, 1]
        return segment_distances(p[..., k, :], u[..., k, :], p[..., m, :], u[..., m, :])

    def _distances(self, p, u, q):
        cable = self._pair_distances(p, u)
        plates = self.plates(q)[..., self._cable_plate, :, :]   # (..., 12, 3, 3)
        platform = segment_rectangle_distances(p, u, plates[..., 0, :], plates[..., 1, :],
                                               plates[..., 2, :])
        return cable, platform.min(axis=-1)

    def check(self, q, crossing=True):
        """
        Test poses for collisions.

        With the crossing test, the compiled kernel runs pose by pose (the
        operations of :meth:`check_vectorised` in the same order, so the same
        numbers); without it, the distances come from the vectorised numpy path.

        Parameters
        ----------
        q : ndarray, shape (..., 5)
            Finite poses [m, m, m, rad, rad].
        crossing : bool
            Also run the crossing test (False: distances only).

        Returns
        -------
        CollisionResult
            Distances and the three collision flags.

        """
        q = np.asarray(q, dtype=float)
        if not crossing:
            return self.check_vectorised(q, crossing=False)
        poses = kernel_array(q.reshape(-1, 5))
        cable = np.empty(poses.shape[0])
        platform = np.empty(poses.shape[0])
        crossed = np.empty(poses.shape[0], dtype=bool)
        collision_many(poses, self._arrays, cable, platform, crossed)
        shape = q.shape[:-1]
        cable, platform = cable.reshape(shape), platform.reshape(shape)
        return CollisionResult(cable_distance=cable, platform_distance=platform,
                               cable_collision=cable < self.clearance,
                               platform_collision=platform < self.plate_clearance,
                               crossing=crossed.reshape(shape))

    def check_vectorised(self, q, crossing=True):
        """
        Test poses for collisions by numpy operations over the whole batch.

        The reference implementation of the model (segment distances, plate
        distances and the crossing search as array operations); the compiled
        kernel behind :meth:`check` and :meth:`check_one` is tested against it.
        Same parameters and result as :meth:`check`.
        """
        q = np.asarray(q, dtype=float)
        p, u = self.cable_segments(q)
        cable, platform = self._distances(p, u, q)
        crossing = self._crossed(q, p, u, cable) if crossing else \
            np.zeros(q.shape[:-1], dtype=bool)
        cable = cable.min(axis=-1)
        return CollisionResult(cable_distance=cable, platform_distance=platform,
                               cable_collision=cable < self.clearance,
                               platform_collision=platform < self.plate_clearance,
                               crossing=crossing)

    def check_one(self, q):
        """
        Test one pose for collisions: :meth:`check` as one compiled kernel.

        :func:`~cdpr_kinematics.workspace.collision_kernel.collision_one`
        does the operations of :func:`segment_distances`,
        :func:`segment_rectangle_distances` and the crossing search in the
        same order, pair by pair; the path search runs only for a pair whose
        triple product changed sign since the reference pose and that can
        touch on the way.

        Parameters
        ----------
        q : array_like, shape (5,)
            One finite pose [m, m, m, rad, rad].

        Returns
        -------
        cable_distance, platform_distance : float
            Smallest cable-cable and cable-plate distances [m].
        crossing : bool
            True if a cable pair crossed on the way from the reference pose.

        Raises
        ------
        WorkspaceError
            For a pose that is not 5 finite numbers.

        """
        q = np.asarray(q, dtype=float)
        values = q.tolist() if q.shape == (5,) else None
        if values is None or not all(map(math.isfinite, values)):
            raise WorkspaceError('check_one takes one finite pose (x, y, z, psi, theta) '
                                 '[m, rad] of shape (5,), got %r' % (values or q.shape,))
        cable_distance, platform_distance, crossing = collision_one(kernel_array(q),
                                                                    self._arrays)
        return cable_distance, platform_distance, crossing

    def _cable_points(self, q, cables):
        """Return B of the given cables (E,) at poses q (E, 5), Eq. (3), and A - B."""
        theta1, theta2 = subplatform_angles(q[:, 3], q[:, 4])
        angle = np.where(self._cable_plate[cables] == 1, theta1, theta2)
        c, s = np.cos(angle), np.sin(angle)
        local = self._b_local[cables]
        start = np.stack([q[:, 0] + c * local[:, 0] - s * local[:, 1],
                          q[:, 1] + s * local[:, 0] + c * local[:, 1],
                          q[:, 2] + local[:, 2]], axis=-1)
        return start, self.anchors[cables] - start

    def _crossed(self, q, p, u, distances):
        """Flag poses where a cable pair crossed on the straight path from the reference."""
        k, m = self.pairs[:, 0], self.pairs[:, 1]
        sigma = triple_products(p[..., k, :], u[..., k, :], p[..., m, :], u[..., m, :])
        flipped = (np.sign(sigma) * self.reference_signs) < 0.0     # (..., P)
        # Points of a cable move at most as far as its end B (the anchor A is fixed):
        # |dp| + |d theta_sub| r_b. The distance of two cables thus changes by at most
        # |dp| + 2 |d theta_sub| r_b on the path, and they can touch on the way only if
        # d(0) + d(1) <= that bound.
        step = q - self.reference_pose
        travel = (np.linalg.norm(step[..., :3], axis=-1)
                  + 2.0 * (np.abs(step[..., 3]) + 0.5 * np.abs(step[..., 4])) * self._b_radius)
        reachable = (self.reference_distances + distances
                     <= travel[..., None] + 2.0 * self.clearance + 1e-9)
        candidates = flipped & reachable
        crossing = np.zeros(q.shape[:-1], dtype=bool)
        if not np.any(candidates):
            return crossing
        index = np.nonzero(candidates)
        pose_index, pair = index[:-1], index[-1]
        target = q[pose_index] if q.ndim > 1 else np.broadcast_to(q, (len(pair), 5))
        # Sample the straight path; at each sign change of the triple product the
        # lines meet; interpolate there the parameters of their closest points:
        # inside both segments means the cables passed through each other.
        t = _PATH_SAMPLES
        poses = self.reference_pose + t[:, None] * (target - self.reference_pose)[:, None, :]
        first = np.broadcast_to(k[pair][:, None], (len(pair), t.size))
        second = np.broadcast_to(m[pair][:, None], first.shape)
        p1, u1 = self._cable_points(poses.reshape(-1, 5), first.reshape(-1))
        p2, u2 = self._cable_points(poses.reshape(-1, 5), second.reshape(-1))
        shape = first.shape
        sigma = triple_products(p1, u1, p2, u2).reshape(shape)
        s1, s2 = _line_parameters(p1, u1, p2, u2)
        s1, s2 = s1.reshape(shape), s2.reshape(shape)
        change = sigma[:, :-1] * sigma[:, 1:] < 0.0
        alpha = sigma[:, :-1] / np.where(change, sigma[:, :-1] - sigma[:, 1:], 1.0)
        at1 = s1[:, :-1] + alpha * (s1[:, 1:] - s1[:, :-1])
        at2 = s2[:, :-1] + alpha * (s2[:, 1:] - s2[:, :-1])
        inside = change & (at1 >= 0.0) & (at1 <= 1.0) & (at2 >= 0.0) & (at2 <= 1.0)
        touching = inside.any(axis=-1)
        if q.ndim == 1:
            return np.asarray(bool(np.any(touching)))
        np.logical_or.at(crossing, pose_index, touching)
        return crossing
