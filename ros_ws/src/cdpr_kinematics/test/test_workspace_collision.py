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
"""Collisions inside the robot (n_c of Eq. 63): distances, plates, crossing cables."""

from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.workspace import CollisionModel, is_feasible, Reason, WorkspaceError
from cdpr_kinematics.workspace.collision import (
    segment_distances, segment_rectangle_distances, triple_products)
import numpy as np
import pytest

PARAMS = load_robot_params()
HOME = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * np.pi])


def _brute_segment_distance(p, u, r, v, n=401):
    s = np.linspace(0.0, 1.0, n)
    a = p + s[:, None] * u
    b = r + s[:, None] * v
    return np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))


def test_segment_distances_match_dense_sampling():
    rng = np.random.default_rng(20)
    p, u, r, v = rng.normal(size=(4, 40, 3))
    u[0] = v[0] = [1.0, 0.0, 0.0]              # parallel pair
    r[0] = p[0] + [0.5, 0.3, 0.0]
    d = segment_distances(p, u, r, v)
    for k in range(40):
        brute = _brute_segment_distance(p[k], u[k], r[k], v[k])
        assert d[k] <= brute + 1e-12
        scale = np.linalg.norm(u[k]) + np.linalg.norm(v[k])
        assert d[k] == pytest.approx(brute, abs=5e-3 * scale)
    assert d[0] == pytest.approx(0.3, abs=1e-12)


def test_segment_rectangle_distances_match_dense_sampling():
    rng = np.random.default_rng(21)
    corner = np.zeros(3)
    edge1 = np.array([0.12, 0.0, 0.0])
    edge2 = np.array([0.0, 0.0, 0.1])
    grid = np.linspace(0.0, 1.0, 61)
    plate = corner + grid[:, None, None] * edge1 + grid[None, :, None] * edge2
    plate = plate.reshape(-1, 3)
    for _ in range(25):
        p = rng.uniform(-0.1, 0.2, 3)
        u = rng.uniform(-0.2, 0.2, 3)
        d = segment_rectangle_distances(p, u, corner, edge1, edge2)
        s = np.linspace(0.0, 1.0, 601)
        points = p + s[:, None] * u
        brute = np.min(np.linalg.norm(points[:, None] - plate[None], axis=-1))
        assert d <= brute + 1e-12
        assert d == pytest.approx(brute, abs=3e-3)
    # A segment through the middle of the plate pierces it.
    assert segment_rectangle_distances(np.array([0.06, -0.1, 0.05]), np.array([0.0, 0.2, 0.0]),
                                       corner, edge1, edge2) == 0.0


def test_constructed_cables_passing_through_each_other_change_the_sign():
    # Cable 1 fixed along x; cable 2 along y, moved down through cable 1.
    p, u = np.array([-1.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0])
    heights = np.linspace(0.2, -0.2, 41)
    r = np.stack([np.zeros_like(heights), np.full_like(heights, -1.0), heights], axis=-1)
    v = np.tile([0.0, 2.0, 0.0], (41, 1))
    sigma = triple_products(p, u, r, v)
    d = segment_distances(np.broadcast_to(p, r.shape), np.broadcast_to(u, r.shape), r, v)
    assert np.all(sigma[:20] > 0) and sigma[20] == 0.0 and np.all(sigma[21:] < 0)
    np.testing.assert_allclose(d, np.abs(heights), atol=1e-12)
    # The same motion beside the segment (lines meet on an extension): no contact.
    d_side = segment_distances(np.broadcast_to(p, r.shape), np.broadcast_to(u, r.shape),
                               r + [3.0, 0.0, 0.0], v)
    assert d_side.min() > 1.9


def test_pairs_exclude_only_cables_sharing_an_end_point():
    model = CollisionModel(PARAMS, reference_pose=HOME)
    assert len(model.pairs) == 66 - 8                 # 4 shared base, 4 shared platform points
    rng = np.random.default_rng(22)
    q = np.column_stack([rng.uniform(-0.4, 0.4, (50, 3)), rng.uniform(-0.5, 0.5, 50),
                         rng.uniform(1.0, 2.0, 50)])
    p, u = model.cable_segments(q)
    tested = {tuple(pair) for pair in model.pairs.tolist()}
    for k in range(12):
        for m in range(k + 1, 12):
            shared = np.allclose(p[:, k], p[:, m]) or np.allclose(p[:, k] + u[:, k],
                                                                  p[:, m] + u[:, m])
            assert shared == ((k, m) not in tested)
    for i in range(4):
        # A parallel pair never crosses (coplanar: no reference sign) but closes up as
        # the cables turn vertical: distance |B_i1 B_i2| sin(angle to the vertical).
        k, m = 3 * i, 3 * i + 1
        d = segment_distances(p[:, k], u[:, k], p[:, m], u[:, m])
        offset = np.linalg.norm(p[:, k] - p[:, m], axis=-1)
        sine = np.linalg.norm(np.cross(u[:, k], [0.0, 0.0, 1.0]), axis=-1) / np.linalg.norm(
            u[:, k], axis=-1)
        np.testing.assert_allclose(d, offset * sine, rtol=1e-9)
        assert model.reference_signs[model.pairs.tolist().index([k, m])] == 0.0


