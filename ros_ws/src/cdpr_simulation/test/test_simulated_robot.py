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
"""Tests of the simulated robot: energy, static equilibrium, slack cables, encoders, kernels."""

import json
import math
import pathlib
import subprocess
import sys

from cdpr_kinematics import dynamics, inverse_kinematics, tension_distribution
# The function, not the module: the package re-exports `jacobian` under the module's name.
from cdpr_kinematics.jacobian import jacobian as model_jacobian
from cdpr_kinematics.params import default_robot_params
from cdpr_simulation import plant_kernel
from cdpr_simulation.simulated_robot import (_cable_forces, _integrate, PlantStateError,
                                             SimulatedRobot)
from cdpr_simulation.simulation_config import (apply_mismatch, load_simulation_config,
                                               MismatchPreset, PlantConfig, SimulationConfigError)
import numpy as np
import pytest

POSE_COLUMNS = [0, 1, 2, 5, 6]


def _conservative_setup(pose):
    """Plant with friction and damping off, fine substeps, M refreshed every step."""
    params = default_robot_params().replace(K_c=np.zeros(8), K_v=np.zeros(8))
    config = PlantConfig(cable_damping_time=0.0, max_substep=2e-5, rigid_body_period=0.0,
                         imu_noise_std=0.0)
    return SimulatedRobot(params, config, initial_pose=pose)


def _total_energy(robot, torque):
    # Constant motor torques are conservative: their potential is -tau . theta_m.
    return (robot.kinetic_energy() + robot.gravity_potential_energy()
            + robot.elastic_energy() - float(np.dot(torque, robot.true_motor_angles)))


def test_energy_is_conserved_without_friction_and_damping():
    rng = np.random.default_rng(3)
    robot = _conservative_setup([0.1, -0.05, 0.05, 0.1, 1.4])
    torque = robot.holding_torques
    robot.set_state(pose_rates=rng.uniform(-0.01, 0.01, 5),
                    motor_velocities=rng.uniform(-0.2, 0.2, 8))
    energy0 = _total_energy(robot, torque)
    drift, forms = [], []
    for _ in range(200):
        robot.step(torque, 1e-3)
        assert np.all(robot.actuated_tensions > 0.0)      # stays taut: no switching
        drift.append(_total_energy(robot, torque) - energy0)
        forms.append((robot.kinetic_energy(), robot.gravity_potential_energy(),
                      robot.elastic_energy()))
    # Energy moved between its forms (the platform swings: gravity potential
    # changes by far more than the initial kinetic energy) ...
    exchanged = float(np.sum(np.ptp(np.array(forms), axis=0)))
    assert exchanged > 10.0 * forms[0][0]
    # ... while the total stays put: symplectic Euler has a bounded error, no drift.
    assert np.max(np.abs(drift)) < 1e-3 * exchanged


def test_friction_and_damping_only_dissipate():
    rng = np.random.default_rng(4)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(rigid_body_period=0.0, max_substep=5e-5),
                           initial_pose=[-0.2, 0.1, 0.0, -0.1, 1.7])
    torque = robot.holding_torques
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5),
                    motor_velocities=rng.uniform(-1.0, 1.0, 8))
    energies = [_total_energy(robot, torque)]
    for _ in range(100):
        robot.step(torque, 1e-3)
        energies.append(_total_energy(robot, torque))
    energies = np.array(energies)
    scale = energies[0] - energies[-1]
    assert scale > 0.0
    # Non-increasing up to the integrator's small oscillating error.
    assert np.all(np.diff(energies) < 0.02 * scale)


