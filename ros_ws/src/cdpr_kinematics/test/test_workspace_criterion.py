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
"""Workspace criterion of Eq. (61)-(64): tensions per box vertex, margins, bad input."""

from cdpr_kinematics import dynamics
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.workspace import (
    AccelerationBox, AccelerationBoxError, is_feasible, load_workspace_config, Reason,
    SCENARIOS, tension_feasibility, tension_limits, TensionLimitsError, WorkspaceCriterion,
    WorkspaceError)
from cdpr_kinematics.workspace.criterion import tension_solutions
import numpy as np
import pytest
from scipy.optimize import linprog

PARAMS = load_robot_params()
SELECT = [0, 1, 2, 5, 6]


def _poses(rng, n, orientation=True):
    q = np.empty((n, 5))
    q[:, 0] = rng.uniform(-0.55, 0.55, n)
    q[:, 1] = rng.uniform(-0.55, 0.55, n)
    q[:, 2] = rng.uniform(-0.38, 0.38, n)
    q[:, 3] = rng.uniform(-0.6, 0.6, n) if orientation else 0.0
    q[:, 4] = rng.uniform(1.0, 2.2, n) if orientation else 0.5 * np.pi
    return q


def _lp_tensions(q, qdd, params, f_min, f_max, qd=None):
    """Chebyshev LP: max t with f_min + t <= f <= f_max - t, -J^T f = M X_dd + c + G."""
    M, c, G = dynamics.dynamics_terms(q, np.zeros(5) if qd is None else qd, params)
    X_dd = np.zeros(7)
    X_dd[SELECT] = qdd
    wrench = M @ X_dd + G + (0.0 if qd is None else c)
    J = jacobian(q, params)
    a_eq = np.hstack([-J.T, np.zeros((7, 1))])
    a_ub = np.vstack([np.hstack([-np.eye(8), np.ones((8, 1))]),
                      np.hstack([np.eye(8), np.ones((8, 1))])])
    b_ub = np.concatenate([-f_min, f_max])
    cost = np.zeros(9)
    cost[8] = -1.0
    result = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=wrench,
                     bounds=[(None, None)] * 9, method='highs')
    assert result.status == 0
    return -result.fun, result.x[:8]


def test_scenario_1_is_the_static_wrench_feasible_workspace():
    rng = np.random.default_rng(10)
    q = _poses(rng, 120)
    f_min, f_max = tension_limits(PARAMS)
    result = tension_feasibility(q, SCENARIOS['scenario_1'].box, PARAMS, with_margin=True)
    for k in range(len(q)):
        lp_margin, _ = _lp_tensions(q[k], np.zeros(5), PARAMS, f_min, f_max)
        # Static equilibrium -J^T f = G with f in [f_min, f_max], solved independently.
        assert result.feasible[k] == (lp_margin >= -1e-7)
        assert result.margin[k] == pytest.approx(lp_margin, abs=1e-6)
    assert 0.2 < result.feasible.mean() < 1.0


def test_every_vertex_is_checked_against_an_independent_lp():
    rng = np.random.default_rng(11)
    q = _poses(rng, 12)
    box = SCENARIOS['scenario_4'].box
    assert box.vertices().shape == (32, 5)
    f_min, f_max = tension_limits(PARAMS)
    result = tension_feasibility(q, box, PARAMS, with_margin=True)
    for k in range(len(q)):
        margins = [_lp_tensions(q[k], a, PARAMS, f_min, f_max)[0] for a in box.vertices()]
        assert result.margin[k] == pytest.approx(min(margins), abs=1e-6)


def test_vertex_feasibility_implies_feasibility_inside_the_box():
    # Convexity (workspace.acceleration_box): the required wrench is affine in the
    # acceleration and the producible wrenches are convex, so interior accelerations
    # need no extra check.
    rng = np.random.default_rng(12)
    box = SCENARIOS['scenario_4'].box
    f_min, f_max = tension_limits(PARAMS)
    q = _poses(rng, 60, orientation=False)
    ok = tension_feasibility(q, box, PARAMS).feasible
    assert ok.any()
    for pose in q[ok][:5]:
        for a in rng.uniform(box.lower, box.upper, size=(8, 5)):
            margin, tensions = _lp_tensions(pose, a, PARAMS, f_min, f_max)
            assert margin >= -1e-9
            assert np.all(tensions >= f_min - 1e-6) and np.all(tensions <= f_max + 1e-6)