def test_half_turn_winds_the_cables_only_the_crossing_test_sees_it():
    model = CollisionModel(PARAMS, reference_pose=HOME)
    turned = HOME + [0.0, 0.0, 0.0, np.pi, 0.0]
    result = model.check(turned)
    # Distances at the end pose are as large as at home: no distance test can tell.
    assert result.cable_distance > model.clearance
    assert result.platform_distance > model.clearance
    assert bool(result.crossing)
    feasible = is_feasible(turned, None, PARAMS)
    assert not feasible.feasible and feasible.code == Reason.CABLE_CROSSING
    # A small turn and a translation are free.
    small = model.check(np.array([[0, 0, 0, 0.05, 0.5 * np.pi], [0.1, -0.1, 0.05, 0.0,
                                                                 0.5 * np.pi]]))
    assert not small.collides.any()


def test_cable_collision_distance_threshold_and_plate_piercing():
    model = CollisionModel(PARAMS, clearance=0.005, reference_pose=HOME)
    # Near the base walls cables 13 and 22 (and the symmetric pairs) come together.
    near_wall = model.check(np.array([0.55, 0.0, 0.0, 0.0, 0.5 * np.pi]))
    assert near_wall.cable_collision and near_wall.cable_distance < 0.005
    loose = CollisionModel(PARAMS, clearance=0.0, reference_pose=HOME)
    assert not loose.check(np.array([0.3, 0.0, 0.0, 0.0, 0.5 * np.pi])).cable_collision
    # A quarter turn makes cables cut through the other sub-platform.
    quarter = model.check(np.array([0.0, 0.0, 0.0, 0.5 * np.pi, 0.5 * np.pi]))
    assert quarter.platform_collision and quarter.platform_distance == 0.0


def test_bad_collision_settings_are_rejected():
    with pytest.raises(WorkspaceError, match='clearance'):
        CollisionModel(PARAMS, clearance=-0.001)
    with pytest.raises(WorkspaceError, match='reference pose'):
        CollisionModel(PARAMS, reference_pose=[0.0, 0.0, np.nan, 0.0, 1.0])
    with pytest.raises(WorkspaceError, match='collides'):
        CollisionModel(PARAMS, reference_pose=[0.0, 0.0, 0.0, 0.5 * np.pi, 0.5 * np.pi])


def test_clearance_is_a_cable_diameter_two_axes_one_diameter_a_plate_one_radius():
    from cdpr_kinematics.workspace import load_workspace_config, PAPER_CLEARANCE
    model = CollisionModel(PARAMS, reference_pose=HOME)
    assert model.clearance == PARAMS.cable_diameter > 0.0       # default: robot.yaml
    assert model.plate_clearance == 0.5 * PARAMS.cable_diameter
    thick = CollisionModel(PARAMS.replace(cable_diameter=0.006), reference_pose=HOME)
    assert (thick.clearance, thick.plate_clearance) == (0.006, 0.003)
    # The Table 2 presets: the paper's criterion, centre lines.
    assert load_workspace_config().clearance == PAPER_CLEARANCE == 0.0
    # Flags at the two thresholds, on poses near the wall and near the plates.
    rng = np.random.default_rng(7)
    q = np.tile(HOME, (400, 1))
    q[:, :3] += rng.uniform([-0.6, -0.6, -0.3], [0.6, 0.6, 0.3], size=(400, 3))
    q[:, 3] = rng.uniform(-0.4, 0.4, 400)
    for check in (thick.check, thick.check_vectorised):
        result = check(q)
        np.testing.assert_array_equal(result.cable_collision, result.cable_distance < 0.006)
        np.testing.assert_array_equal(result.platform_collision,
                                      result.platform_distance < 0.003)
    assert np.any((result.platform_distance >= 0.003) & (result.platform_distance < 0.006))