def test_gravity_potential_gradient_is_the_gravity_vector():
    params = default_robot_params().replace(c_p1=np.array([0.004, -0.002, -0.075]),
                                            c_ee=np.array([0.003, 0.001, -0.1]))
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.05, 0.0, 0.0, 0.2, 1.5])
    q = np.array([0.05, 0.02, -0.01, 0.2, 1.5])
    gradient = np.empty(5)
    for k in range(5):
        step = np.zeros(5)
        step[k] = 1e-6
        robot.set_state(pose=q + step)
        up = robot.gravity_potential_energy()
        robot.set_state(pose=q - step)
        down = robot.gravity_potential_energy()
        gradient[k] = (up - down) / 2e-6
    expected = np.asarray(dynamics.gravity_vector(q, params))[POSE_COLUMNS]   # Eq. (58)
    np.testing.assert_allclose(gradient, expected, atol=1e-6)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_static_equilibrium_matches_the_tension_distribution(seed):
    rng = np.random.default_rng(seed)
    params = default_robot_params()
    pose = np.array([*rng.uniform(-0.25, 0.25, 2), rng.uniform(-0.1, 0.15),
                     rng.uniform(-0.2, 0.2), rng.uniform(1.2, 1.9)])
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=pose)
    jac = model_jacobian(pose, params)
    gravity = dynamics.gravity_vector(pose, params)
    expected = tension_distribution.distribute_tensions(
        jac, gravity, params.f_min, params.f_max).tensions
    np.testing.assert_allclose(robot.actuated_tensions, expected, atol=1e-9)
    for _ in range(200):
        robot.step(robot.holding_torques, 1e-3)
    np.testing.assert_allclose(robot.true_pose, pose, atol=1e-9)
    np.testing.assert_allclose(robot.true_pose_rates, 0.0, atol=1e-9)
    # Independent check with the model library: -J^T f_c = G (Eq. 55 at rest,
    # physical sign), all 7 rows, including the moments about x and y.
    np.testing.assert_allclose(-jac.T @ robot.actuated_tensions, gravity, atol=1e-8)
    physical = robot.tensions.reshape(4, 3)
    np.testing.assert_allclose(physical[:, 0] + physical[:, 1], robot.actuated_tensions[:4])
    np.testing.assert_allclose(physical[:, 2], robot.actuated_tensions[4:])


def test_plant_geometry_matches_the_model_library():
    rng = np.random.default_rng(5)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig())
    for _ in range(5):
        q = np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.1, 0.2),
                      rng.uniform(-0.5, 0.5), rng.uniform(1.0, 2.1)])
        np.testing.assert_allclose(robot._geometry.vectors(q)[0],
                                   inverse_kinematics.cable_lengths(q, params), atol=1e-12)
        np.testing.assert_allclose(robot._geometry.jacobian(q), model_jacobian(q, params),
                                   atol=1e-12)


def test_slack_cable_carries_no_force():
    params = default_robot_params()
    pose = [0.05, 0.05, 0.05, 0.0, 1.57]
    runs = []
    for slack in (0.005, 0.05):
        robot = SimulatedRobot(params, PlantConfig(), initial_pose=pose)
        angles = robot.true_motor_angles.copy()
        angles[4] += slack / params.r_w[4]          # pay cable_13 out
        velocities = np.zeros(8)
        velocities[4] = 0.5                           # and keep paying out: damping must not push
        robot.set_state(motor_angles=angles, motor_velocities=velocities)
        assert robot.actuated_tensions[4] == 0.0
        assert robot.tensions[2] == 0.0
        torque = robot.holding_torques
        torque[4] = 0.0
        poses = []
        for _ in range(20):
            robot.step(torque, 1e-3)
            assert robot.tensions[2] == 0.0
            poses.append(robot.true_pose)
        runs.append(np.array(poses))
    # How slack the cable is does not matter while it is slack.
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-12)
    # ... but losing it does: the platform moves off the equilibrium.
    assert np.max(np.abs(runs[0][-1] - pose)) > 1e-6


def test_encoders_are_quantised():
    params = default_robot_params()
    config = PlantConfig(encoder_counts_per_revolution=4096)
    home = inverse_kinematics.cable_lengths([0.0, 0.0, 0.0, 0.0, 1.5], params)
    robot = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.0, 1.5],
                           home_lengths=home)
    resolution = 2.0 * math.pi / 4096
    rng = np.random.default_rng(6)
    for _ in range(20):
        robot.step(robot.holding_torques + rng.normal(0.0, 0.02, 8), 1e-3)
        counts = robot.motor_angles / resolution
        np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
        quantisation = robot.motor_angles - robot.true_motor_angles
        assert np.all(np.abs(quantisation) <= 0.5 * resolution + 1e-12)
        np.testing.assert_allclose(robot.cable_lengths, params.r_w * robot.motor_angles)
    # Homing: at the start the encoders read the given lengths (to one count).
    fresh = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.0, 1.5],
                           home_lengths=home)
    assert np.all(np.abs(fresh.cable_lengths - home) <= params.r_w * 0.5 * resolution)