def test_adding_accelerations_never_grows_the_workspace():
    rng = np.random.default_rng(13)
    q = _poses(rng, 1500)
    ok = {name: tension_feasibility(q, s.box, PARAMS).feasible for name, s in SCENARIOS.items()}
    assert not np.any(ok['scenario_2'] & ~ok['scenario_1'])
    assert not np.any(ok['scenario_3'] & ~ok['scenario_1'])
    assert not np.any(ok['scenario_4'] & ~ok['scenario_2'])
    assert not np.any(ok['scenario_4'] & ~ok['scenario_3'])
    assert ok['scenario_4'].sum() < ok['scenario_2'].sum() < ok['scenario_1'].sum()


def test_tension_solutions_solve_the_dynamic_equation_and_span_the_null_space():
    rng = np.random.default_rng(14)
    q = _poses(rng, 200)
    J = jacobian(q, PARAMS)
    rhs = rng.normal(size=(200, 7, 3))
    n, parts, singular = tension_solutions(J, rhs)
    assert not singular.any()
    JT = np.swapaxes(J, -1, -2)
    np.testing.assert_allclose(-JT @ parts, rhs, atol=1e-9)
    np.testing.assert_allclose(np.einsum('...ij,...j->...i', JT, n), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    # Same null space when the LU block is singular (QR path): duplicate cable rows.
    J2 = J[:3].copy()
    J2[:, 1] = J2[:, 0]
    n2, parts2, singular2 = tension_solutions(J2, rhs[:3])
    assert not singular2.any()
    np.testing.assert_allclose(-np.swapaxes(J2, -1, -2) @ parts2, rhs[:3], atol=1e-9)
    np.testing.assert_allclose(np.einsum('...ji,...j->...i', J2, n2), 0.0, atol=1e-12)


def test_rank_deficient_jacobian_is_infeasible_as_singular():
    from cdpr_kinematics.workspace.criterion import wrench_feasibility
    rng = np.random.default_rng(15)
    J = jacobian(_poses(rng, 4), PARAMS)
    J[1, :, 6] = 0.0                      # no cable can act on theta: rank 6
    f_min, f_max = tension_limits(PARAMS)
    result = wrench_feasibility(J, np.tile([0, 0, 11.0, 0, 0, 0, 0], (4, 1)),
                                np.zeros((4, 7, 5)), np.zeros((1, 5)), f_min, f_max, True)
    assert result.singular.tolist() == [False, True, False, False]
    assert not result.feasible[1] and result.margin[1] == -np.inf


def test_tensions_at_the_centre_hold_the_weight_with_positive_margin():
    q = np.array([0.0, 0.0, -0.04, 0.0, 0.5 * np.pi])
    f_min, f_max = tension_limits(PARAMS)
    margin, tensions = _lp_tensions(q, np.zeros(5), PARAMS, f_min, f_max)
    result = is_feasible(q, None, PARAMS)
    assert result.feasible and result.code == Reason.FEASIBLE
    assert result.margin == pytest.approx(margin, abs=1e-6) and margin > 0.5
    # Vertical balance of the cable forces: sum s_z f = total weight.
    s_z = -jacobian(q, PARAMS)[:, 2]
    assert s_z @ tensions == pytest.approx(PARAMS.total_mass * 9.81, rel=1e-9)


def test_velocity_terms_vanish_with_centres_of_mass_on_the_axis_and_count_otherwise():
    rng = np.random.default_rng(16)
    q = _poses(rng, 400)
    qd = np.tile([0.0, 0.0, 0.0, 8.0, 5.0], (400, 1))
    box = SCENARIOS['scenario_2'].box
    still = tension_feasibility(q, box, PARAMS, with_margin=True).margin
    moving = tension_feasibility(q, box, PARAMS, qd=qd, with_margin=True).margin
    np.testing.assert_allclose(moving, still, atol=1e-9)     # the paper's C(X) = 0
    offset = PARAMS.replace(c_p1=np.array([0.03, 0.0, -0.075]))
    still = tension_feasibility(q, box, offset, with_margin=True).margin
    moving = tension_feasibility(q, box, offset, qd=qd, with_margin=True).margin
    assert np.max(np.abs(moving - still)) > 0.05
    f_min, f_max = tension_limits(offset)
    lp = min(_lp_tensions(q[0], a, offset, f_min, f_max, qd=qd[0])[0] for a in box.vertices())
    assert moving[0] == pytest.approx(lp, abs=1e-6)


def test_per_pose_accelerations_match_a_box_around_each_planned_acceleration():
    rng = np.random.default_rng(17)
    q = _poses(rng, 30)
    planned = rng.uniform(-1.0, 1.0, size=(30, 5))
    offsets = AccelerationBox.symmetric([0.3] * 3, [5.0] * 2).vertices()
    criterion = WorkspaceCriterion(PARAMS, collisions=False)
    batch = criterion.evaluate(q, accelerations=planned[:, None, :] + offsets, with_margin=True)
    for k in range(30):
        half = np.array([0.3, 0.3, 0.3, 5.0, 5.0])
        box = AccelerationBox.from_pose_acceleration(planned[k] - half, planned[k] + half)
        single = is_feasible(q[k], box, PARAMS, collisions=False)
        assert single.feasible == batch.feasible[k]
        assert single.margin == pytest.approx(batch.margin[k], abs=1e-9)


def test_batch_reasons_follow_the_order_of_the_checks():
    criterion = WorkspaceCriterion(PARAMS, SCENARIOS['scenario_4'].box)
    q = np.array([
        [0.0, 0.0, -0.04, 0.0, 0.5 * np.pi],      # feasible
        [np.nan, 0.0, 0.0, 0.0, 0.5 * np.pi],     # not finite
        [0.7, 0.0, 0.0, 0.0, 0.5 * np.pi],        # outside the base
        [0.0, 0.0, 0.0, 0.0, 3.1],                # theta out of range
        [0.0, 0.0, 0.39, 0.0, 0.5 * np.pi],       # tensions (cables nearly horizontal)
    ])
    result = criterion.evaluate(q)
    assert result.reason.tolist() == [Reason.FEASIBLE, Reason.NOT_FINITE, Reason.OUTSIDE_BASE,
                                      Reason.THETA_RANGE, Reason.TENSION_LIMITS]
    for pose, code in zip(q, result.reason):
        single = criterion.check(pose)
        assert single.code == code and single.feasible == (code == Reason.FEASIBLE)
        assert isinstance(single.reason, str) and single.reason


def test_presets_are_eq_64_in_si_units_and_match_the_config_file():
    box = SCENARIOS['scenario_4'].box
    np.testing.assert_array_equal(box.upper, [1.5, 1.5, 1.5, 150.0, 150.0])
    np.testing.assert_array_equal(box.lower, -box.upper)
    assert SCENARIOS['scenario_1'].box.is_static
    assert SCENARIOS['scenario_2'].box.vertices().shape == (8, 5)
    assert SCENARIOS['scenario_3'].box.vertices().shape == (4, 5)
    config = load_workspace_config()
    for name, scenario in SCENARIOS.items():
        loaded = config.scenario(name)
        np.testing.assert_array_equal(loaded.box.lower, scenario.box.lower)
        np.testing.assert_array_equal(loaded.box.upper, scenario.box.upper)
        assert loaded.theta == scenario.theta == pytest.approx(0.5 * np.pi)
    assert config.scenario('3').name == 'scenario_3'
    np.testing.assert_array_equal(config.f_max, PARAMS.f_max)


def test_bad_acceleration_boxes_are_rejected_clearly():
    with pytest.raises(AccelerationBoxError, match='5 values'):
        AccelerationBox(np.zeros(4), np.zeros(4))
    with pytest.raises(AccelerationBoxError, match='finite'):
        AccelerationBox([0, 0, np.nan, 0, 0], np.ones(5))
    with pytest.raises(AccelerationBoxError, match='z_dd = 1 m/s\\^2 exceeds'):
        AccelerationBox([0, 0, 1, 0, 0], [0, 0, 0, 0, 0])
    with pytest.raises(AccelerationBoxError, match='3 linear'):
        AccelerationBox.symmetric([1.5, 1.5], [1.0, 1.0])
    with pytest.raises(AccelerationBoxError, match='>= 0'):
        AccelerationBox.symmetric([1.5, -1.5, 1.5], [1.0, 1.0])
    with pytest.raises(WorkspaceError, match='AccelerationBox'):
        is_feasible(np.zeros(5), [0, 0, 0, 0, 0], PARAMS)


def test_bad_tension_limits_and_poses_are_rejected_clearly():
    with pytest.raises(TensionLimitsError, match='f_min\\[2\\] = 60 N exceeds f_max'):
        tension_limits(PARAMS, [0, 0, 60, 0, 0, 0, 0, 0], 50.0)
    with pytest.raises(TensionLimitsError, match='1 or 8 values'):
        tension_limits(PARAMS, [0.0, 1.0], 50.0)
    with pytest.raises(TensionLimitsError, match='>= 0'):
        tension_limits(PARAMS, -1.0, 50.0)
    with pytest.raises(WorkspaceError, match='shape'):
        is_feasible(np.zeros(4), None, PARAMS)
    with pytest.raises(WorkspaceError, match='one pose'):
        WorkspaceCriterion(PARAMS).check(np.zeros((2, 5)))
    result = is_feasible([0.0, 0.0, 0.0, 0.0, 1.5], None, PARAMS, qd=[np.inf, 0, 0, 0, 0])
    assert not result.feasible and result.code == Reason.NOT_FINITE


def test_margins_agree_with_the_model_librarys_tension_distribution():
    from cdpr_kinematics.tension_distribution import distribute_tensions
    rng = np.random.default_rng(18)
    q = _poses(rng, 25)
    box = SCENARIOS['scenario_2'].box
    f_min, f_max = tension_limits(PARAMS)
    ours = tension_feasibility(q, box, PARAMS, with_margin=True)
    M, _, G = dynamics.dynamics_terms(q, np.zeros_like(q), PARAMS)
    J = jacobian(q, PARAMS)
    for k in range(len(q)):
        margins = []
        for a in box.vertices():
            acc = np.zeros(7)
            acc[SELECT] = a
            solution = distribute_tensions(J[k], M[k] @ acc + G[k], f_min, f_max)
            margins.append(solution.margin)
        assert ours.feasible[k] == (min(margins) >= -1e-9)
        if ours.feasible[k]:
            # Both maximise the smallest slack (for infeasible poses the library
            # reports the slack of its LP solution, a different number).
            assert ours.margin[k] == pytest.approx(min(margins), abs=1e-6)
    assert 0 < ours.feasible.sum() < len(q)


def test_trajectory_feasibility_equals_is_feasible_sample_by_sample():
    from cdpr_kinematics.workspace import trajectory_feasibility
    t = np.linspace(0.0, 2.0, 40)
    q = np.stack([0.3 * np.cos(t), 0.3 * np.sin(t), -0.05 + 0.3 * t / 2.0, 0.2 * t,
                  np.full_like(t, 1.5)], axis=-1)
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    margin = np.array([0.5, 0.5, 0.5, 20.0, 20.0])
    batch = trajectory_feasibility(q, qd, qdd, PARAMS, margin)
    for k in range(len(t)):
        box = AccelerationBox.from_pose_acceleration(qdd[k] - margin, qdd[k] + margin)
        single = is_feasible(q[k], box, PARAMS, qd=qd[k])
        assert single.feasible == batch.feasible[k]
        assert single.code == batch.reason[k]
        if np.isfinite(single.margin):
            assert single.margin == pytest.approx(batch.margin[k], abs=1e-9)
    assert batch.feasible.any() and not batch.feasible.all()
