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
Compiled collision test of one pose: the n_c of Eq. (63) for the planner's goal check.

:meth:`CollisionModel.check_one` as one numba kernel (see
:mod:`cdpr_kinematics.jit`), with the operations of the batched numpy path
(:func:`~cdpr_kinematics.workspace.collision.segment_distances`,
:func:`~cdpr_kinematics.workspace.collision.segment_rectangle_distances` and the
crossing search of ``CollisionModel._crossed``) in the same order, so that both
agree to rounding. The model is described in
:mod:`cdpr_kinematics.workspace.collision`; the arrays it precomputes are
passed in as a :class:`CollisionArrays` tuple.
"""

import math
from typing import NamedTuple

from cdpr_kinematics.jit import kernel
import numpy as np

__all__ = ['CollisionArrays', 'collision_many', 'collision_one']


class CollisionArrays(NamedTuple):
    """
    Constant arrays of a collision model, as the kernel takes them.

    Attributes
    ----------
    anchors : ndarray, shape (12, 3)
        Base points A_ij in T_A [m] (``names.PHYSICAL_CABLE_NAMES`` order).
    b_local : ndarray, shape (12, 3)
        Platform points B_ij in their sub-platform frame [m] (Eq. 2-3).
    plate_local : ndarray, shape (2, 3, 3)
        Per sub-platform: corner, edge along its x, edge along z [m].
    cable_plate : ndarray of int64, shape (12,)
        Plate a cable is tested against (the other sub-platform's).
    pairs : ndarray of int64, shape (P, 2)
        Cable pairs that can collide.
    reference_pose : ndarray, shape (5,)
        Start of the crossing test's path [m, m, m, rad, rad].
    reference_distances : ndarray, shape (P,)
        Pair distances at the reference pose [m].
    reference_signs : ndarray, shape (P,)
        Signs of the pair triple products at the reference pose (0: coplanar).
    path_samples : ndarray, shape (S,)
        Path parameters in [0, 1] of the crossing search.
    b_radius : float
        Largest horizontal distance of a platform point from P [m].
    clearance : float
        Smallest allowed distance [m].

    """

    anchors: np.ndarray
    b_local: np.ndarray
    plate_local: np.ndarray
    cable_plate: np.ndarray
    pairs: np.ndarray
    reference_pose: np.ndarray
    reference_distances: np.ndarray
    reference_signs: np.ndarray
    path_samples: np.ndarray
    b_radius: float
    clearance: float


@kernel
def _gram(ux, uy, uz, vx, vy, vz, wx, wy, wz):
    """Return u.u, u.v, v.v, u.w, v.w of a segment pair (w = p - r: start minus start)."""
    return (ux * ux + uy * uy + uz * uz, ux * vx + uy * vy + uz * vz,
            vx * vx + vy * vy + vz * vz, ux * wx + uy * wy + uz * wz,
            vx * wx + vy * wy + vz * wz)


@kernel
def _segment_distance(px, py, pz, ux, uy, uz, rx, ry, rz, vx, vy, vz):
    """Return the distance of segments [p, p + u] and [r, r + v] (segment_distances)."""
    wx, wy, wz = px - rx, py - ry, pz - rz
    a, b, c, d, e = _gram(ux, uy, uz, vx, vy, vz, wx, wy, wz)
    denom = a * c - b * b
    if denom <= 1e-14 * a * c:
        s = 0.0
    else:
        s = (b * e - c * d) / denom
    s = min(max(s, 0.0), 1.0)
    t = (b * s + e) / c
    if t < 0.0:
        s = min(max(-d / a, 0.0), 1.0)
    elif t > 1.0:
        s = min(max((b - d) / a, 0.0), 1.0)
    t = min(max(t, 0.0), 1.0)
    gx = wx + s * ux - t * vx
    gy = wy + s * uy - t * vy
    gz = wz + s * uz - t * vz
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@kernel
def _point_rectangle_distance(rx, ry, rz, corner, edge1, edge2, aa, bb):
    """Return the distance of point r - corner (rx, ry, rz) to the rectangle."""
    k1 = min(max((rx * edge1[0] + ry * edge1[1] + rz * edge1[2]) / aa, 0.0), 1.0)
    k2 = min(max((rx * edge2[0] + ry * edge2[1] + rz * edge2[2]) / bb, 0.0), 1.0)
    gx = rx - (k1 * edge1[0] + k2 * edge2[0])
    gy = ry - (k1 * edge1[1] + k2 * edge2[1])
    gz = rz - (k1 * edge1[2] + k2 * edge2[2])
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@kernel
def _segments(q, anchors, b_local, plate_local):
    """Return cable starts B and vectors A - B (12, 3) and the plates (2, 3, 3) at pose q."""
    x, y, z, psi, theta = q[0], q[1], q[2], q[3], q[4]
    cos = np.empty(2)
    sin = np.empty(2)
    for sub in range(2):
        angle = psi - 0.5 * theta if sub == 0 else psi + 0.5 * theta     # Eq. (4)-(5)
        cos[sub] = math.cos(angle)
        sin[sub] = math.sin(angle)
    start = np.empty((12, 3))
    vector = np.empty((12, 3))
    for k in range(12):
        sub = (k // 3) % 2                   # rows 1, 3 on sub-platform 1; 2, 4 on 2
        c, s = cos[sub], sin[sub]
        bx, by, bz = b_local[k, 0], b_local[k, 1], b_local[k, 2]
        start[k, 0] = (c * bx - s * by) + x                              # Eq. (3)
        start[k, 1] = (s * bx + c * by) + y
        start[k, 2] = bz + z
        for axis in range(3):
            vector[k, axis] = anchors[k, axis] - start[k, axis]
    plates = np.empty((2, 3, 3))
    for sub in range(2):
        c, s = cos[sub], sin[sub]
        for v in range(3):
            lx, ly, lz = plate_local[sub, v, 0], plate_local[sub, v, 1], plate_local[sub, v, 2]
            plates[sub, v, 0] = c * lx - s * ly
            plates[sub, v, 1] = s * lx + c * ly
            plates[sub, v, 2] = lz
        plates[sub, 0, 0] += x
        plates[sub, 0, 1] += y
        plates[sub, 0, 2] += z
    return start, vector, plates


@kernel
def _edge_distance(start, vector, k, corner, edge1, edge2):
    """Return the distance of cable k to the four edges of a rectangle."""
    px, py, pz = start[k, 0], start[k, 1], start[k, 2]
    ux, uy, uz = vector[k, 0], vector[k, 1], vector[k, 2]
    best = math.inf
    for j in range(4):
        # Edges: corner + edge1, corner + edge2, from corner + edge1 along edge2,
        # from corner + edge2 along edge1 (as segment_rectangle_distances).
        rx, ry, rz = corner[0], corner[1], corner[2]
        if j == 2:
            rx, ry, rz = corner[0] + edge1[0], corner[1] + edge1[1], corner[2] + edge1[2]
        elif j == 3:
            rx, ry, rz = corner[0] + edge2[0], corner[1] + edge2[1], corner[2] + edge2[2]
        edge = edge1 if j == 0 or j == 3 else edge2
        distance = _segment_distance(px, py, pz, ux, uy, uz, rx, ry, rz,
                                     edge[0], edge[1], edge[2])
        best = min(best, distance)
    return best


@kernel
def _platform_distance(start, vector, plates, cable_plate):
    """Return the smallest cable-plate distance [m] (segment_rectangle_distances)."""
    best = math.inf
    for k in range(12):
        plate = cable_plate[k]
        corner, edge1, edge2 = plates[plate, 0], plates[plate, 1], plates[plate, 2]
        nx = edge1[1] * edge2[2] - edge1[2] * edge2[1]
        ny = edge1[2] * edge2[0] - edge1[0] * edge2[2]
        nz = edge1[0] * edge2[1] - edge1[1] * edge2[0]
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        nx, ny, nz = nx / norm, ny / norm, nz / norm
        aa = edge1[0] * edge1[0] + edge1[1] * edge1[1] + edge1[2] * edge1[2]
        bb = edge2[0] * edge2[0] + edge2[1] * edge2[1] + edge2[2] * edge2[2]
        px, py, pz = start[k, 0], start[k, 1], start[k, 2]
        ux, uy, uz = vector[k, 0], vector[k, 1], vector[k, 2]
        h0 = (px - corner[0]) * nx + (py - corner[1]) * ny + (pz - corner[2]) * nz
        h1 = h0 + (ux * nx + uy * ny + uz * nz)
        if h0 * h1 <= 0.0 and h0 != h1:
            s = h0 / (h0 - h1)
            hx = px + s * ux - corner[0]
            hy = py + s * uy - corner[1]
            hz = pz + s * uz - corner[2]
            e1 = (hx * edge1[0] + hy * edge1[1] + hz * edge1[2]) / aa
            e2 = (hx * edge2[0] + hy * edge2[1] + hz * edge2[2]) / bb
            if 0.0 <= e1 <= 1.0 and 0.0 <= e2 <= 1.0:
                return 0.0                                  # pierces the plate
        distance = _edge_distance(start, vector, k, corner, edge1, edge2)
        distance = min(distance, _point_rectangle_distance(
            px - corner[0], py - corner[1], pz - corner[2], corner, edge1, edge2, aa, bb))
        distance = min(distance, _point_rectangle_distance(
            px + ux - corner[0], py + uy - corner[1], pz + uz - corner[2], corner, edge1,
            edge2, aa, bb))
        best = min(best, distance)
    return best


@kernel
def _triple_product(p1x, p1y, p1z, u1x, u1y, u1z, p2x, p2y, p2z, u2x, u2y, u2z):
    """Return (u1 x u2) . (p2 - p1) [m^3] (triple_products)."""
    rx, ry, rz = p2x - p1x, p2y - p1y, p2z - p1z
    sigma = (u1y * u2z - u1z * u2y) * rx
    sigma += (u1z * u2x - u1x * u2z) * ry
    sigma += (u1x * u2y - u1y * u2x) * rz
    return sigma


@kernel
def _cable_on_path(sample, k, anchors, b_local, cable_plate):
    """Return B and A - B of cable k at one pose of the path (CollisionModel._cable_points)."""
    angle = sample[3] - 0.5 * sample[4] if cable_plate[k] == 1 else sample[3] + 0.5 * sample[4]
    c, s = math.cos(angle), math.sin(angle)
    bx = sample[0] + c * b_local[k, 0] - s * b_local[k, 1]
    by = sample[1] + s * b_local[k, 0] + c * b_local[k, 1]
    bz = sample[2] + b_local[k, 2]
    return bx, by, bz, anchors[k, 0] - bx, anchors[k, 1] - by, anchors[k, 2] - bz


@kernel
def _crossed_on_path(q, k, m, arrays):
    """
    Return True if cables k and m pass through each other on the path from the reference.

    At each sign change of their triple product between two path samples the
    lines meet; the parameters of their closest points, interpolated there,
    tell whether they meet inside both segments.
    """
    reference = arrays.reference_pose
    sample = np.empty(5)
    previous_sigma = previous_s1 = previous_s2 = 0.0
    for index in range(arrays.path_samples.shape[0]):
        t = arrays.path_samples[index]
        for i in range(5):
            sample[i] = reference[i] + t * (q[i] - reference[i])
        p1x, p1y, p1z, u1x, u1y, u1z = _cable_on_path(sample, k, arrays.anchors,
                                                      arrays.b_local, arrays.cable_plate)
        p2x, p2y, p2z, u2x, u2y, u2z = _cable_on_path(sample, m, arrays.anchors,
                                                      arrays.b_local, arrays.cable_plate)
        sigma = _triple_product(p1x, p1y, p1z, u1x, u1y, u1z, p2x, p2y, p2z, u2x, u2y, u2z)
        # Closest points of the two lines (_line_parameters; NaN if parallel).
        a, b, cc, d, e = _gram(u1x, u1y, u1z, u2x, u2y, u2z, p1x - p2x, p1y - p2y, p1z - p2z)
        denom = a * cc - b * b
        if denom > 1e-14 * a * cc:
            s1 = (b * e - cc * d) / denom
            s2 = (a * e - b * d) / denom
        else:
            s1 = s2 = math.nan
        if index > 0 and previous_sigma * sigma < 0.0:
            alpha = previous_sigma / (previous_sigma - sigma)
            at1 = previous_s1 + alpha * (s1 - previous_s1)
            at2 = previous_s2 + alpha * (s2 - previous_s2)
            if 0.0 <= at1 <= 1.0 and 0.0 <= at2 <= 1.0:
                return True
        previous_sigma, previous_s1, previous_s2 = sigma, s1, s2
    return False


@kernel
def collision_one(q, arrays):
    """
    Test one pose for collisions.

    Parameters
    ----------
    q : ndarray, shape (5,)
        Finite pose [m, m, m, rad, rad].
    arrays : CollisionArrays
        The model's constant arrays.

    Returns
    -------
    cable_distance, platform_distance : float
        Smallest cable-cable and cable-plate distances [m].
    crossing : bool
        True if a cable pair crossed on the straight path from the reference pose.

    """
    start, vector, plates = _segments(q, arrays.anchors, arrays.b_local, arrays.plate_local)
    pairs = arrays.pairs
    n_pairs = pairs.shape[0]
    distances = np.empty(n_pairs)
    cable_distance = math.inf
    for index in range(n_pairs):
        k, m = pairs[index, 0], pairs[index, 1]
        distances[index] = _segment_distance(
            start[k, 0], start[k, 1], start[k, 2], vector[k, 0], vector[k, 1], vector[k, 2],
            start[m, 0], start[m, 1], start[m, 2], vector[m, 0], vector[m, 1], vector[m, 2])
        cable_distance = min(cable_distance, distances[index])
    platform_distance = _platform_distance(start, vector, plates, arrays.cable_plate)
    # The reachability bound of CollisionModel._crossed: a flipped pair is followed
    # along the path only if its distance can close on the way.
    reference = arrays.reference_pose
    dx, dy, dz = q[0] - reference[0], q[1] - reference[1], q[2] - reference[2]
    travel = (math.sqrt(dx * dx + dy * dy + dz * dz)
              + 2.0 * (abs(q[3] - reference[3]) + 0.5 * abs(q[4] - reference[4]))
              * arrays.b_radius)
    limit = travel + 2.0 * arrays.clearance + 1e-9
    for index in range(n_pairs):
        if arrays.reference_distances[index] + distances[index] > limit:
            continue
        k, m = pairs[index, 0], pairs[index, 1]
        sigma = _triple_product(
            start[k, 0], start[k, 1], start[k, 2], vector[k, 0], vector[k, 1], vector[k, 2],
            start[m, 0], start[m, 1], start[m, 2], vector[m, 0], vector[m, 1], vector[m, 2])
        if np.sign(sigma) * arrays.reference_signs[index] < 0.0 \
                and _crossed_on_path(q, k, m, arrays):
            return cable_distance, platform_distance, True
    return cable_distance, platform_distance, False


@kernel
def collision_many(poses, arrays, cable_distance, platform_distance, crossing):
    """
    Run :func:`collision_one` for every pose of a batch.

    Parameters
    ----------
    poses : ndarray, shape (N, 5)
        Finite poses [m, m, m, rad, rad].
    arrays : CollisionArrays
        The model's constant arrays.
    cable_distance, platform_distance : ndarray, shape (N,)
        Output: smallest cable-cable and cable-plate distances [m].
    crossing : ndarray of bool, shape (N,)
        Output: True where a cable pair crossed since the reference pose.

    """
    for i in range(poses.shape[0]):
        cable_distance[i], platform_distance[i], crossing[i] = collision_one(poses[i], arrays)