def test_motor_sticks_below_coulomb_friction_and_slips_above():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    start = robot.true_motor_angles.copy()
    torque = robot.holding_torques + 0.5 * params.K_c        # below the breakaway torque
    for _ in range(50):
        robot.step(torque, 1e-3)
    np.testing.assert_allclose(robot.true_motor_angles, start, atol=1e-6)
    torque = robot.holding_torques + 3.0 * params.K_c         # above it: pays cable out
    for _ in range(50):
        robot.step(torque, 1e-3)
    assert np.all(robot.true_motor_angles > start + 1e-4)


def test_imu_yaw_follows_eq6_of_the_true_pose():
    params = default_robot_params()
    config = PlantConfig(imu_noise_std=0.0, imu_bias=0.01)
    robot = SimulatedRobot(params, config, initial_pose=[0.0, 0.0, 0.0, 0.1, 1.3])
    phi = 0.1 + (params.eta - 0.5) * 1.3 + (params.phi0 - params.theta10) \
        - params.eta * (params.theta20 - params.theta10)                # Eq. (6)
    expected = math.atan2(math.sin(phi + 0.01), math.cos(phi + 0.01))
    assert robot.imu_yaw == pytest.approx(expected, abs=1e-12)
    assert robot.imu_yaw == robot.imu_yaw        # one sample per state


def test_bad_inputs_are_rejected():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig())
    with pytest.raises(PlantStateError, match='motor_torques'):
        robot.step(np.full(8, np.nan), 1e-3)
    with pytest.raises(PlantStateError, match='shape'):
        robot.step(np.zeros(7), 1e-3)
    with pytest.raises(PlantStateError, match='dt'):
        robot.step(np.zeros(8), 0.0)
    with pytest.raises(PlantStateError, match='dt'):
        robot.step(np.zeros(8), float('inf'))
    with pytest.raises(PlantStateError, match='initial_pose'):
        SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, np.nan, 0.0, 1.5])
    with pytest.raises(PlantStateError, match='static'):
        SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.35, 0.0, 1.5])
    with pytest.raises(PlantStateError, match='PlantConfig'):
        SimulatedRobot(params, {'cable_axial_stiffness': 1.0})
    with pytest.raises(SimulationConfigError, match='cable_axial_stiffness'):
        PlantConfig(cable_axial_stiffness=-1.0)
    with pytest.raises(SimulationConfigError, match='encoder'):
        PlantConfig(encoder_counts_per_revolution=0)


def test_unpowered_platform_falls_and_the_plant_stops_at_the_base():
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    with pytest.raises(PlantStateError, match='left the base'):
        for _ in range(5000):
            robot.step(np.zeros(8), 1e-3)                  # no torque: cables unwind


def test_brakes_lock_the_motors_and_the_platform_settles_on_the_cables():
    rng = np.random.default_rng(11)
    params = default_robot_params()
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    for _ in range(20):                                    # moving motors, then brake
        robot.step(robot.holding_torques + rng.normal(0.0, 0.05, 8), 1e-3)
    assert not robot.braked
    locked = robot.true_motor_angles
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5))
    energies = []
    for k in range(600):
        torque = None if k % 2 else np.zeros(8)            # the brake holds either way
        robot.hold_step(1e-3, torque)
        assert robot.braked
        np.testing.assert_array_equal(robot.true_motor_angles, locked)
        np.testing.assert_array_equal(robot.motor_velocities, np.zeros(8))
        energies.append(robot.kinetic_energy() + robot.gravity_potential_energy()
                        + robot.elastic_energy())
    # Motors locked: no work enters, cable damping dissipates (up to the bounded energy
    # error of the integrator); the platform comes to rest.
    dissipated = energies[0] - energies[-1]
    assert dissipated > 0.0
    assert max(energies) - energies[0] < 0.05 * dissipated
    assert robot.kinetic_energy() < 0.01 * dissipated
    assert robot.actuated_tensions.min() > 0.0                       # hanging, taut
    # Released by a torque step; bad steps raise like step().
    robot.step(robot.holding_torques, 1e-3)
    assert not robot.braked
    with pytest.raises(PlantStateError, match='dt'):
        robot.hold_step(0.0)
    with pytest.raises(PlantStateError, match='shape'):
        robot.hold_step(1e-3, np.zeros(7))


