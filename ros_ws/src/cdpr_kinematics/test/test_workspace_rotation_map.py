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
"""The rotation map: feasible theta / phi intervals over a grid (Eq. 6, Eq. 63)."""

from cdpr_kinematics.geometry import end_effector_angle
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.workspace import (
    feasible_theta_intervals, rotation_map, SCENARIOS, WorkspaceError)
from cdpr_kinematics.workspace.rotation_map import brute_force_columns, FULL_TURN
import numpy as np
import pytest

PARAMS = load_robot_params()
# 32 cells per axis (two coarse-to-fine levels), a coarse theta lattice: seconds.
SETTINGS = {'spacing': 0.0375, 'theta_cells': 64, 'coarse_theta_cells': 8, 'levels': 2}


def _map(scenario, clearance, z=0.0, **changes):
    settings = dict(SETTINGS, **changes)
    return rotation_map(PARAMS, z, SCENARIOS[scenario].box, clearance=clearance, **settings)


def _brute(rmap, scenario, clearance):
    ii, jj = np.meshgrid(np.arange(rmap.x.size), np.arange(rmap.y.size), indexing='ij')
    points = np.column_stack([rmap.x[ii.ravel()], rmap.y[jj.ravel()],
                              np.full(ii.size, rmap.z)])
    columns = brute_force_columns(PARAMS, points, rmap.psi, rmap.thetas,
                                  SCENARIOS[scenario].box, clearance=clearance)
    return columns.reshape(rmap.mask.shape)


@pytest.mark.parametrize('scenario, clearance, z', [
    ('scenario_1', 0.0, 0.0), ('scenario_4', 0.0, -0.15), ('scenario_1', 0.002, 0.1)])
def test_map_matches_brute_force_sampling_of_the_criterion(scenario, clearance, z):
    rmap = _map(scenario, clearance, z)
    brute = _brute(rmap, scenario, clearance)
    assert brute.any() and not brute.all()          # boundaries in x, y and theta
    differing = np.any(rmap.mask != brute, axis=-1)
    # Coarse-to-fine brackets and coarse theta samples may miss a run shorter than
    # the coarse step; nearly every column is exact on the lattice.
    assert differing.mean() <= 0.02
    assert np.mean(rmap.mask != brute) <= 0.002
    # The brackets were used: far fewer evaluations than the brute force.
    assert rmap.n_evaluations < 0.5 * brute.size
    assert rmap.full_columns < rmap.x.size * rmap.y.size


def test_without_brackets_and_with_a_coarse_step_of_one_cell_the_map_is_the_brute_force():
    rmap = _map('scenario_4', 0.0, levels=0, coarse_theta_cells=1, spacing=0.075)
    brute = _brute(rmap, 'scenario_4', 0.0)
    np.testing.assert_array_equal(rmap.mask, brute)   # coarse step 1: the brute force


def test_phi_intervals_follow_eq_6_and_the_single_point_column():
    rmap = _map('scenario_1', 0.0)
    span = rmap.phi_range()
    i, j = np.argwhere(np.isfinite(span) & (span < np.nanmax(span)))[0]
    intervals = rmap.intervals(i, j)
    theta, phi = feasible_theta_intervals(
        PARAMS, [rmap.x[i], rmap.y[j], rmap.z], rmap.psi, SCENARIOS['scenario_1'].box,
        clearance=0.0, theta_cells=SETTINGS['theta_cells'],
        coarse_theta_cells=SETTINGS['coarse_theta_cells'])
    np.testing.assert_allclose(theta, [iv['theta_rad'] for iv in intervals])
    np.testing.assert_allclose(phi, [iv['phi_rad'] for iv in intervals])
    expected = np.sort(end_effector_angle(np.zeros_like(theta), theta, PARAMS), axis=-1)
    np.testing.assert_allclose(phi, expected)
    widest = max(hi - lo for lo, hi in theta)
    assert span[i, j] == pytest.approx((PARAMS.eta - 0.5) * widest)


def test_physical_clearance_and_accelerations_only_shrink_the_map():
    paper = _map('scenario_1', 0.0)
    cables = _map('scenario_1', PARAMS.cable_diameter)
    dynamic = _map('scenario_4', 0.0)
    assert np.all(paper.mask | ~cables.mask)          # cables of 2 mm: a subset
    assert cables.mask.sum() < paper.mask.sum()
    assert np.all(paper.mask | ~dynamic.mask)
    assert dynamic.mask.sum() < 0.9 * paper.mask.sum()


def test_full_turn_area_counts_nodes_with_360_degrees():
    rmap = _map('scenario_4', 0.0)
    span = rmap.phi_range()
    cell = (rmap.x[1] - rmap.x[0]) * (rmap.y[1] - rmap.y[0])
    assert rmap.full_turn_area() == pytest.approx(np.sum(span >= FULL_TURN - 1e-12) * cell)
    assert 0.0 < rmap.full_turn_area() < rmap.feasible_area()
    report = rmap.as_dict()
    assert report['full_turn_area_m2'] == rmap.full_turn_area()
    assert len(report['points']) == np.count_nonzero(np.any(rmap.mask, axis=-1))


def test_bad_rotation_map_settings_are_rejected():
    with pytest.raises(WorkspaceError, match='outside the base'):
        rotation_map(PARAMS, 0.5)
    with pytest.raises(WorkspaceError, match='finite'):
        rotation_map(PARAMS, float('nan'))
    with pytest.raises(WorkspaceError, match='theta_cells'):
        rotation_map(PARAMS, 0.0, theta_cells=1)
