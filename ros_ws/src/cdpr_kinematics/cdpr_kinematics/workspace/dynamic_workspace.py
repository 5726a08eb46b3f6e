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
Dynamic feasible workspace of the robot at a fixed orientation (Section 5).

:func:`scenario_hulls` computes the hulls of several acceleration boxes around
one common centre: the collision part of the criterion does not depend on the
accelerations, so its boundary along every ray is searched once and shared.
Along a ray the first infeasible point of an intersection of sets is the nearer
of the first infeasible points of each set, so the hull radius is the smaller of
the tension radius and the collision radius.

The centre is estimated by line searches through the base centre: along z at
x = y = 0, then along x and along y through that height; each time the middle
of the feasible run containing the best point (for every box, distances only
for the collisions) is kept. The crossing test of the collisions then starts at
the centre pose, the workspace centre of Eq. (63)'s n_c = 0.
"""

import dataclasses
import time

from cdpr_kinematics.workspace.collision import DEFAULT_CLEARANCE
from cdpr_kinematics.workspace.errors import CentreError, WorkspaceError
from cdpr_kinematics.workspace.feasibility import collision_model, WorkspaceCriterion
from cdpr_kinematics.workspace.grid import grid_from_predicate, slice_from_predicate
from cdpr_kinematics.workspace.hull import (
    box_exit_distances, DEFAULT_ACCURACY, DEFAULT_STEP, ray_search, WorkspaceHull)
from cdpr_kinematics.workspace.icosphere import icosphere, icosphere_level
from cdpr_kinematics.workspace.mesh_geometry import (
    mesh_bounding_box, mesh_centroid, mesh_surface_area, mesh_volume)
import numpy as np

#: Samples of each line search of the centre estimate.
_CENTRE_SAMPLES = 161


def base_bounds(params):
    """Return the base cuboid as (2, 3) lower and upper corners [m] (frame T_A at its centre)."""
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
    return np.stack([-half, half])


def _orientation(psi, theta, params):
    for name, value in (('psi', psi), ('theta', theta)):
        if not np.isfinite(value):
            raise WorkspaceError('%s must be finite, got %r' % (name, value))
    if not params.theta_min <= theta <= params.theta_max:
        raise WorkspaceError('theta = %g rad outside the robot range [%g, %g] rad'
                             % (theta, params.theta_min, params.theta_max))
    return float(psi), float(theta)


def _poses(points, psi, theta):
    q = np.empty(points.shape[:-1] + (5,))
    q[..., :3] = points
    q[..., 3] = psi
    q[..., 4] = theta
    return q


def _middle_of_run(ok, coordinates, prefer):
    """Return the middle coordinate of the feasible run nearest to ``prefer``, or None."""
    if not np.any(ok):
        return None
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
    runs = edges.reshape(-1, 2)                      # [start, stop) of each run
    centres = 0.5 * (coordinates[runs[:, 0]] + coordinates[runs[:, 1] - 1])
    lengths = runs[:, 1] - runs[:, 0]
    best = np.lexsort((np.abs(centres - prefer), -lengths))[0]
    return float(centres[best])


def estimate_centre(criteria, psi, theta, params, collisions=None):
    """
    Estimate a workspace centre feasible for every criterion.

    Parameters
    ----------
    criteria : sequence of WorkspaceCriterion
        Tension criteria (one per box), evaluated together.
    psi, theta : float
        Orientation [rad].
    params : RobotParams
        Model parameters (base size).
    collisions : CollisionModel, optional
        Distances tested as well (not the crossing test).

    Returns
    -------
    ndarray, shape (3,)
        Centre [m].

    Raises
    ------
    CentreError
        If no feasible point exists on the vertical line through the base centre.

    """
    bounds = base_bounds(params)

    def feasible(points):
        q = _poses(points, psi, theta)
        ok = np.ones(points.shape[0], dtype=bool)
        for criterion in criteria:
            ok &= criterion.evaluate(q).feasible
        if collisions is not None:
            ok &= ~collisions.check(q, crossing=False).collides
        return ok

    centre = np.zeros(3)
    for axis in (2, 0, 1):
        line = np.linspace(bounds[0, axis], bounds[1, axis], _CENTRE_SAMPLES)[1:-1]
        points = np.repeat(centre[None, :], line.size, axis=0)
        points[:, axis] = line
        middle = _middle_of_run(feasible(points), line, centre[axis])
        if middle is None:
            raise CentreError(
                'no feasible point on the line through %s m along %s at psi = %g, theta = %g '
                'rad: the workspace is empty or far from the base centre; give a centre'
                % (np.round(centre, 4).tolist(), 'xyz'[axis], psi, theta))
        centre[axis] = middle
    return centre


def _check_centre(centre, params):
    centre = np.asarray(centre, dtype=float)
    if centre.shape != (3,) or not np.all(np.isfinite(centre)):
        raise CentreError('workspace centre must be 3 finite coordinates [m], got %r'
                          % (centre.tolist() if centre.ndim else centre,))
    bounds = base_bounds(params)
    if np.any(centre <= bounds[0]) or np.any(centre >= bounds[1]):
        raise CentreError('workspace centre %s m is outside the base cuboid [%s, %s] m'
                          % (np.round(centre, 4).tolist(), bounds[0].tolist(),
                             bounds[1].tolist()))
    return centre


@dataclasses.dataclass(frozen=True)
class ScenarioHulls:
    """
    Hulls of several acceleration boxes around one centre.

    Attributes
    ----------
    hulls : dict
        Scenario name -> :class:`WorkspaceHull` (``elapsed`` = its own tension search
        plus an equal share of the centre and collision searches) [s].
    centre : ndarray, shape (3,)
        Common centre [m].
    psi, theta : float
        Orientation [rad].
    collision_radii : ndarray, shape (R,) or None
        Collision boundary along each ray [m] (None without collisions).
    timings : dict
        ``'centre'``, ``'collisions'``, ``'total'`` wall-clock times [s].

    """

    hulls: dict
    centre: np.ndarray
    psi: float
    theta: float
    collision_radii: object
    timings: dict


def scenario_hulls(params, boxes, psi=0.0, theta=0.5 * np.pi, n_directions=642,
                   accuracy=DEFAULT_ACCURACY, step=DEFAULT_STEP, centre=None, collisions=True,
                   clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None, qd=None):
    """
    Compute the dynamic feasible workspace hulls of several acceleration boxes.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    boxes : dict
        Name -> :class:`AccelerationBox` (Eq. 61).
    psi, theta : float
        Platform orientation [rad] (the paper: 0, pi/2).
    n_directions : int
        Rays, an icosphere vertex count (12, 42, 162, 642, 2562, ...).
    accuracy : float
        Boundary accuracy [m] (largest bracket width).
    step : float
        Coarse line-search step [m].
    centre : array_like, shape (3,), optional
        Common centre [m]; default :func:`estimate_centre`.
    collisions : bool
        Include n_c = 0 (cable and platform collisions).
    clearance : float or None
        Smallest distance of two cable axes [m] (half of it to a plate); 0: the
        paper's centre lines (the Table 2 presets); None: the robot's cable diameter.
    f_min, f_max : float or array_like, shape (8,), optional
        Tension bounds [N]; default from ``params``.
    qd : array_like, shape (5,), optional
        Common pose rate for the velocity terms [m/s, rad/s]; None: at rest.

    Returns
    -------
    ScenarioHulls
        One hull per box.

    Raises
    ------
    WorkspaceError
        For bad settings; :class:`CentreError` for a centre outside the base or
        infeasible for some box.

    """
    started = time.perf_counter()
    psi, theta = _orientation(psi, theta, params)
    if not boxes:
        raise WorkspaceError('give at least one acceleration box')
    directions, faces = icosphere(icosphere_level(n_directions))
    criteria = {name: WorkspaceCriterion(params, box, f_min, f_max, collisions=False)
                for name, box in boxes.items()}
    provisional = collision_model(params, clearance) if collisions else None
    if centre is None:
        centre = estimate_centre(list(criteria.values()), psi, theta, params, provisional)
    centre = _check_centre(centre, params)
    centre_pose = _poses(centre, psi, theta)
    for name, criterion in criteria.items():
        if not criterion.evaluate(centre_pose, qd=qd).feasible:
            raise CentreError('workspace centre %s m is not feasible for scenario %s (%s)'
                              % (np.round(centre, 4).tolist(), name,
                                 criterion.check(centre_pose, qd).reason))
    bounds = base_bounds(params)
    lengths = box_exit_distances(centre, directions, bounds[0], bounds[1])
    centre_time = time.perf_counter() - started
    collision_radii = None
    collision_clipped = np.ones(len(directions), dtype=bool)
    collision_time = 0.0
    if collisions:
        tic = time.perf_counter()
        model = collision_model(params, clearance, centre_pose)

        def collision_free(points):
            return ~model.check(_poses(points, psi, theta)).collides
        search = ray_search(collision_free, centre, directions, lengths, step, accuracy)
        collision_radii, collision_clipped = search.radius, search.clipped
        collision_time = time.perf_counter() - tic
    share = (centre_time + collision_time) / len(boxes)
    hulls = {}
    for name, criterion in criteria.items():
        tic = time.perf_counter()
        search = ray_search(criterion.point_predicate(psi, theta, qd), centre, directions,
                            lengths, step, accuracy)
        radii, clipped = search.radius, search.clipped
        if collision_radii is not None:
            nearer = collision_radii < radii
            radii = np.where(nearer, collision_radii, radii)
            clipped = clipped & collision_clipped
        hulls[name] = hull_from_radii(centre, directions, faces, radii, clipped, bounds,
                                      accuracy, search.n_evaluations,
                                      time.perf_counter() - tic + share)
    return ScenarioHulls(hulls=hulls, centre=centre, psi=psi, theta=theta,
                         collision_radii=collision_radii,
                         timings={'centre': centre_time, 'collisions': collision_time,
                                  'total': time.perf_counter() - started})


def hull_from_radii(centre, directions, faces, radii, clipped, bounds, accuracy,
                    n_evaluations=0, elapsed=0.0):
    """
    Build a :class:`WorkspaceHull` from boundary distances along icosphere rays.

    Parameters
    ----------
    centre : ndarray, shape (3,)
        Centre [m].
    directions : ndarray, shape (R, 3)
        Unit directions.
    faces : ndarray of intp, shape (F, 3)
        Icosphere triangles.
    radii : ndarray, shape (R,)
        Boundary distances [m].
    clipped : ndarray of bool, shape (R,)
        Rays that reached the bounds.
    bounds : ndarray, shape (2, 3)
        Clipping cuboid [m].
    accuracy : float
        Boundary accuracy [m].
    n_evaluations : int
        Criterion evaluations used.
    elapsed : float
        Computation time [s].

    Returns
    -------
    WorkspaceHull
        The hull with volume, surface, centroid, bounding box and base fraction.

    """
    vertices = centre + radii[:, None] * directions
    volume = mesh_volume(vertices, faces, centre)
    return WorkspaceHull(
        centre=centre, directions=directions, faces=faces, vertices=vertices, radii=radii,
        clipped=clipped, bounds=bounds, accuracy=float(accuracy), volume=volume,
        surface=mesh_surface_area(vertices, faces),
        centroid=mesh_centroid(vertices, faces, centre), bbox=mesh_bounding_box(vertices),
        fraction=volume / float(np.prod(bounds[1] - bounds[0])),
        n_evaluations=int(n_evaluations), elapsed=float(elapsed))


def workspace_hull(params, box, psi=0.0, theta=0.5 * np.pi, **options):
    """
    Compute the hull of one acceleration box; options as :func:`scenario_hulls`.

    Returns
    -------
    WorkspaceHull
        The hull (its ``elapsed`` includes the centre and collision searches).

    """
    return scenario_hulls(params, {'box': box}, psi, theta, **options).hulls['box']


def workspace_criterion_at_centre(params, box, psi, theta, centre, collisions=True,
                                  clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None):
    """Return the full :class:`WorkspaceCriterion`, its crossing test starting at ``centre``."""
    centre = _check_centre(centre, params)
    return WorkspaceCriterion(params, box, f_min, f_max, collisions, clearance,
                              _poses(centre, psi, theta))


def _criterion_about(params, box, psi, theta, centre, collisions, clearance, f_min, f_max):
    """Return the criterion about ``centre`` (estimated from the tensions if None)."""
    if centre is None:
        tension = WorkspaceCriterion(params, box, f_min, f_max, collisions=False)
        provisional = collision_model(params, clearance) if collisions else None
        centre = estimate_centre([tension], psi, theta, params, provisional)
    return workspace_criterion_at_centre(params, box, psi, theta, centre, collisions,
                                         clearance, f_min, f_max)


def grid_workspace(params, box, psi=0.0, theta=0.5 * np.pi, spacing=0.02, centre=None,
                   collisions=True, clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None):
    """
    Evaluate the full criterion on a grid over the base cuboid.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    box : AccelerationBox
        Required accelerations, Eq. (61).
    psi, theta : float
        Orientation [rad].
    spacing : float
        Cell edge [m].
    centre : array_like, shape (3,), optional
        Start of the crossing test [m]; default :func:`estimate_centre`.
    collisions, clearance, f_min, f_max
        As :func:`scenario_hulls`.

    Returns
    -------
    GridWorkspace
        Feasibility of every cell centre.

    """
    psi, theta = _orientation(psi, theta, params)
    criterion = _criterion_about(params, box, psi, theta, centre, collisions, clearance,
                                 f_min, f_max)
    return grid_from_predicate(criterion.point_predicate(psi, theta), base_bounds(params),
                               spacing)


def workspace_slice(params, box, z, psi=0.0, theta=0.5 * np.pi, spacing=0.01, centre=None,
                    collisions=True, clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None):
    """
    Evaluate the full criterion on the horizontal slice at height ``z`` [m].

    Returns
    -------
    x : ndarray, shape (nx,)
        [m].
    y : ndarray, shape (ny,)
        [m].
    mask : ndarray of bool, shape (nx, ny)
        True where feasible.

    """
    psi, theta = _orientation(psi, theta, params)
    criterion = _criterion_about(params, box, psi, theta, centre, collisions, clearance,
                                 f_min, f_max)
    return slice_from_predicate(criterion.point_predicate(psi, theta), z, base_bounds(params),
                                spacing)
