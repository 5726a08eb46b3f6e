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
"""Workspace hulls of the robot (Section 5): ordering, grid cross-check, resolution, centre."""

from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.workspace import (
    CentreError, estimate_centre, grid_workspace, scenario_hulls, SCENARIOS, workspace_hull,
    WorkspaceCriterion, WorkspaceError)
import numpy as np
import pytest

PARAMS = load_robot_params()
BOXES = {name: s.box for name, s in SCENARIOS.items()}


@pytest.fixture(scope='module')
def hulls_162():
    return scenario_hulls(PARAMS, BOXES, n_directions=162, accuracy=0.002, step=0.03)


def test_volumes_are_ordered_as_the_physics_requires(hulls_162):
    v = {name: hull.volume for name, hull in hulls_162.hulls.items()}
    assert v['scenario_4'] <= v['scenario_2'] <= v['scenario_1']
    assert v['scenario_4'] <= v['scenario_3'] <= v['scenario_1']
    for hull in hulls_162.hulls.values():
        assert 0.0 < hull.fraction < 1.0
        assert hull.fraction == pytest.approx(hull.volume / (1.2 * 1.2 * 0.8))
    # Ray by ray too: a larger box never reaches further.
    r = {name: hull.radii for name, hull in hulls_162.hulls.items()}
    assert np.all(r['scenario_4'] <= r['scenario_2'] + 0.002)
    assert np.all(r['scenario_3'] <= r['scenario_1'] + 0.002)


def test_boundary_points_are_feasible_inside_and_infeasible_outside(hulls_162):
    hull = hulls_162.hulls['scenario_2']
    criterion = WorkspaceCriterion(PARAMS, BOXES['scenario_2'],
                                   reference_pose=np.append(hulls_162.centre, [0.0, 0.5 * np.pi]))
    predicate = criterion.point_predicate(0.0, 0.5 * np.pi)
    inner = hull.centre + (hull.radii - hull.accuracy)[:, None] * hull.directions
    outer = hull.centre + (hull.radii + hull.accuracy)[:, None] * hull.directions
    assert predicate(inner).all()
    assert not predicate(outer[~hull.clipped]).any()
    assert np.all(hull.vertices >= hull.bounds[0] - 1e-12)
    assert np.all(hull.vertices <= hull.bounds[1] + 1e-12)


def test_hull_volume_agrees_with_the_grid_estimate():
    # Static workspace without collisions: large and nearly star-shaped.
    box = BOXES['scenario_1']
    hull = workspace_hull(PARAMS, box, n_directions=642, accuracy=0.001, collisions=False)
    grid = grid_workspace(PARAMS, box, spacing=0.04, centre=hull.centre, collisions=False)
    # Grid error: at most half the boundary cells; hull error: the chords of its
    # triangles cut the cuboid-like edges (below 2 % at 642 directions, see the
    # resolution test).
    tolerance = 0.5 * grid.boundary_cell_volume() + 0.02 * hull.volume
    assert abs(hull.volume - grid.volume) <= tolerance
    assert abs(hull.volume - grid.volume) / hull.volume < 0.05


def test_volume_is_independent_of_the_number_of_directions_beyond_642():
    box = BOXES['scenario_2']
    volumes = [workspace_hull(PARAMS, box, n_directions=n, accuracy=0.001,
                              collisions=False).volume for n in (162, 642, 2562)]
    # Inscribed triangulation: the volume grows with the directions and converges
    # (the step shrinks about 3x per subdivision level). Stated resolution: 642
    # directions within 2.5 % of 2562 (and of the converged value within 3 %).
    assert volumes[0] < volumes[1] < volumes[2]
    assert volumes[2] - volumes[1] < 0.5 * (volumes[1] - volumes[0])
    assert volumes[1] == pytest.approx(volumes[2], rel=0.025)


def test_workspace_is_symmetric_about_the_vertical_axis(hulls_162):
    hull = hulls_162.hulls['scenario_1']
    np.testing.assert_allclose(hull.centroid[:2], 0.0, atol=0.01)
    assert hulls_162.centre[0] == pytest.approx(0.0, abs=1e-9)
    assert hulls_162.centre[1] == pytest.approx(0.0, abs=1e-9)


def test_collisions_only_shrink_the_workspace(hulls_162):
    free = scenario_hulls(PARAMS, {'scenario_1': BOXES['scenario_1']}, n_directions=162,
                          accuracy=0.002, step=0.03, collisions=False,
                          centre=hulls_162.centre)
    assert np.all(hulls_162.hulls['scenario_1'].radii <= free.hulls['scenario_1'].radii + 0.002)
    assert hulls_162.collision_radii is not None and free.collision_radii is None


def test_centre_outside_the_base_or_infeasible_is_rejected():
    box = BOXES['scenario_4']
    with pytest.raises(CentreError, match='outside the base'):
        workspace_hull(PARAMS, box, centre=[0.0, 0.0, 0.5], n_directions=12)
    with pytest.raises(CentreError, match='not feasible'):
        workspace_hull(PARAMS, box, centre=[0.0, 0.0, 0.39], n_directions=12)
    with pytest.raises(WorkspaceError, match='theta'):
        workspace_hull(PARAMS, box, theta=3.1, n_directions=12)
    with pytest.raises(WorkspaceError, match='directions'):
        workspace_hull(PARAMS, box, n_directions=100)
    # 60 N of weight on cables of at most 5 N each: no feasible point anywhere.
    heavy = PARAMS.replace(m_ee=5.0)
    tight = WorkspaceCriterion(heavy, box, f_max=5.0, collisions=False)
    with pytest.raises(CentreError, match='no feasible point'):
        estimate_centre([tight], 0.0, 0.5 * np.pi, heavy)
