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
"""Tests of the tension distribution: wrench equation, bounds, interval, infeasibility."""

import functools

from cdpr_kinematics import testing
from cdpr_kinematics.dynamics import gravity_vector, platform_wrench
from cdpr_kinematics.jacobian import jacobian, physical_cable_jacobian
from cdpr_kinematics.params import RobotParams
from cdpr_kinematics.tension_distribution import (
    distribute_tensions, distribute_tensions_batch, feasible_tension_interval)
from cdpr_kinematics.tension_nullspace import _solve_rest, nullspace_tensions
import numpy as np
import pytest

PARAMS = RobotParams()


#: The pose box of these tests (narrower than the default of testing.random_poses).
random_poses = functools.partial(testing.random_poses, low=(-0.4, -0.4, -0.3, -0.5, 0.8),
                                 high=(0.4, 0.4, 0.15, 0.5, 2.3))


def test_static_tensions_at_the_centre_are_positive():
    q = np.array([0.0, 0.0, 0.0, 0.0, np.pi / 2])
    j = jacobian(q, PARAMS)
    w = gravity_vector(q, PARAMS)
    sol = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max)
    assert sol.feasible and sol.method == 'nullspace' and sol.violated is None
    assert np.all(sol.tensions > 0.0)
    np.testing.assert_allclose(-j.T @ sol.tensions, w, atol=1e-12)
    # The vertical components of the cable forces carry the weight.
    assert sol.tensions.sum() > PARAMS.total_mass * 9.81 * 0.99


def test_solutions_satisfy_wrench_and_bounds_and_maximise_the_margin():
    rng = np.random.default_rng(20)
    for q in random_poses(rng, 40):
        qdd = rng.normal(0.0, 0.5, 5)
        j = jacobian(q, PARAMS)
        w = platform_wrench(q, np.zeros(5), qdd, PARAMS)
        sol = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max)
        lp = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max, method='lp')
        assert sol.feasible == lp.feasible
        if not sol.feasible:
            continue
        np.testing.assert_allclose(-j.T @ sol.tensions, w, atol=1e-10)
        assert np.all(sol.tensions >= PARAMS.f_min - 1e-12)
        assert np.all(sol.tensions <= PARAMS.f_max + 1e-12)
        np.testing.assert_allclose(-j.T @ lp.tensions, w, atol=1e-8)
        # Both maximise the smallest slack: the same optimum by two methods.
        assert sol.margin == pytest.approx(lp.margin, abs=1e-7)
        # Ends of the interval: some tension is exactly on a bound.
        n = sol.nullspace
        np.testing.assert_allclose(j.T @ n, 0.0, atol=1e-12)
        for end in sol.interval:
            f = sol.tensions + (end - n @ sol.tensions) * n
            slack = np.minimum(f - PARAMS.f_min, PARAMS.f_max - f)
            assert slack.min() == pytest.approx(0.0, abs=1e-9)


def test_reference_tension_gives_the_closest_feasible_solution():
    q = np.array([0.2, -0.1, 0.05, 0.1, 1.2])
    j = jacobian(q, PARAMS)
    w = gravity_vector(q, PARAMS)
    f_ref = np.full(8, 5.0)
    sol = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max, f_ref=f_ref)
    n = sol.nullspace
    lam = np.linspace(*sol.interval, 2001)
    family = sol.tensions + (lam - n @ sol.tensions)[:, None] * n
    distances = np.linalg.norm(family - f_ref, axis=1)
    assert np.linalg.norm(sol.tensions - f_ref) <= distances.min() + 1e-12


def test_cables_cannot_push_and_cannot_exceed_f_max():
    q = np.array([0.1, 0.1, 0.0, 0.0, np.pi / 2])
    j = jacobian(q, PARAMS)
    # Falling faster than gravity needs negative tensions.
    w = platform_wrench(q, np.zeros(5), np.array([0.0, 0.0, -15.0, 0.0, 0.0]), PARAMS)
    sol = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max)
    assert not sol.feasible and sol.violated[1] == 'f_min' and sol.margin < 0.0
    assert sol.interval[0] > sol.interval[1]
    assert not distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max, method='lp').feasible
    # A heavy payload overloads the cables.
    heavy = PARAMS.replace(m_ee=60.0)
    sol = distribute_tensions(j, gravity_vector(q, heavy), heavy.f_min, heavy.f_max)
    assert not sol.feasible and sol.violated[1] == 'f_max'
    assert 'infeasible' in sol.message


def test_lp_handles_other_cable_sets():
    """Twelve individual cables (5 redundancies): the LP fallback."""
    q = np.array([0.05, -0.1, 0.0, 0.1, 1.4])
    j12 = physical_cable_jacobian(q, PARAMS)
    w = gravity_vector(q, PARAMS)
    sol = distribute_tensions(j12, w, 0.0, 25.0)
    assert sol.method == 'lp' and sol.feasible and sol.interval is None
    np.testing.assert_allclose(-j12.T @ sol.tensions, w, atol=1e-8)
    assert np.all(sol.tensions >= -1e-9) and np.all(sol.tensions <= 25.0 + 1e-9)


