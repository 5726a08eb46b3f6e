# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Tests of the joint-space controller against a small local plant double.

The double is 8 independent winches, each with the inertia and viscous friction of
the robot's drives and a constant cable tension F0 (Eq. 59 with l = r_w theta_m):
I_m / r_w l_ddot = tau + r_w F0 - K_v / r_w l_dot. Coulomb friction is set to zero
in these tests (controller and double): an explicit Euler double with a smoothed
Coulomb slope K_c / (v_eps r_w) is unstable at 1 kHz (the simulated robot
integrates the set-valued friction implicitly and is used in test_closed_loop).
"""

from cdpr_control.controller import (
    ControllerEvent, ControllerInputError, ControllerState, ControllerStateError, DriveMode,
    FaultKind, JointSpaceController, TRANSITIONS)
from cdpr_control.controller_config import AntiWindup, ControllerConfig, EStopMode
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.planning.cable_trajectory import CableTrajectory
from cdpr_kinematics.planning.time_laws import quintic_in_time
import numpy as np
import pytest

PARAMS = load_robot_params().replace(K_c=np.zeros(8))
F0 = 5.0                                  # N, constant cable tension of the double
HOLD = -PARAMS.r_w * F0                   # holding torques of the double [N m]
POSE = np.array([0.0, 0.0, 0.1, 0.0, np.pi / 2])
DT = 1e-3


class WinchDouble:
    """Eight decoupled winches with a constant cable tension (test double)."""

    def __init__(self, lengths):
        self.length = np.array(lengths, dtype=float)
        self.v = np.zeros(8)

    def step(self, tau):
        m = PARAMS.I_m / PARAMS.r_w ** 2          # kg, inertia seen by the cable
        torque = np.asarray(tau) + PARAMS.r_w * F0 - PARAMS.K_v / PARAMS.r_w * self.v
        force = torque / PARAMS.r_w
        self.v = self.v + DT * force / m
        self.length = self.length + DT * self.v


def _trajectory(start, delta, duration=0.5):
    n = int(round(duration / DT)) + 1
    t = np.arange(n) * DT
    s, sd, sdd = quintic_in_time(t, duration)
    q = np.tile(POSE, (n, 1))
    return CableTrajectory(
        t=t, q=q, qd=np.zeros((n, 5)), qdd=np.zeros((n, 5)),
        lengths=start + s[:, None] * delta, velocities=sd[:, None] * delta,
        accelerations=sdd[:, None] * delta, tensions=np.full((n, 8), F0),
        tension_feasible=np.ones(n, bool), tension_margin=np.full(n, F0), name='ramp')


def _controller(**changes):
    config = ControllerConfig(**changes)
    return JointSpaceController(PARAMS, config, holding=lambda q: HOLD.copy())


def _engaged(**changes):
    plant = WinchDouble(np.full(8, 1.0))
    ctrl = _controller(**changes)
    ctrl.engage(POSE, plant.length)
    return ctrl, plant


def _run(ctrl, plant, steps, t0=0.0, feed=True, record=None):
    for k in range(steps):
        t = t0 + k * DT
        tau = ctrl.update(t, plant.length if feed else None, plant.v if feed else None)
        if record is not None:
            record.append((tau.copy(), ctrl.reference_lengths.copy(),
                           ctrl.reference_velocities.copy(), plant.length.copy(), ctrl.state))
        plant.step(tau)
    return t0 + steps * DT


def test_transition_table_is_consistent():
    states = set(ControllerState)
    assert all(isinstance(s, ControllerState) and isinstance(e, ControllerEvent)
               for s, e in TRANSITIONS)
    assert set(TRANSITIONS.values()) <= states
    # Every state can be reached from IDLE, and every active state can e-stop and fault.
    reached, frontier = {ControllerState.IDLE}, [ControllerState.IDLE]
    while frontier:
        state = frontier.pop()
        for (src, _), dst in TRANSITIONS.items():
            if src is state and dst not in reached:
                reached.add(dst)
                frontier.append(dst)
    assert reached == states
    for state in (ControllerState.HOLDING, ControllerState.TRACKING, ControllerState.STOPPING):
        assert TRANSITIONS[(state, ControllerEvent.ESTOP)] is ControllerState.QUICK_STOP
        assert TRANSITIONS[(state, ControllerEvent.FAULT)] is ControllerState.FAULT
    # FAULT and QUICK_STOP are left only through RESET (to IDLE) or a new e-stop.
    for state in (ControllerState.FAULT, ControllerState.QUICK_STOP):
        exits = {e for (s, e) in TRANSITIONS if s is state}
        assert exits <= {ControllerEvent.RESET, ControllerEvent.ESTOP}
    assert DriveMode.TORQUE == 0 and DriveMode.DISABLED == 3


def test_idle_outputs_zero_and_disabled_drives():
    ctrl = _controller()
    tau = ctrl.update(0.0, np.ones(8), np.zeros(8))
    assert ctrl.state is ControllerState.IDLE and not tau.any()
    assert ctrl.drive_mode is DriveMode.DISABLED


def test_holding_keeps_the_plant_still_with_the_holding_torques():
    ctrl, plant = _engaged()
    start = plant.length.copy()
    _run(ctrl, plant, 300)
    assert ctrl.state is ControllerState.HOLDING
    np.testing.assert_allclose(plant.length, start, atol=1e-9)
    np.testing.assert_allclose(ctrl.torque, HOLD, atol=1e-9)
    assert ctrl.drive_mode is DriveMode.TORQUE


def test_tracking_follows_the_trajectory_and_holds_at_its_end():
    ctrl, plant = _engaged()
    delta = np.linspace(-0.05, 0.05, 8)
    traj = _trajectory(plant.length.copy(), delta)
    ctrl.load(traj)
    record = []
    buffer = ctrl.update(0.0, plant.length, plant.v)
    plant.step(buffer)
    t = _run(ctrl, plant, len(traj) + 100, t0=DT, record=record)
    errors = [np.max(np.abs(ref - meas)) for _, ref, _, meas, _ in record]
    # Feedforward matches the double except for rounding: error far below 0.1 mm.
    assert max(errors) < 1e-4
    assert ctrl.state is ControllerState.HOLDING
    np.testing.assert_allclose(plant.length, traj.lengths[-1], atol=1e-5)
    assert [e.event for e in ctrl.events] == [
        ControllerEvent.ENGAGE, ControllerEvent.START, ControllerEvent.TRAJECTORY_DONE]
    assert ctrl.update(t, plant.length, plant.v) is buffer     # preallocated output buffer
    assert ctrl.progress == 1.0


def test_load_is_validated_and_refused_while_busy():
    ctrl, plant = _engaged()
    traj = _trajectory(plant.length.copy(), np.full(8, 0.01))
    with pytest.raises(ControllerInputError, match='CableTrajectory'):
        ctrl.load('circle')
    with pytest.raises(ControllerInputError, match='away from the hold'):
        ctrl.load(_trajectory(plant.length + 0.05, np.full(8, 0.01)))
    ctrl.load(traj)
    with pytest.raises(ControllerStateError):
        ctrl.load(traj)                            # one already queued
    _run(ctrl, plant, 10)
    with pytest.raises(ControllerStateError, match='TRACKING'):
        ctrl.load(traj)
    other = _controller(rate=500.0)
    other.engage(POSE, plant.length)
    with pytest.raises(ControllerInputError, match='rate'):
        other.load(traj)


def test_feedback_timeout_faults_and_ramps_to_holding():
    ctrl, plant = _engaged(feedback_timeout_periods=5, fault_ramp_time=0.05)
    ctrl.load(_trajectory(plant.length.copy(), np.full(8, 0.05)))
    t = _run(ctrl, plant, 200)
    assert ctrl.state is ControllerState.TRACKING
    record = []
    _run(ctrl, plant, 100, t0=t, feed=False, record=record)
    assert ctrl.state is ControllerState.FAULT
    assert ctrl.fault is FaultKind.FEEDBACK_TIMEOUT
    assert ctrl.events[-1].fault is FaultKind.FEEDBACK_TIMEOUT
    # The last measurement is used for 5 periods, then the fault.
    states = [r[4] for r in record]
    first = states.index(ControllerState.FAULT)
    assert first == 5
    torques = np.array([r[0] for r in record[first - 1:]])
    # Linear ramp from the last command to the holding torques in 50 ms, then constant.
    np.testing.assert_allclose(torques[-1], HOLD)
    assert np.all(np.abs(torques) <= ctrl.config.torque_max + 1e-12)
    steps = np.abs(np.diff(torques, axis=0)).max()
    assert steps <= np.abs(torques[0] - HOLD).max() * DT / 0.05 + 1e-9
    np.testing.assert_allclose(torques[52:], np.tile(HOLD, (len(torques) - 52, 1)))
    with pytest.raises(ControllerStateError):
        ctrl.load(_trajectory(plant.length.copy(), np.zeros(8)))
    ctrl.reset()
    ctrl.update(t + 1.0, plant.length, plant.v)
    assert ctrl.state is ControllerState.IDLE and ctrl.fault is FaultKind.NONE


def test_stale_stamp_counts_as_no_measurement():
    ctrl, plant = _engaged(feedback_timeout_periods=3)
    for k in range(10):
        ctrl.update(1.0 + k * DT, plant.length, plant.v, stamp=0.5)
    assert ctrl.fault is FaultKind.FEEDBACK_TIMEOUT


def test_tension_guard_faults_on_a_torque_that_would_slacken_a_cable():
    ctrl, plant = _engaged(tension_tolerance=1.0)
    lengths = plant.length.copy()
    lengths[3] -= 0.01       # measured 10 mm short: PID pays out, implied tension < -1 N
    ctrl.update(0.0, lengths, plant.v)
    assert ctrl.state is ControllerState.FAULT
    assert ctrl.fault is FaultKind.TENSION_LIMIT
    assert ctrl.events[-1].cable == 3
    assert 'cable 3' in ctrl.events[-1].message


@pytest.mark.parametrize('bad', [
    np.r_[np.nan, np.ones(7)], np.r_[np.inf, np.ones(7)], np.ones(1), np.ones(9), [1.0] * 7])
def test_bad_measurement_faults_without_raising(bad):
    ctrl, plant = _engaged()
    tau = ctrl.update(0.0, bad, plant.v)
    assert ctrl.fault is FaultKind.BAD_MEASUREMENT and np.all(np.isfinite(tau))
    assert ctrl.state is ControllerState.FAULT


def test_torque_and_torque_rate_limits_hold_every_cycle():
    ctrl, plant = _engaged(torque_max=0.5, torque_rate_max=50.0, tension_tolerance=1000.0)
    ctrl.load(_trajectory(plant.length.copy(), np.full(8, 0.3), duration=0.1))
    record = []
    _run(ctrl, plant, 400, record=record)
    torques = np.array([r[0] for r in record])
    assert np.all(np.abs(torques) <= 0.5 + 1e-12)
    assert np.abs(np.diff(torques, axis=0)).max() <= 50.0 * DT + 1e-12
    assert np.abs(torques).max() == pytest.approx(0.5)     # the limit was reached


@pytest.mark.parametrize('scheme', [AntiWindup.CONDITIONAL, AntiWindup.BACK_CALCULATION])
def test_integrator_does_not_wind_up_at_the_torque_limit(scheme):
    # A blocked winch (measurement frozen 20 mm short of the set point) for 1 s.
    ctrl, plant = _engaged(torque_max=0.3, ki=2000.0, anti_windup=scheme,
                           tension_tolerance=1000.0, integral_limit=100.0)
    blocked = plant.length + 0.02
    for k in range(1000):
        tau = ctrl.update(k * DT, blocked, np.zeros(8))
    np.testing.assert_allclose(tau, -0.3)
    # Without anti-windup the integral would be ki e t = 40 N m; it stays at the
    # level that saturates the output (plus the back-calculation offset ki e T_t).
    e = 0.02
    bound = abs(-0.3 - HOLD.min()) + ctrl.config.kp * e + 2000.0 * e * ctrl.config.tracking_time
    assert np.abs(ctrl.pid.integral).max() <= bound
    # Released: the output leaves the limit within a few cycles.
    tau = ctrl.update(1.0, plant.length, np.zeros(8))
    for k in range(5):
        tau = ctrl.update(1.0 + (k + 1) * DT, plant.length, np.zeros(8))
    assert np.all(np.abs(tau) < 0.3)


def test_stop_decelerates_along_the_path_and_latches():
    ctrl, plant = _engaged(stop_ramp_time=0.2)
    delta = np.full(8, 0.1)
    traj = _trajectory(plant.length.copy(), delta, duration=1.0)
    ctrl.load(traj)
    t = _run(ctrl, plant, 400)
    ctrl.stop()
    record = []
    t = _run(ctrl, plant, 300, t0=t, record=record)
    assert ctrl.state is ControllerState.HOLDING and ctrl.stop_latched
    v_ref = np.array([r[2][0] for r in record])
    # Reference speed falls linearly to zero, without a jump, and never reverses.
    assert v_ref[0] == pytest.approx(traj.velocities[400, 0], rel=0.02)
    assert np.all(np.diff(v_ref[:195]) <= 1e-12) and np.all(v_ref >= -1e-12)
    assert np.abs(np.diff(v_ref)).max() < 0.02 * traj.velocities[:, 0].max()
    np.testing.assert_allclose(v_ref[-50:], 0.0)
    # It came to rest half a ramp further along the path (tau = t0 + T/2).
    np.testing.assert_allclose(ctrl.reference_lengths, traj.lengths[500], atol=1e-9)
    # Settled: the output is the holding torque again.
    t = _run(ctrl, plant, 1000, t0=t)
    np.testing.assert_allclose(ctrl.torque, HOLD, atol=1e-4)
    with pytest.raises(ControllerStateError, match='resume'):
        ctrl.load(_trajectory(plant.length.copy(), delta))
    ctrl.resume()
    ctrl.update(t, plant.length, plant.v)
    assert not ctrl.stop_latched


@pytest.mark.parametrize('mode', [EStopMode.HOLD, EStopMode.ZERO])
def test_estop_is_immediate(mode):
    ctrl, plant = _engaged(estop_mode=mode)
    ctrl.load(_trajectory(plant.length.copy(), np.full(8, 0.05)))
    t = _run(ctrl, plant, 100)
    ctrl.estop()
    tau = ctrl.update(t, plant.length, plant.v)
    assert ctrl.state is ControllerState.QUICK_STOP
    if mode is EStopMode.HOLD:
        np.testing.assert_allclose(tau, HOLD)
        assert ctrl.drive_mode is DriveMode.TORQUE
    else:
        assert not tau.any() and ctrl.drive_mode is DriveMode.QUICK_STOP
    with pytest.raises(ControllerStateError):
        ctrl.resume()
    ctrl.reset()
    tau = ctrl.update(t + DT, plant.length, plant.v)
    assert ctrl.state is ControllerState.IDLE and not tau.any()
    assert ctrl.drive_mode is DriveMode.DISABLED


def test_engage_validates_its_input():
    ctrl = _controller()
    with pytest.raises(ControllerInputError):
        ctrl.engage(POSE, np.ones(7))
    with pytest.raises(ControllerInputError):
        ctrl.engage([0.0, np.nan, 0.1, 0.0, 1.5], np.ones(8))
    ctrl.engage(POSE, np.ones(8))
    with pytest.raises(ControllerStateError):
        ctrl.engage(POSE, np.ones(8))


def test_stop_and_fault_use_precomputed_holding_torques(monkeypatch):
    # With the model's holding torques, the tension distribution runs at load(),
    # never inside a cycle: make the single-pose version fail after loading.
    from cdpr_control import controller as controller_module
    from cdpr_kinematics.planning.cable_trajectory import sample_cable_trajectory
    from cdpr_kinematics.planning.point_to_point import point_to_point
    traj = sample_cable_trajectory(point_to_point(POSE, POSE + [0.05, 0, 0, 0, 0]), PARAMS)
    for action in ('stop', 'fault'):
        ctrl = JointSpaceController(PARAMS, ControllerConfig(tension_tolerance=1e3))
        ctrl.engage(POSE, traj.lengths[0])
        ctrl.load(traj)

        def forbidden(*args, **kwargs):
            raise AssertionError('model called inside the loop')

        monkeypatch.setattr(controller_module, 'holding_torques', forbidden)
        for k in range(100):
            ctrl.update(k * DT, traj.lengths[k], traj.velocities[k])
        if action == 'stop':
            ctrl.stop()
            ctrl.update(0.1, traj.lengths[100], traj.velocities[100])
            assert ctrl.state is ControllerState.STOPPING
        else:
            ctrl.update(0.1, traj.lengths[100] + np.r_[np.nan, np.zeros(7)], traj.velocities[100])
            assert ctrl.fault is FaultKind.BAD_MEASUREMENT
        monkeypatch.undo()
