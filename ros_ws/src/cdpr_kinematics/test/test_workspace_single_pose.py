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
"""The single-pose fast paths of the workspace check give the results of the batched paths."""

from cdpr_kinematics import dynamics
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.workspace import (
    collision, collision_kernel, criterion, is_feasible, Reason, SCENARIOS, WorkspaceCriterion,
    WorkspaceError)
from cdpr_kinematics.workspace.feasibility import collision_model
import numpy as np
import pytest

PARAMS = RobotParams()


def wide_poses(rng, n):
    """Poses over and beyond the workspace: free, colliding, crossed, infeasible."""
    return np.column_stack([rng.uniform(-0.55, 0.55, n), rng.uniform(-0.55, 0.55, n),
                            rng.uniform(-0.38, 0.3, n), rng.uniform(-2.0, 2.0, n),
                            rng.uniform(0.2, 2.9, n)])


def test_segment_kernel_is_bitwise_the_batched_one():
    rng = np.random.default_rng(40)
    p, u, r, v = (rng.normal(size=(300, 3)) for _ in range(4))
    v[:50] = 2.0 * u[:50]                     # parallel pairs
    r[50:100] = p[50:100] + 5.0 * u[50:100]   # clamped far ends
    expected = collision.segment_distances(p, u, r, v)
    for function in (collision_kernel._segment_distance,
                     collision_kernel._segment_distance.py_func):
        kernel = [function(*p[k], *u[k], *r[k], *v[k]) for k in range(300)]
        np.testing.assert_array_equal(kernel, expected)


def test_compiled_collision_kernel_equals_its_python_source():
    rng = np.random.default_rng(45)
    model = collision_model(PARAMS)
    crossings = 0
    for q in wide_poses(rng, 60):
        compiled = collision_kernel.collision_one(q, model._arrays)
        source = collision_kernel.collision_one.py_func(q, model._arrays)
        assert compiled == source
        crossings += compiled[2]
    assert 0 < crossings < 60


def test_compiled_collision_checks_equal_the_vectorised_reference():
    rng = np.random.default_rng(41)
    model = collision_model(PARAMS)
    counts = np.zeros(3, dtype=int)
    poses = wide_poses(rng, 400)
    compiled = model.check(poses)
    reference = model.check_vectorised(poses)
    for field in ('cable_distance', 'platform_distance', 'crossing'):
        np.testing.assert_array_equal(getattr(compiled, field), getattr(reference, field))
    for q in poses:
        batch = model.check_vectorised(q)
        cable, platform, crossing = model.check_one(q)
        assert cable == float(batch.cable_distance)
        assert platform == float(batch.platform_distance)
        assert crossing == bool(batch.crossing)
        counts += [bool(batch.cable_collision), bool(batch.platform_collision), crossing]
    # The sample holds every kind of collision, and free poses.
    assert np.all(counts > 0) and np.all(counts < 400)


def test_single_pose_wrench_terms_are_bitwise_the_model_dynamics():
    rng = np.random.default_rng(42)
    for q in wide_poses(rng, 20):
        for qd in (None, rng.normal(0.0, 1.0, 5)):
            m_out, c_out, g_out = dynamics.dynamics_terms(
                q, np.zeros(5) if qd is None else qd, PARAMS)
            wrench0, matrix = criterion._single_pose_wrench_terms(q, qd, PARAMS)
            np.testing.assert_array_equal(wrench0, g_out if qd is None else g_out + c_out)
            np.testing.assert_array_equal(matrix, m_out[:, [0, 1, 2, 5, 6]])


def test_single_pose_margin_matches_the_batched_margin():
    rng = np.random.default_rng(43)
    f_min, f_max = criterion.tension_limits(PARAMS)
    signs = set()
    for k, q in enumerate(wide_poses(rng, 200)):
        box = list(SCENARIOS.values())[k % 4].box
        j = jacobian(q, PARAMS)
        wrench0, matrix = criterion.required_wrench_terms(q, PARAMS)
        fast = criterion.single_pose_margin(j, wrench0, matrix, box.vertices(), f_min, f_max)
        batch = criterion.wrench_feasibility(j[None], wrench0[None], matrix[None],
                                             box.vertices(), f_min, f_max, with_margin=True)
        assert fast == pytest.approx(float(batch.margin[0]), rel=1e-12, abs=1e-11)
        signs.add(fast >= 0.0)
    assert signs == {True, False}


def test_is_feasible_gives_the_batched_criterion_pose_by_pose():
    rng = np.random.default_rng(44)
    q = wide_poses(rng, 150)
    q[::7, :3] *= 0.3                           # more poses inside the workspace
    q[1::7, 0] = 0.7                            # outside the 1.2 m base
    box = SCENARIOS['scenario_4'].box
    batch = WorkspaceCriterion(PARAMS, box).evaluate(q, with_margin=True)
    codes = set()
    for k in range(len(q)):
        single = is_feasible(q[k], box, PARAMS)
        assert single.code == batch.reason[k] and single.feasible == batch.feasible[k]
        codes.add(int(single.code))
        if np.isfinite(batch.margin[k]):
            assert single.margin == pytest.approx(batch.margin[k], rel=1e-12, abs=1e-11)
        if np.isfinite(batch.clearance[k]):
            assert single.clearance == batch.clearance[k]
    assert {Reason.FEASIBLE, Reason.TENSION_LIMITS, Reason.OUTSIDE_BASE} <= codes
    assert codes & {Reason.CABLE_COLLISION, Reason.PLATFORM_COLLISION, Reason.CABLE_CROSSING}


def test_single_pose_bad_input_gives_a_clear_result_or_error():
    box = SCENARIOS['scenario_4'].box
    result = is_feasible([0.0, np.nan, 0.0, 0.0, 1.5], box, PARAMS)
    assert not result.feasible and result.code == Reason.NOT_FINITE
    result = is_feasible([0.0, 0.0, 0.0, 0.0, 1.5], box, PARAMS, qd=[0, 0, np.nan, 0, 0])
    assert not result.feasible and result.code == Reason.NOT_FINITE
    with pytest.raises(WorkspaceError, match='shape'):
        is_feasible(np.zeros(6), box, PARAMS)
    with pytest.raises(WorkspaceError, match='one pose'):
        is_feasible(np.zeros((2, 5)), box, PARAMS)
    with pytest.raises(WorkspaceError, match='AccelerationBox'):
        is_feasible(np.zeros(5), 'scenario_4', PARAMS)


def test_required_wrench_terms_still_reject_non_finite_poses():
    with pytest.raises(ValueError, match='NaN'):
        criterion.required_wrench_terms(np.array([0.0, 0.0, np.nan, 0.0, 1.5]), PARAMS)
    with pytest.raises(ValueError, match='NaN'):
        criterion.required_wrench_terms(np.array([0.0, 0.0, 0.0, 0.0, 1.5]), PARAMS,
                                        qd=np.array([np.inf, 0.0, 0.0, 0.0, 1.0]))


def test_check_one_rejects_malformed_poses():
    model = collision_model(PARAMS)
    for bad in ([0.0, 0.0, np.nan, 0.0, 1.5], np.zeros(4), np.zeros((2, 5))):
        with pytest.raises(WorkspaceError, match='one finite pose'):
            model.check_one(bad)
    assert model.check_one([0.0, 0.0, -0.1, 0.0, 1.6]) == model.check_one(
        np.array([0.0, 0.0, -0.1, 0.0, 1.6]))