def test_rank_deficient_jacobian_falls_back_to_lp():
    j = jacobian(np.array([0.0, 0.0, 0.0, 0.0, np.pi / 2]), PARAMS)
    j[:, 4] = j[:, 3]                     # two identical columns: rank 6
    w = np.zeros(7)
    w[2] = 10.0
    w[4] = 1.0                           # not in the range of J^T
    sol = distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max)
    assert sol.method == 'lp' and not sol.feasible and 'no cable tensions' in sol.message
    with pytest.raises(ValueError, match='nullspace method needs'):
        distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max, method='nullspace')


def test_vectorised_interval_matches_single_calls():
    rng = np.random.default_rng(21)
    q = random_poses(rng, 30)
    qdd = rng.normal(0.0, 2.0, (30, 5))
    j = jacobian(q, PARAMS)
    w = platform_wrench(q, np.zeros((30, 5)), qdd, PARAMS)
    batch = feasible_tension_interval(j, w, PARAMS.f_min, PARAMS.f_max)
    for k in range(30):
        sol = distribute_tensions(j[k], w[k], PARAMS.f_min, PARAMS.f_max)
        assert bool(batch.feasible[k]) == sol.feasible
        np.testing.assert_allclose([batch.lower[k], batch.upper[k]], sol.interval, atol=1e-9)
        if sol.feasible:
            np.testing.assert_allclose(batch.tensions[k], sol.tensions, atol=1e-8)
            assert batch.margin[k] == pytest.approx(sol.margin, abs=1e-8)
    assert batch.feasible.any() and not batch.feasible.all()


