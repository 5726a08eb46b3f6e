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
"""Tests of the platform dynamics (Eq. 34-58) against an independent Newton-Euler model."""

from cdpr_kinematics.dynamics import (
    coriolis_vector, dynamics_terms, gravity_vector, mass_matrix, platform_wrench)
from cdpr_kinematics.geometry import (
    end_effector_angle, generalized_coordinates, rotation_z, subplatform_angles)
from cdpr_kinematics.params import RobotParams
import numpy as np
import pytest

TABLE_1 = RobotParams()
# Off-axis centres of mass and full inertia matrices (the general case).
OFF_AXIS = TABLE_1.replace(
    c_p1=[0.01, -0.02, -0.07], c_p2=[-0.015, 0.005, -0.08], c_ee=[0.005, 0.003, -0.1],
    I_c1=[[1.2e-4, 2e-5, 3e-5], [2e-5, 2.5e-4, -1e-5], [3e-5, -1e-5, 4.4e-4]],
    I_c2=[0.5e-4, 0.9e-4, 1.5e-4, 1e-5, -2e-5, 1.5e-5],
    I_ce=[0.1e-4, 0.1e-4, 0.2e-4, 1e-6, 2e-6, -3e-6],
    g=[0.3, -0.2, -9.81])


def random_state(rng):
    q = np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.2),
                  rng.uniform(-0.6, 0.6), rng.uniform(0.5, 2.6)])
    return q, rng.normal(0.0, 1.0, 5), rng.normal(0.0, 3.0, 5)


def bodies(params):
    """(mass, com, inertia, angle function) per body, straight from Eq. (4)-(6)."""
    return (
        (params.m_p1, params.c_p1, params.I_c1, lambda q: subplatform_angles(q[3], q[4])[0]),
        (params.m_p2, params.c_p2, params.I_c2, lambda q: subplatform_angles(q[3], q[4])[1]),
        (params.m_ee, params.c_ee, params.I_ce, lambda q: end_effector_angle(q[3], q[4], params)),
    )


def com(q, c, angle):
    return q[:3] + rotation_z(angle(q)) @ c


def newton_euler_wrench(q0, qd, qdd, params, h=1e-4):
    """Generalized force from per-body Newton-Euler equations and partial velocities."""
    def q(t):
        return q0 + qd * t + 0.5 * qdd * t * t
    z = np.array([0.0, 0.0, 1.0])
    wrench = np.zeros(7)
    for mass, c, inertia, angle in bodies(params):
        r = [com(q(t), c, angle) for t in (-h, 0.0, h)]
        acc = (r[2] - 2 * r[1] + r[0]) / h ** 2
        a = [float(angle(q(t))) for t in (-h, 0.0, h)]
        omega = (a[2] - a[0]) / (2 * h) * z
        alpha = (a[2] - 2 * a[1] + a[0]) / h ** 2 * z
        rot = rotation_z(a[1])
        world_inertia = rot @ inertia @ rot.T
        force = mass * (acc - params.g)                  # Newton
        moment = world_inertia @ alpha + np.cross(omega, world_inertia @ omega)   # Euler
        # Partial velocities of the COM and of the body rotation.
        for k in range(3):
            wrench[k] += force[k]
        for k, e in ((3, np.eye(3)[0]), (4, np.eye(3)[1])):
            wrench[k] += force @ np.cross(e, r[1] - q0[:3]) + moment @ e
        for k, coord in ((5, 3), (6, 4)):
            step = np.zeros(5)
            step[coord] = 1e-6
            v = (com(q0 + step, c, angle) - com(q0 - step, c, angle)) / 2e-6
            w = (float(angle(q0 + step)) - float(angle(q0 - step))) / 2e-6 * z
            wrench[k] += force @ v + moment @ w
    return wrench