def test_mismatch_preset_perturbs_by_the_stated_amounts():
    params = default_robot_params()
    config = load_simulation_config()
    preset = config.preset('default')
    plant, plant_config = apply_mismatch(params, config.plant, preset, seed=7)
    for name in ('m_p1', 'm_p2', 'm_ee'):
        assert abs(getattr(plant, name) / getattr(params, name) - 1.0) == pytest.approx(
            preset.mass_error)
    ratio = np.asarray(plant.K_c) / np.asarray(params.K_c)
    np.testing.assert_allclose(np.abs(ratio - 1.0), preset.friction_error)
    offsets = np.linalg.norm(plant_config.base_attachment_offsets, axis=-1)
    np.testing.assert_allclose(offsets, preset.attachment_error)
    assert plant_config.cable_axial_stiffness == preset.cable_axial_stiffness
    none, none_config = apply_mismatch(params, config.plant, config.preset('none'), seed=7)
    assert none.m_p1 == params.m_p1
    np.testing.assert_array_equal(none_config.platform_attachment_offsets, 0.0)
    # The perturbed plant still starts in static equilibrium.
    robot = SimulatedRobot(plant, plant_config, initial_pose=[0.3, 0.0, 0.1, 0.0, 1.57])
    pose = robot.true_pose
    for _ in range(100):
        robot.step(robot.holding_torques, 1e-3)
    np.testing.assert_allclose(robot.true_pose, pose, atol=1e-9)
    with pytest.raises(SimulationConfigError, match='unknown mismatch preset'):
        config.preset('huge')
    with pytest.raises(SimulationConfigError, match='mass_error'):
        MismatchPreset(name='bad', mass_error=2.0)


def test_a_partial_configuration_file_overrides_the_shipped_one(tmp_path):
    path = tmp_path / 'sim.yaml'
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      imu_bias: 0.02\n'
                    '    mismatch:\n      stiff:\n        cable_axial_stiffness: 1.0e+6\n')
    config = load_simulation_config(path)
    shipped = load_simulation_config()
    assert config.plant.imu_bias == 0.02
    assert config.plant.cable_axial_stiffness == shipped.plant.cable_axial_stiffness
    assert set(config.presets) == set(shipped.presets) | {'stiff'}
    assert config.preset('stiff').mass_error == 0.0
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      imu_bais: 0.02\n')
    with pytest.raises(SimulationConfigError, match='unknown plant parameter.*imu_bais'):
        load_simulation_config(path)
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      max_substep: 1\n')
    with pytest.raises(SimulationConfigError, match='max_substep = 1 is an integer'):
        load_simulation_config(path)
    path.write_text('just text')
    with pytest.raises(SimulationConfigError, match='node entry'):
        load_simulation_config(path)
    path.write_text('/**:\n  ros__parameters:\n    plant:\n      max_substep: 0.5\n')
    with pytest.raises(SimulationConfigError, match=r'max_substep must be finite and in \(0'):
        load_simulation_config(path)


# ------------------------------------------- compiled kernels vs the Python reference


def _state(robot):
    """(q, q_dot, theta_m, theta_m_dot) of the plant as lists (the reference's input)."""
    return (robot.true_pose.tolist(), robot.true_pose_rates.tolist(),
            robot.true_motor_angles.tolist(), robot.motor_velocities.tolist())


def _reference_drives(robot, h):
    """Drive rows of substep h (Eq. 59) as the plain-float integrator takes them."""
    return tuple((row[8], h / row[10], h * row[11] / row[10],
                  1.0 / (1.0 + h * row[12] / row[10])) for row in robot._rows)


def _reference_tensions(robot, state):
    """Actuated tensions f_c (list of 8) at ``state`` by the plain-float reference."""
    q, qd, theta_m, theta_md = state
    k = robot._stiffness(theta_m)
    force = [0.0] * 8
    _cable_forces(robot._cables, k, [robot._beta * v for v in k], q, qd, theta_m, theta_md,
                  force)
    return force


def _reference_step(robot, tau, dt, state):
    """
    One plant step from ``state`` by the plain-float reference (:func:`_integrate`).

    Uses the rigid-body terms that the plant's step used (``robot._rigid`` after
    the step: refreshed, if at all, before the substeps).
    """
    n = max(1, int(math.ceil(dt / robot.substep - 1e-9)))
    h = dt / n
    q, qd, theta_m, theta_md = state
    k = robot._stiffness(theta_m)
    inv_mass, bias = robot._rigid
    rigid = (tuple(tuple(row) for row in inv_mass.tolist()), tuple(bias.tolist()))
    return _integrate(robot._cables, _reference_drives(robot, h), rigid, k,
                      [robot._beta * v for v in k], [float(t) for t in tau], n, h, q, qd,
                      theta_m, theta_md)