@pytest.mark.parametrize('kwargs, match', [
    ({'J': np.zeros((8, 7)), 'wrench': np.zeros(6)}, 'wrench must have shape'),
    ({'J': np.zeros((6, 7)), 'wrench': np.zeros(7)}, 'Jacobian J must have shape'),
    ({'J': np.full((8, 7), np.nan), 'wrench': np.zeros(7)}, 'NaN'),
    ({'J': np.zeros((8, 7)), 'wrench': np.zeros(7), 'f_min': 10.0, 'f_max': 5.0},
     'must not exceed'),
    ({'J': np.zeros((8, 7)), 'wrench': np.zeros(7), 'method': 'magic'}, 'method'),
])
def test_bad_input_is_rejected(kwargs, match):
    args = {'f_min': 0.0, 'f_max': 50.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        distribute_tensions(**args)


def test_vectorised_interval_flags_rank_deficient_jacobians():
    q = np.array([[0.0, 0.0, 0.0, 0.0, np.pi / 2], [0.1, 0.0, 0.0, 0.0, np.pi / 2]])
    j = jacobian(q, PARAMS)
    j[1, :, 4] = j[1, :, 3]
    batch = feasible_tension_interval(j, gravity_vector(q, PARAMS), PARAMS.f_min, PARAMS.f_max)
    assert list(batch.full_rank) == [True, False]
    assert list(batch.feasible) == [True, False]
    assert np.all(np.isfinite(batch.tensions))


def test_single_call_path_matches_the_vectorised_path_including_infeasible_wrenches():
    """The compiled single call and the SVD-based batch agree pose by pose."""
    rng = np.random.default_rng(23)
    q = random_poses(rng, 120)
    qdd = rng.normal(0.0, 6.0, (120, 5))          # many wrenches beyond the bounds
    j = jacobian(q, PARAMS)
    # Reordered cables: the first null-vector pivot is often poorly conditioned,
    # so the single call re-pivots (its second LU solve).
    order = rng.permutation(8)
    j[::2] = j[::2][:, order]
    w = platform_wrench(q, np.zeros((120, 5)), qdd, PARAMS)
    batch = feasible_tension_interval(j, w, PARAMS.f_min, PARAMS.f_max)
    for k in range(120):
        sol = distribute_tensions(j[k], w[k], PARAMS.f_min, PARAMS.f_max)
        assert bool(batch.feasible[k]) == sol.feasible
        np.testing.assert_allclose(sol.nullspace, batch.nullspace[k], atol=1e-12)
        np.testing.assert_allclose(sol.interval, [batch.lower[k], batch.upper[k]],
                                   rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(-j[k].T @ sol.tensions, w[k], atol=1e-9)
        assert sol.residual == pytest.approx(np.abs(-j[k].T @ sol.tensions - w[k]).max(),
                                             abs=1e-12)
        if sol.feasible:
            np.testing.assert_allclose(sol.tensions, batch.tensions[k], atol=1e-8)
        else:
            index, bound = sol.violated
            assert bound in ('f_min', 'f_max') and sol.margin < 0.0
            slack = (sol.tensions[index] - PARAMS.f_min[index] if bound == 'f_min'
                     else PARAMS.f_max[index] - sol.tensions[index])
            assert slack == pytest.approx(sol.margin, abs=1e-12)
    assert batch.feasible.any() and not batch.feasible.all()


def test_bound_errors_name_the_cable_and_the_values():
    f_min = np.zeros(8)
    f_max = np.full(8, 50.0)
    f_min[5] = 60.0
    with pytest.raises(ValueError, match=r'f_min\[5\] = 60 must not exceed f_max\[5\] = 50'):
        distribute_tensions(np.ones((8, 7)), np.zeros(7), f_min, f_max)
    with pytest.raises(ValueError, match='wrench contains NaN'):
        distribute_tensions(np.ones((8, 7)), np.full(7, np.nan), 0.0, 50.0)


def test_batch_equals_single_calls_including_rank_deficient_poses():
    q = np.array([[0.0, 0.0, 0.0, 0.0, np.pi / 2], [0.1, 0.0, 0.0, 0.0, np.pi / 2],
                  [-0.2, 0.15, 0.1, 0.2, 1.2]])
    j = jacobian(q, PARAMS)
    j[1, :, 4] = j[1, :, 3]               # rank 6: the general (LP) method
    w = gravity_vector(q, PARAMS)
    tensions, feasible, margin = distribute_tensions_batch(j, w, PARAMS.f_min, PARAMS.f_max)
    assert tensions.shape == (3, 8) and feasible.shape == margin.shape == (3,)
    for k in range(3):
        single = distribute_tensions(j[k], w[k], PARAMS.f_min, PARAMS.f_max)
        assert feasible[k] == single.feasible
        if k == 1:                        # the LP path, taken one by one
            np.testing.assert_array_equal(tensions[k], single.tensions)
            assert margin[k] == single.margin
        else:                             # the same max-margin tension, two routes
            np.testing.assert_allclose(tensions[k], single.tensions, atol=1e-9)
            np.testing.assert_allclose(margin[k], single.margin, atol=1e-9)
    for k in (0, 2):
        np.testing.assert_allclose(-j[k].T @ tensions[k], w[k], atol=1e-9)


def test_compiled_kernel_equals_its_python_source():
    """The numba kernel and the same code run by the interpreter give the same numbers."""
    rng = np.random.default_rng(31)
    q = random_poses(rng, 30)
    j = jacobian(q, PARAMS)
    w = platform_wrench(q, np.zeros((30, 5)), rng.normal(0.0, 4.0, (30, 5)), PARAMS)
    f_ref = np.full(8, 20.0)
    for k in range(30):
        for use_ref in (False, True):
            outputs = []
            for function in (nullspace_tensions, nullspace_tensions.py_func):
                tensions, null = np.empty(8), np.empty(8)
                status = function(j[k], w[k], PARAMS.f_min, PARAMS.f_max, f_ref, use_ref,
                                  tensions, null)
                outputs.append((tuple(status), tensions, null))
            (status, tensions, null), (status_py, tensions_py, null_py) = outputs
            assert status[:4] == pytest.approx(status_py[:4], rel=1e-13, abs=1e-12)
            assert status[4:7] == status_py[4:7]
            np.testing.assert_allclose(tensions, tensions_py, rtol=1e-13, atol=1e-12)
            np.testing.assert_allclose(null, null_py, rtol=1e-13, atol=1e-15)


def test_kernel_lu_solve_matches_numpy():
    """The pivoted elimination of the kernel against numpy.linalg.solve, cable k set aside."""
    rng = np.random.default_rng(32)
    for _ in range(20):
        jac = rng.normal(size=(8, 7))
        wrench = rng.normal(size=7)
        k = int(rng.integers(8))
        a, rhs = np.empty((7, 7)), np.empty((7, 2))
        assert _solve_rest(jac, wrench, k, a, rhs)
        rest = np.delete(jac, k, axis=0).T
        expected = np.linalg.solve(rest, np.column_stack([jac[k], wrench]))
        np.testing.assert_allclose(rhs, expected, rtol=1e-10, atol=1e-12)
    assert not _solve_rest(np.zeros((8, 7)), np.zeros(7), 7, a, rhs)


def test_non_finite_reference_and_bounds_are_named():
    j = jacobian(np.array([0.0, 0.0, 0.0, 0.0, np.pi / 2]), PARAMS)
    w = np.zeros(7)
    with pytest.raises(ValueError, match='f_ref contains NaN'):
        distribute_tensions(j, w, PARAMS.f_min, PARAMS.f_max, f_ref=np.full(8, np.nan))
    with pytest.raises(ValueError, match='f_max'):
        distribute_tensions(j, w, PARAMS.f_min, np.inf)
    with pytest.raises(ValueError, match='f_min must be a number'):
        distribute_tensions(j, w, 'low', PARAMS.f_max)