@pytest.mark.parametrize('params', [TABLE_1, OFF_AXIS])
def test_wrench_matches_newton_euler(params):
    rng = np.random.default_rng(12)
    for _ in range(10):
        q, qd, qdd = random_state(rng)
        expected = newton_euler_wrench(q, qd, qdd, params)
        np.testing.assert_allclose(platform_wrench(q, qd, qdd, params), expected,
                                   rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize('params', [TABLE_1, OFF_AXIS])
def test_mass_matrix_is_symmetric_positive_definite(params):
    rng = np.random.default_rng(13)
    q = np.array([random_state(rng)[0] for _ in range(100)])
    m = mass_matrix(q, params)
    np.testing.assert_allclose(m, np.swapaxes(m, -1, -2), atol=1e-18)
    assert np.all(np.linalg.eigvalsh(m)[:, 0] > 0.0)
    np.testing.assert_allclose(m[:, 0, 0], params.total_mass)


def kinetic_energy_of_bodies(q0, qd, params, h=1e-6):
    """Sum of 1/2 m v^2 + 1/2 w.I w from finite-difference body velocities."""
    energy = 0.0
    for mass, c, inertia, angle in bodies(params):
        v = (com(q0 + h * qd, c, angle) - com(q0 - h * qd, c, angle)) / (2 * h)
        w = (float(angle(q0 + h * qd)) - float(angle(q0 - h * qd))) / (2 * h)
        rot = rotation_z(angle(q0))
        energy += 0.5 * mass * v @ v + 0.5 * w * w * (rot @ inertia @ rot.T)[2, 2]
    return energy


def test_kinetic_energy_rate_equals_power_of_generalised_forces():
    rng = np.random.default_rng(14)
    amp, freq, phase = rng.normal(0, 0.2, 5), rng.uniform(0.5, 2.0, 5), rng.uniform(0, 6, 5)
    centre = np.array([0.0, 0.0, 0.0, 0.0, 1.5])

    def motion(t):
        q = centre + amp * np.sin(freq * t + phase)
        qd = amp * freq * np.cos(freq * t + phase)
        qdd = -amp * freq ** 2 * np.sin(freq * t + phase)
        return q, qd, qdd

    def energy(t):
        q, qd, _ = motion(t)
        xd = generalized_coordinates(qd)
        return 0.5 * xd @ mass_matrix(q, OFF_AXIS) @ xd

    h = 1e-5
    for t in np.linspace(0.0, 3.0, 7):
        q, qd, qdd = motion(t)
        xd = generalized_coordinates(qd)
        power = xd @ (platform_wrench(q, qd, qdd, OFF_AXIS) - gravity_vector(q, OFF_AXIS))
        rate = (energy(t + h) - energy(t - h)) / (2 * h)
        assert power == pytest.approx(rate, rel=1e-6, abs=1e-9)
        assert energy(t) == pytest.approx(kinetic_energy_of_bodies(q, qd, OFF_AXIS), rel=1e-7)


def test_gravity_is_the_gradient_of_the_potential():
    rng = np.random.default_rng(15)
    q = random_state(rng)[0]

    def potential(q):
        return -sum(mass * OFF_AXIS.g @ com(q, c, angle) for mass, c, _, angle in
                    bodies(OFF_AXIS))

    g = gravity_vector(q, OFF_AXIS)
    for k, coord in ((0, 0), (1, 1), (2, 2), (5, 3), (6, 4)):
        step = np.zeros(5)
        step[coord] = 1e-6
        assert g[k] == pytest.approx((potential(q + step) - potential(q - step)) / 2e-6,
                                     rel=1e-6, abs=1e-9)
    assert gravity_vector(q, TABLE_1)[2] == pytest.approx(TABLE_1.total_mass * 9.81)


def test_table_1_has_no_velocity_products():
    """Centres of mass on the z axis, diagonal inertias: c = 0 (paper, Section 5)."""
    rng = np.random.default_rng(16)
    q, qd, _ = random_state(rng)
    np.testing.assert_allclose(coriolis_vector(q, qd, TABLE_1), 0.0, atol=1e-15)
    assert np.abs(coriolis_vector(q, qd, OFF_AXIS)).max() > 1e-4


def test_single_and_batched_paths_agree():
    rng = np.random.default_rng(17)
    states = [random_state(rng) for _ in range(6)]
    q = np.array([s[0] for s in states])
    qd = np.array([s[1] for s in states])
    m, c, g = dynamics_terms(q, qd, OFF_AXIS)
    for k in range(6):
        m1, c1, g1 = dynamics_terms(q[k], qd[k], OFF_AXIS)
        np.testing.assert_allclose(m1, m[k], atol=1e-15)
        np.testing.assert_allclose(c1, c[k], atol=1e-15)
        np.testing.assert_allclose(g1, g[k], atol=1e-13)
        np.testing.assert_allclose(mass_matrix(q[k], OFF_AXIS), m[k], atol=1e-15)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError):
        mass_matrix(np.zeros(4), TABLE_1)
    with pytest.raises(ValueError):
        platform_wrench(np.zeros(5), np.zeros(5), np.full(5, np.nan), TABLE_1)