def _assert_rounding(actual, expected):
    """Equal to rounding: rtol 1e-12, and 1e-12 of the largest component absolute."""
    expected = np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(actual, expected, rtol=1e-12, atol=1e-12 * scale)


class _Branches:
    """Counts of the set-valued branches met along the checked steps."""

    def __init__(self):
        self.slack = self.stick = self.slip = 0

    def count(self, robot, forces, braked=False):
        self.slack += sum(1 for f in forces if f == 0.0)
        if not braked:
            rates = robot.motor_velocities
            self.stick += int(np.sum(rates == 0.0))
            self.slip += int(np.sum(rates != 0.0))


def _checked_step(robot, tau, dt, branches):
    """robot.step(tau, dt), compared with the reference in every output."""
    before = _state(robot)
    robot.step(tau, dt)
    q, qd, qdd, theta_m, theta_md = _reference_step(robot, tau, dt, before)
    _assert_rounding(robot.true_pose, q)
    _assert_rounding(robot.true_pose_rates, qd)
    _assert_rounding(robot.true_pose_accelerations, qdd)
    _assert_rounding(robot.true_motor_angles, theta_m)
    _assert_rounding(robot.motor_velocities, theta_md)
    _assert_rounding(robot.cable_velocities, robot.params.r_w * np.array(theta_md))
    forces = _reference_tensions(robot, _state(robot))
    _assert_rounding(robot.actuated_tensions, forces)
    _assert_rounding(robot.tensions.reshape(4, 3)[:, 2], forces[4:])
    branches.count(robot, forces)


def _checked_hold_step(robot, dt, tau, branches):
    """robot.hold_step(dt, tau), compared with the reference; tau None: the brake load."""
    locked = robot._brake_angles if robot.braked else robot._theta_m
    locked = locked.tolist()
    q, qd = robot.true_pose.tolist(), robot.true_pose_rates.tolist()
    before = (q, qd, locked, [0.0] * 8)                  # the brakes stop the motors
    if tau is None:
        tau_ref = [-r * f for r, f in zip(robot.params.r_w, _reference_tensions(robot, before))]
    else:
        tau_ref = list(tau)
    robot.hold_step(dt, tau)
    q, qd, qdd, _, _ = _reference_step(robot, tau_ref, dt, before)
    _assert_rounding(robot.true_pose, q)
    _assert_rounding(robot.true_pose_rates, qd)
    _assert_rounding(robot.true_pose_accelerations, qdd)
    assert robot.true_motor_angles.tolist() == locked
    assert robot.motor_velocities.tolist() == [0.0] * 8
    forces = _reference_tensions(robot, _state(robot))
    _assert_rounding(robot.actuated_tensions, forces)
    branches.count(robot, forces, braked=True)


def test_compiled_substeps_agree_with_the_python_reference():
    rng = np.random.default_rng(21)
    params = default_robot_params()
    branches = _Branches()
    coulomb = np.asarray(params.K_c, dtype=float)
    assert np.all(coulomb > 0.0)

    # Around the centre: torques swinging across the breakaway torque, so that
    # the motors alternate between sticking and slipping.
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    phase = rng.uniform(0.0, 2.0 * math.pi, 8)
    for i in range(150):
        _checked_step(robot, robot.holding_torques + 2.0 * coulomb * np.sin(0.1 * i + phase),
                      1e-3, branches)

    # A mismatched plant off-centre, moving, with steps of several lengths (n = 1 to 4).
    config = load_simulation_config()
    plant, plant_config = apply_mismatch(params, config.plant, config.preset('default'), seed=3)
    robot = SimulatedRobot(plant, plant_config, initial_pose=[0.3, 0.0, 0.1, 0.0, 1.5708])
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5),
                    motor_velocities=rng.uniform(-0.5, 0.5, 8))
    for i in range(120):
        dt = (1e-3, 2e-3, 5e-4, 1.5e-3)[i % 4]
        _checked_step(robot, robot.holding_torques + rng.normal(0.0, 0.1, 8), dt, branches)

    # A slack cable (paid out, and paying out further) while the others hold.
    pose = [0.05, 0.05, 0.05, 0.1, 1.45]
    robot = SimulatedRobot(params, PlantConfig(), initial_pose=pose)
    angles = robot.true_motor_angles
    angles[4] += 0.004 / params.r_w[4]
    velocities = np.zeros(8)
    velocities[4] = 0.5
    robot.set_state(motor_angles=angles, motor_velocities=velocities)
    torque = robot.holding_torques
    torque[4] = 0.0
    for _ in range(100):
        _checked_step(robot, torque, 1e-3, branches)

    # Then the brakes, from a swinging platform: the brake load and explicit torques.
    robot.set_state(pose_rates=rng.uniform(-0.02, 0.02, 5))
    for i in range(120):
        _checked_hold_step(robot, 1e-3, None if i % 3 else robot.holding_torques, branches)
    assert robot.braked
    _checked_step(robot, robot.holding_torques, 1e-3, branches)     # released again
    assert not robot.braked

    assert branches.slack > 100
    assert branches.stick > 100
    assert branches.slip > 100


