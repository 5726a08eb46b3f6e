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
Workspace hull by ray search from a centre (Section 5, after Pott's workspace hull).

A unit icosphere placed at the estimated workspace centre gives the search
directions. Along every ray the boundary is bracketed by a line search with a
coarse step (the first infeasible probe from the centre outwards), then located
by bisection until the bracket is no wider than the requested accuracy. A ray
that stays feasible up to the base cuboid ends there (the hull is clipped to the
base). The icosphere triangles, with their vertices moved to the boundary
points, triangulate the hull; its volume is the sum of the tetrahedra
(centre, triangle).

All rays advance together: each iteration evaluates the current probes of every
active ray in one call of the vectorised predicate.

The hull describes the star-shaped part of the workspace seen from the centre
(the set of points whose segment to the centre is feasible). For sets that are
not star-shaped use :mod:`cdpr_kinematics.workspace.grid`.
"""

import dataclasses
import time

from cdpr_kinematics.workspace.errors import CentreError, WorkspaceError
from cdpr_kinematics.workspace.icosphere import icosphere, icosphere_level
from cdpr_kinematics.workspace.mesh_geometry import (
    mesh_bounding_box, mesh_centroid, mesh_surface_area, mesh_volume)
import numpy as np

#: Default coarse step of the line search [m].
DEFAULT_STEP = 0.02
#: Default accuracy of the boundary (largest bracket width) [m].
DEFAULT_ACCURACY = 0.001
#: Probes per ray evaluated together during the line search.
_PROBES_PER_CALL = 4


@dataclasses.dataclass(frozen=True)
class RaySearchResult:
    """
    Boundary distances found along rays from a centre.

    Attributes
    ----------
    radius : ndarray, shape (R,)
        Estimated boundary distance [m] (bracket midpoint, or the ray length when clipped).
    inner : ndarray, shape (R,)
        Largest distance known feasible [m].
    outer : ndarray, shape (R,)
        Smallest distance known infeasible [m] (``inf`` when clipped).
    clipped : ndarray of bool, shape (R,)
        True where the ray stayed feasible up to the bounding box.
    n_evaluations : int
        Number of points given to the predicate.

    """

    radius: np.ndarray
    inner: np.ndarray
    outer: np.ndarray
    clipped: np.ndarray
    n_evaluations: int


def box_exit_distances(centre, directions, lower, upper):
    """
    Return the distance from ``centre`` along each direction to the box boundary.

    Parameters
    ----------
    centre : array_like, shape (3,)
        Start point inside the box [m].
    directions : array_like, shape (R, 3)
        Unit directions.
    lower, upper : array_like, shape (3,)
        Box corners [m].

    Returns
    -------
    ndarray, shape (R,)
        Distances [m].

    """
    centre = np.asarray(centre, dtype=float)
    directions = np.asarray(directions, dtype=float)
    with np.errstate(divide='ignore', invalid='ignore'):
        t_upper = np.where(directions > 0.0, (np.asarray(upper) - centre) / directions, np.inf)
        t_lower = np.where(directions < 0.0, (np.asarray(lower) - centre) / directions, np.inf)
    return np.minimum(t_upper, t_lower).min(axis=1)


def ray_search(predicate, centre, directions, ray_lengths, step=DEFAULT_STEP,
               accuracy=DEFAULT_ACCURACY):
    """
    Find the first boundary crossing along each ray: line search, then bisection.

    Parameters
    ----------
    predicate : callable
        ``predicate(points (N, 3)) -> bool (N,)``, True where feasible; vectorised.
    centre : array_like, shape (3,)
        Start of every ray [m]; assumed feasible.
    directions : array_like, shape (R, 3)
        Unit ray directions.
    ray_lengths : array_like, shape (R,)
        Length of each ray [m] (distance to the bounding box).
    step : float
        Coarse step of the line search [m], > 0.
    accuracy : float
        Largest final bracket width [m], > 0 and <= ``step``.

    Returns
    -------
    RaySearchResult
        The boundary distances.

    """
    if not (np.isfinite(step) and step > 0.0):
        raise WorkspaceError('line-search step must be a positive number of metres, got %r'
                             % (step,))
    if not (np.isfinite(accuracy) and 0.0 < accuracy <= step):
        raise WorkspaceError('accuracy must be in (0, step=%g] m, got %r' % (step, accuracy))
    centre = np.asarray(centre, dtype=float)
    directions = np.asarray(directions, dtype=float)
    lengths = np.asarray(ray_lengths, dtype=float)
    n_rays = directions.shape[0]
    inner = np.zeros(n_rays)
    outer = np.full(n_rays, np.inf)
    evaluations = 0
    # Line search: march outwards, a few probes per ray and call.
    active = np.flatnonzero(lengths > 0.0)
    offsets = np.arange(1, _PROBES_PER_CALL + 1) * step
    while active.size:
        t = np.minimum(inner[active, None] + offsets, lengths[active, None])  # (A, K)
        points = centre + t[..., None] * directions[active, None, :]
        ok = np.asarray(predicate(points.reshape(-1, 3)), dtype=bool).reshape(t.shape)
        evaluations += t.size
        bad = ~ok
        hit = bad.any(axis=1)
        first = np.argmax(bad, axis=1)
        rows = np.arange(active.size)
        # Rays that met an infeasible probe: bracket [previous probe, that probe].
        prev = np.where(first > 0, t[rows, first - 1], inner[active])
        hit_rays = active[hit]
        outer[hit_rays] = t[rows, first][hit]
        inner[hit_rays] = prev[hit]
        # Rays that stayed feasible: advance; done at the end of the ray.
        go = active[~hit]
        inner[go] = t[~hit, -1]
        active = go[inner[go] < lengths[go]]
    # Bisection inside the brackets.
    bracketed = np.isfinite(outer)
    while True:
        todo = np.flatnonzero(bracketed & (outer - inner > accuracy))
        if not todo.size:
            break
        mid = 0.5 * (inner[todo] + outer[todo])
        ok = np.asarray(predicate(centre + mid[:, None] * directions[todo]), dtype=bool)
        evaluations += todo.size
        inner[todo[ok]] = mid[ok]
        outer[todo[~ok]] = mid[~ok]
    radius = np.where(bracketed, 0.5 * (inner + outer), inner)
    return RaySearchResult(radius=radius, inner=inner, outer=outer, clipped=~bracketed,
                           n_evaluations=evaluations)


@dataclasses.dataclass(frozen=True)
class WorkspaceHull:
    """
    Triangulated workspace hull and its measures.

    Attributes
    ----------
    centre : ndarray, shape (3,)
        Centre of the ray search [m].
    directions : ndarray, shape (R, 3)
        Unit ray directions (icosphere vertices).
    faces : ndarray of intp, shape (F, 3)
        Triangles over the vertices, counter-clockwise seen from outside.
    vertices : ndarray, shape (R, 3)
        Boundary points [m].
    radii : ndarray, shape (R,)
        Boundary distances from the centre [m].
    clipped : ndarray of bool, shape (R,)
        True where the ray reached the bounding (base) cuboid.
    bounds : ndarray, shape (2, 3)
        Clipping cuboid, lower and upper corner [m].
    accuracy : float
        Largest bracket width of the boundary points [m].
    volume : float
        Enclosed volume [m^3].
    surface : float
        Surface area [m^2].
    centroid : ndarray, shape (3,)
        Centroid of the enclosed solid [m].
    bbox : ndarray, shape (2, 3)
        Bounding box of the hull [m].
    fraction : float
        ``volume`` over the volume of ``bounds`` [-].
    n_evaluations : int
        Predicate evaluations used [-].
    elapsed : float
        Wall-clock time of the search [s].

    """

    centre: np.ndarray
    directions: np.ndarray
    faces: np.ndarray
    vertices: np.ndarray
    radii: np.ndarray
    clipped: np.ndarray
    bounds: np.ndarray
    accuracy: float
    volume: float
    surface: float
    centroid: np.ndarray
    bbox: np.ndarray
    fraction: float
    n_evaluations: int
    elapsed: float

    def summary(self):
        """Return the scalar measures as a JSON-ready dict (SI units)."""
        return {
            'volume_m3': self.volume,
            'fraction_of_base': self.fraction,
            'surface_m2': self.surface,
            'centroid_m': [float(v) for v in self.centroid],
            'bbox_min_m': [float(v) for v in self.bbox[0]],
            'bbox_max_m': [float(v) for v in self.bbox[1]],
            'centre_m': [float(v) for v in self.centre],
            'directions': int(self.directions.shape[0]),
            'accuracy_m': self.accuracy,
            'clipped_rays': int(np.count_nonzero(self.clipped)),
            'evaluations': self.n_evaluations,
            'time_s': self.elapsed,
        }


def hull_from_predicate(predicate, centre, bounds, n_directions=642, step=DEFAULT_STEP,
                        accuracy=DEFAULT_ACCURACY):
    """
    Compute the hull of a point set given by a vectorised predicate.

    Parameters
    ----------
    predicate : callable
        ``predicate(points (N, 3)) -> bool (N,)`` [m]; True inside the set.
    centre : array_like, shape (3,)
        Centre of the search [m]; must be inside ``bounds`` and satisfy the predicate.
    bounds : array_like, shape (2, 3)
        Clipping cuboid, lower and upper corner [m].
    n_directions : int
        Number of rays, an icosphere vertex count (12, 42, 162, 642, 2562, ...).
    step : float
        Coarse line-search step [m].
    accuracy : float
        Boundary accuracy (largest bracket width) [m].

    Returns
    -------
    WorkspaceHull
        The hull and its measures.

    Raises
    ------
    CentreError
        If the centre is outside the bounds or not in the set.
    WorkspaceError
        For bad bounds, direction counts, steps or accuracies.

    """
    started = time.perf_counter()
    bounds = np.asarray(bounds, dtype=float)
    if bounds.shape != (2, 3) or not np.all(np.isfinite(bounds)) \
            or not np.all(bounds[1] > bounds[0]):
        raise WorkspaceError('bounds must be finite, shape (2, 3), lower < upper; got %r'
                             % (bounds.tolist(),))
    centre = np.asarray(centre, dtype=float)
    if centre.shape != (3,) or not np.all(np.isfinite(centre)):
        raise CentreError('hull centre must be 3 finite coordinates [m], got %r' % (centre,))
    if np.any(centre <= bounds[0]) or np.any(centre >= bounds[1]):
        raise CentreError(
            'hull centre %s m is outside the base cuboid [%s, %s] m'
            % (np.round(centre, 4).tolist(), bounds[0].tolist(), bounds[1].tolist()))
    if not bool(np.asarray(predicate(centre[None, :]), dtype=bool)[0]):
        raise CentreError('hull centre %s m is not feasible; choose a feasible centre'
                          % (np.round(centre, 4).tolist(),))
    directions, faces = icosphere(icosphere_level(n_directions))
    lengths = box_exit_distances(centre, directions, bounds[0], bounds[1])
    search = ray_search(predicate, centre, directions, lengths, step, accuracy)
    vertices = centre + search.radius[:, None] * directions
    volume = mesh_volume(vertices, faces, centre)
    return WorkspaceHull(
        centre=centre, directions=directions, faces=faces, vertices=vertices,
        radii=search.radius, clipped=search.clipped, bounds=bounds, accuracy=float(accuracy),
        volume=volume, surface=mesh_surface_area(vertices, faces),
        centroid=mesh_centroid(vertices, faces, centre), bbox=mesh_bounding_box(vertices),
        fraction=volume / float(np.prod(bounds[1] - bounds[0])),
        n_evaluations=1 + search.n_evaluations, elapsed=time.perf_counter() - started)