def test_compiled_kernels_agree_with_the_python_reference_directly():
    rng = np.random.default_rng(22)
    robot = SimulatedRobot(default_robot_params(), PlantConfig(),
                           initial_pose=[-0.2, 0.1, 0.0, -0.1, 1.7])
    cables = robot._cable_rows
    assert cables.shape == (8, 10) and cables.flags.c_contiguous
    np.testing.assert_array_equal(cables, np.array(robot._cables))
    inv_mass, bias = robot._rigid_body_terms()
    rigid = (tuple(tuple(row) for row in inv_mass.tolist()), tuple(bias.tolist()))
    h = 4e-4
    drives = _reference_drives(robot, h)
    np.testing.assert_array_equal(robot._step_plan(8e-4)[3], np.array(drives))
    slack = 0
    for _ in range(50):
        q = robot.true_pose + rng.normal(0.0, 2e-3, 5)
        qd = rng.normal(0.0, 0.05, 5)
        angle = robot.true_motor_angles + rng.normal(0.0, 0.02, 8)
        rate = rng.normal(0.0, 1.0, 8)
        tau = robot.holding_torques + rng.normal(0.0, 0.2, 8)
        k = robot._stiffness(angle.tolist())
        d = [robot._beta * v for v in k]
        k_out, d_out = np.empty(8), np.empty(8)
        plant_kernel.strand_laws(cables, robot._ea, robot._dead, robot._beta, angle, k_out,
                                 d_out)
        _assert_rounding(k_out, k)
        _assert_rounding(d_out, d)
        expected_force = [0.0] * 8
        expected = _cable_forces(robot._cables, k, d, q.tolist(), qd.tolist(), angle.tolist(),
                                 rate.tolist(), expected_force)
        force = np.empty(8)
        _assert_rounding(plant_kernel.cable_forces(cables, k_out, d_out, q, qd, angle, rate,
                                                   force), expected)
        _assert_rounding(force, expected_force)
        slack += expected_force.count(0.0)
        force = np.empty(8)
        plant_kernel.actuated_tensions(cables, robot._ea, robot._dead, robot._beta, q, qd,
                                       angle, rate, force)
        _assert_rounding(force, expected_force)
        reference = _integrate(robot._cables, drives, rigid, k, d, tau.tolist(), 3, h,
                               q.tolist(), qd.tolist(), angle.tolist(), rate.tolist())
        state = [q.copy(), qd.copy(), np.empty(5), angle.copy(), rate.copy()]
        plant_kernel.integrate(cables, np.array(drives), inv_mass, bias, k_out, d_out, tau, 3,
                               h, state[0], state[1], state[2], state[3], state[4],
                               np.empty(8))
        for actual, wanted in zip(state, reference):
            _assert_rounding(actual, wanted)
        out = [np.empty(5), np.empty(5), np.empty(5), np.empty(8), np.empty(8)]
        inputs = [a.copy() for a in (q, qd, angle, rate)]
        assert plant_kernel.advance(cables, np.array(drives), inv_mass, bias, robot._ea,
                                    robot._dead, robot._beta, tau, 3, h, *inputs, *out)
        for actual, wanted in zip(out, reference):
            _assert_rounding(actual, wanted)
        for unchanged, original in zip(inputs, (q, qd, angle, rate)):
            np.testing.assert_array_equal(unchanged, original)
        # In place (outputs = inputs) gives the same.
        inplace = [q.copy(), qd.copy(), np.empty(5), angle.copy(), rate.copy()]
        assert plant_kernel.advance(cables, np.array(drives), inv_mass, bias, robot._ea,
                                    robot._dead, robot._beta, tau, 3, h, inplace[0], inplace[1],
                                    inplace[3], inplace[4], *inplace)
        for actual, wanted in zip(inplace, out):
            np.testing.assert_array_equal(actual, wanted)
    assert slack > 0
    # A non-finite state is reported, not raised.
    out = [np.empty(5), np.empty(5), np.empty(5), np.empty(8), np.empty(8)]
    bad = robot.true_motor_angles
    bad[2] = np.nan
    assert not plant_kernel.advance(cables, np.array(drives), inv_mass, bias, robot._ea,
                                    robot._dead, robot._beta, robot.holding_torques, 1, h,
                                    robot.true_pose, robot.true_pose_rates, bad,
                                    robot.motor_velocities, *out)


def test_a_diverged_step_leaves_the_state_as_it_was():
    robot = SimulatedRobot(default_robot_params(), PlantConfig(),
                           initial_pose=[0.0, 0.0, 0.0, 0.0, 1.57])
    robot.step(robot.holding_torques, 1e-3)
    before = _state(robot)
    with pytest.raises(PlantStateError, match='diverged'):
        robot.step(np.tile([1e308, -1e308], 4), 1e-3)      # finite, the rates overflow
    assert _state(robot) == before
    robot.step(robot.holding_torques, 1e-3)       # and it goes on from there


SIGNATURE_SCRIPT = r"""
import json
import time
import numpy as np
from cdpr_simulation import plant_kernel
from cdpr_simulation.simulated_robot import SimulatedRobot
from cdpr_simulation.simulation_config import PlantConfig
from cdpr_kinematics.params import default_robot_params

called = ('advance', 'actuated_tensions', 'step', 'step_packed', 'encoder_lengths',
          'rigid_body_terms')
inner = ('integrate', 'cable_forces', 'strand_laws', '_sum')


def counts():
    return {name: len(getattr(plant_kernel, name).signatures) for name in called + inner}


before = counts()
start = time.perf_counter()
robot = SimulatedRobot(default_robot_params())
seconds = time.perf_counter() - start
warm = counts()
torque = robot.holding_torques
frozen = torque.copy()
frozen.setflags(write=False)
for tau in (torque, frozen, np.repeat(torque, 2)[::2], torque.tolist(), tuple(torque),
            torque.astype(np.float32), np.zeros(8, dtype=int), [0] * 8):
    robot.step(tau, 1e-3)
    robot.step(tau, np.float64(2e-3))
    robot.hold_step(5e-4, tau)
    robot.hold_step(1e-3)
    robot.actuated_tensions
    robot.tensions
robot.set_state(pose=[0.01, 0.0, 0.0, 0.0, 1.5], pose_rates=[0.0] * 5,
                motor_angles=robot.true_motor_angles.tolist(), motor_velocities=[0] * 8)
robot.step(robot.actuated_tensions, 1e-3)
other = SimulatedRobot(default_robot_params(),
                       PlantConfig(cable_damping_time=0, cable_dead_length=1, max_substep=1e-4),
                       initial_pose=(0.1, 0.0, 0.0, 0.0, 1.5))
other.step(other.holding_torques, 1e-3)
other.hold_step(1e-3)
other.tensions
after = counts()
print(json.dumps({'before': before, 'warm': warm, 'after': after, 'seconds': seconds}))
"""


def test_plant_kernels_compile_once_at_construction():
    package = pathlib.Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, '-c', SIGNATURE_SCRIPT], capture_output=True,
                          text=True, cwd=str(package), timeout=600)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    before, warm, after = result['before'], result['warm'], result['after']
    # Nothing compiles at import; the constructor compiles (or loads) the kernels the
    # plant calls, once, and nothing later adds a signature, whatever the inputs.
    assert before == dict.fromkeys(before, 0), result
    assert all(warm[name] == 1 for name in ('advance', 'actuated_tensions', 'step', 'step_packed',
                                            'encoder_lengths', 'rigid_body_terms')), result
    assert after == warm, result
    # The kernels called only from compiled code: at most one signature (zero when
    # the callers come from numba's cache).
    assert max(after.values()) == 1, result
