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
Tests of the joint-space controller against a small local plant double.

The double is 8 independent winches, each with the inertia and viscous friction of
the robot's drives and a constant cable tension F0 (Eq. 59 with l = r_w theta_m):
I_m / r_w l_ddot = tau + r_w F0 - K_v / r_w l_dot. Coulomb friction is set to zero
in these tests (controller and double): an explicit Euler double with a smoothed
Coulomb slope K_c / (v_eps r_w) is unstable at 1 kHz (the simulated robot
integrates the set-valued friction implicitly and is used in test_closed_loop).
"""

import dataclasses
import json
import pathlib
import subprocess
import sys

from cdpr_control.controller import (ControllerEvent, ControllerInputError, ControllerState,
                                     ControllerStateError, DriveMode, FaultKind,
                                     JointSpaceController, MAX_TIME_STEP, TRANSITIONS)
from cdpr_control.controller_config import (AntiWindup, ControllerConfig, DerivativeOn,
                                            ErrorProjection, EStopMode)
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import CableTrajectory, sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
from cdpr_planning.time_laws import quintic_in_time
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
    # The double is 8 decoupled winches without a platform: no pose couples the
    # cables, so the PID acts on each cable's error (no projection onto the range of
    # dl/dq; test_error_projection.py tests that with the platform model).
    changes.setdefault('error_projection', ErrorProjection.NONE)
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


@pytest.mark.parametrize('bad', [
    ['a'] * 8, ['1.0'] * 8, [[1.0], [1.0, 2.0]] + [1.0] * 6, {'l': 1.0}, 'abcdefgh', 1.0,
    np.array(['1.0'] * 8), np.array([object()] * 8), np.ones(8, dtype=bool),
    np.ones(8, dtype=complex), np.ones((8, 1)), [True] * 8])
@pytest.mark.parametrize('which', ['lengths', 'velocities'])
def test_a_measurement_that_is_not_numbers_faults_without_raising(bad, which):
    ctrl, plant = _engaged()
    args = (bad, plant.v) if which == 'lengths' else (plant.length, bad)
    tau = ctrl.update(0.0, *args)
    assert ctrl.state is ControllerState.FAULT and ctrl.fault is FaultKind.BAD_MEASUREMENT
    np.testing.assert_array_equal(tau, HOLD)           # the ramp starts at the hold torques
    assert which in ctrl.events[-1].message or 'shape' in ctrl.events[-1].message


def _tracking(compiled, cycles=800):
    # 0.8 s into a 2 s ramp of +-0.2 m (up to 0.19 m/s): the reference moves.
    ctrl = JointSpaceController(PARAMS, ControllerConfig(), holding=lambda q: HOLD.copy(),
                                compiled=compiled)
    plant = WinchDouble(np.full(8, 1.0))
    ctrl.engage(POSE, plant.length)
    traj = _trajectory(plant.length.copy(), np.linspace(-0.2, 0.2, 8), duration=2.0)
    ctrl.load(traj)
    t = _run(ctrl, plant, cycles) - DT                  # time of the last cycle
    assert ctrl.state is ControllerState.TRACKING and ctrl.time == t
    return ctrl, plant, t


def _assert_faulted_in_place(ctrl, plant, t_bad, kind, words):
    # The cycle at the bad input: FAULT, the reference where it was, the torque
    # where it was; then the ramp to the holding torques, whatever the time does.
    reference, torque, time = ctrl.reference_lengths.copy(), ctrl.torque.copy(), ctrl.time
    tau = ctrl.update(t_bad, plant.length, plant.v)
    assert ctrl.state is ControllerState.FAULT and ctrl.fault is kind
    if kind is FaultKind.BAD_TIME:
        assert ctrl.time == time == ctrl.events[-1].time     # ran at the last good time
    assert words in ctrl.events[-1].message, ctrl.events[-1].message
    np.testing.assert_array_equal(ctrl.reference_lengths, reference)
    np.testing.assert_array_equal(tau, torque)
    previous = tau.copy()
    for k in range(1, 120):
        tau = ctrl.update(t_bad + k * DT if kind is FaultKind.BAD_MEASUREMENT else
                          time - 3.0 * k * DT, plant.length, plant.v)
        assert np.abs(tau - previous).max() <= np.abs(torque - HOLD).max() * DT / 0.1 + 1e-12
        previous = tau.copy()
    np.testing.assert_allclose(tau, HOLD, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(ctrl.reference_lengths, reference)
    assert ctrl.state is ControllerState.FAULT


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
@pytest.mark.parametrize('back', [0.5, 10.0, 1e-6])
def test_time_going_back_while_tracking_faults_and_the_reference_stays(compiled, back):
    # Before: 0.5 s back wrapped the sample index (the reference jumped along the
    # path), 10 s back raised IndexError.
    ctrl, plant, t = _tracking(compiled)
    _assert_faulted_in_place(ctrl, plant, t - back, FaultKind.BAD_TIME, 'went back')


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
@pytest.mark.parametrize('bad', [np.nan, np.inf, -np.inf, '0.9', None, [0.9], True,
                                 10 ** 400])
def test_a_time_that_is_not_a_finite_number_faults_while_tracking(compiled, bad):
    # Before: int(nan) and int(inf) raised inside update.
    ctrl, plant, _ = _tracking(compiled)
    _assert_faulted_in_place(ctrl, plant, bad, FaultKind.BAD_TIME, 'not a finite number')


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_a_time_jump_beyond_the_longest_late_cycle_faults_and_one_within_it_does_not(compiled):
    ctrl, plant, t = _tracking(compiled)
    index = ctrl._index
    late = 40                                 # periods: a late loop (the OS held it off)
    assert late * DT < MAX_TIME_STEP
    ctrl.update(t + late * DT, plant.length, plant.v)       # allowed: the reference follows
    assert ctrl.state is ControllerState.TRACKING and ctrl._index == index + late
    _assert_faulted_in_place(ctrl, plant, t + late * DT + 1.5 * MAX_TIME_STEP,
                             FaultKind.BAD_TIME, 'jumped')


def test_the_time_is_free_when_not_engaged_and_for_the_first_cycle_after_engage():
    ctrl = _controller()
    for t in (5.0, 1.0, np.nan, 'x', None, np.float32(2.0), 3):
        assert not ctrl.update(t, np.ones(8), np.zeros(8)).any()     # IDLE: zero torque
    assert ctrl.state is ControllerState.IDLE and ctrl.time == 3.0
    ctrl.engage(POSE, np.ones(8))
    ctrl.update(-100.0, np.ones(8), np.zeros(8))         # the first time after engage
    ctrl.update(np.float64(-100.0 + DT), np.ones(8), np.zeros(8))
    assert ctrl.state is ControllerState.HOLDING and ctrl.time == -100.0 + DT
    ctrl.update(-101.0, np.ones(8), np.zeros(8))         # HOLDING is engaged: checked
    assert ctrl.fault is FaultKind.BAD_TIME


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
@pytest.mark.parametrize('cable, row, value, words', [
    (3, 0, 1e308, 'length of cable 3'), (0, 0, -1e308, 'length of cable 0'),
    (7, 0, 2.0 + 0.1001, 'length of cable 7'), (5, 0, 0.05 - 0.1001, 'length of cable 5'),
    (2, 1, 1e308, 'rate of cable 2'), (6, 1, -10.01, 'rate of cable 6'),
    (1, 1, np.nan, 'rate of cable 1'), (4, 0, np.inf, 'length of cable 4')])
def test_one_implausible_axis_faults_and_names_its_cable(compiled, cable, row, value, words):
    # Before: one cable at 1e308 m passed (only the sum of all 16 values was checked).
    ctrl, plant, t = _tracking(compiled)
    plant.length = plant.length.copy()
    plant.v = plant.v.copy()
    (plant.length, plant.v)[row][cable] = value
    _assert_faulted_in_place(ctrl, plant, t + DT, FaultKind.BAD_MEASUREMENT, words)
    assert ctrl.events[-1].cable == cable


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_measurements_at_the_edge_of_the_plausible_range_are_taken(compiled):
    for lengths in (PARAMS.l_max + 0.1, PARAMS.l_min - 0.1):
        ctrl = JointSpaceController(PARAMS, ControllerConfig(), holding=lambda q: HOLD.copy(),
                                    compiled=compiled)
        ctrl.engage(POSE, lengths)
        for k in range(5):
            ctrl.update(k * DT, lengths, np.full(8, 10.0) * (-1) ** k)
        assert ctrl.state is ControllerState.HOLDING, ctrl.events[-1]
        beyond = lengths + np.sign(lengths - 1.0) * 1e-9
        ctrl.update(5 * DT, beyond, np.zeros(8))
        assert ctrl.fault is FaultKind.BAD_MEASUREMENT
        with pytest.raises(ControllerInputError, match='outside the plausible'):
            _controller().engage(POSE, beyond)


def test_load_and_prepare_refuse_bad_motions():
    ctrl, plant = _engaged()
    far = _trajectory(plant.length.copy(), np.r_[np.zeros(7), 1.2])       # to 2.2 m
    with pytest.raises(ControllerInputError, match='cable 7 at sample .* outside the plaus'):
        ctrl.prepare(far)
    good = ctrl.prepare(_trajectory(plant.length.copy(), np.full(8, 0.01)))
    for table in ('junk', good.table[:, :5], good.table.astype(np.float32),
                  np.asfortranarray(good.table), good.table[::2]):
        bad = dataclasses.replace(good, table=table)
        with pytest.raises(ControllerInputError, match='PreparedMotion.table'):
            ctrl.load(bad)
    with pytest.raises(ControllerInputError, match='PreparedMotion.hold_table'):
        ctrl.load(dataclasses.replace(good, hold_table=np.zeros((3, 8))))
    with pytest.raises(ControllerInputError, match='CableTrajectory'):
        ctrl.load(dataclasses.replace(good, trajectory={'lengths': []}))
    ctrl.load(good)
    assert ctrl.state is ControllerState.HOLDING


@pytest.mark.parametrize('pose, lengths', [
    ('abcde', np.ones(8)), ({'x': 0.0}, np.ones(8)), ([0.0, 0.0, 0.1, 0.0, '1.5'], np.ones(8)),
    ([[0.0], [0.0, 0.1], 0.0, 1.5], np.ones(8)), (POSE, ['1.0'] * 8), (POSE, None),
    (POSE, [True] * 8), (POSE, np.full(8, 1e308)), (POSE, np.full(8, -1.0))])
def test_engage_refuses_what_is_not_a_pose_and_plausible_lengths(pose, lengths):
    ctrl = _controller()
    with pytest.raises(ControllerInputError):
        ctrl.engage(pose, lengths)
    assert ctrl.state is ControllerState.IDLE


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
    from cdpr_planning.cable_trajectory import sample_cable_trajectory
    from cdpr_planning.point_to_point import point_to_point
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


# ------------------------------------------- compiled cycle vs its numpy reference
#: The robot's parameters with Coulomb friction (tanh in the stop feedforward).
FULL = load_robot_params()
#: PID variants: both derivative modes and both anti-windup schemes, and one
#: without feedforward.
VARIANTS = {
    'error-back_calculation': {},
    'error-conditional': {'anti_windup': AntiWindup.CONDITIONAL},
    'measurement-back_calculation': {'derivative_on': DerivativeOn.MEASUREMENT},
    'measurement-conditional': {'derivative_on': DerivativeOn.MEASUREMENT,
                                'anti_windup': AntiWindup.CONDITIONAL},
    'no-feedforward': {'drive_feedforward': False, 'tension_feedforward': False,
                       'anti_windup': AntiWindup.CONDITIONAL},
    'no-projection': {'error_projection': ErrorProjection.NONE},
}


@pytest.fixture(scope='module')
def circle():
    """Sample the test path of the paper, Eq. (65), in cable space at 1 kHz."""
    return sample_cable_trajectory(circle_trajectory(), FULL)


def _event_fields(event):
    return (event.time, event.event, event.previous, event.state, event.fault, event.cable,
            event.message)


class Twins:
    """The compiled controller and its numpy reference (compiled=False), same inputs."""

    QUANTITIES = ('torque', 'reference_lengths', 'reference_velocities',
                  'reference_accelerations', 'reference_tensions', 'implied_tensions')

    def __init__(self, traj, **changes):
        config = ControllerConfig(**changes)
        self.pair = (JointSpaceController(FULL, config),
                     JointSpaceController(FULL, config, compiled=False))
        assert self.pair[0].compiled and not self.pair[1].compiled
        for ctrl in self.pair:
            ctrl.engage(traj.q[0], traj.lengths[0])
        self.logs = ([], [])

    def update(self, t, lengths, velocities, stamp=None):
        for ctrl, log in zip(self.pair, self.logs):
            ctrl.update(t, lengths, velocities, stamp)
            log.append(np.concatenate(
                [getattr(ctrl, name) for name in self.QUANTITIES]
                + [ctrl.pid.integral, ctrl.pid.derivative, ctrl.reference_pose,
                   ctrl.projector.ravel(),
                   [int(ctrl.state), ctrl.progress]]))

    def call(self, method):
        for ctrl in self.pair:
            getattr(ctrl, method)()

    def check(self):
        compiled, reference = (np.array(log) for log in self.logs)
        assert compiled.shape == reference.shape
        np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12)
        events = [[_event_fields(e) for e in ctrl.events] for ctrl in self.pair]
        assert events[0] == events[1]
        assert self.pair[0].fault is self.pair[1].fault
        return self.pair[0]


def _feed(traj, j, k):
    # Measurement at trajectory sample j, cycle k: a small smooth tracking error and
    # 4 mm bursts on one cable (the torque-rate limit saturates the PID), the
    # measured lengths always longer than the reference (the tensions rise).
    lengths = traj.lengths[j] + 2e-4 * (1.0 + np.sin(1e-2 * k + np.arange(8)))
    velocities = traj.velocities[j] + 2e-3 * np.cos(3e-2 * k + np.arange(8))
    if k % 700 < 60:
        lengths[(k // 700) % 8] += 4e-3
    return lengths, velocities


def _follow(ctrl, k):
    # Measurement of a plant that follows the last reference of ctrl (a stop), with
    # the small error of _feed.
    lengths = ctrl.reference_lengths + 2e-4 * (1.0 + np.sin(1e-2 * k + np.arange(8)))
    return lengths, ctrl.reference_velocities + 2e-3 * np.cos(3e-2 * k + np.arange(8))


def _jitter(k):
    # Cycle start times off the sample grid (interpolated references), monotonic.
    return k * DT + 0.3 * DT * np.sin(0.7 * k)


@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_compiled_cycle_matches_the_numpy_reference_over_the_circle(circle, variant):
    twins = Twins(circle, tension_tolerance=1e3, **VARIANTS[variant])
    for k in range(20):                                    # holding before the start
        twins.update(k * DT, *_feed(circle, 0, k))
    for ctrl in twins.pair:
        ctrl.load(circle)
    start = 20
    for k in range(start, start + len(circle) + 100):
        t = _jitter(k)
        j = min(len(circle) - 1, k - start)
        lengths, velocities = _feed(circle, j, k)
        if k % 997 < 4:                                     # dropouts: extrapolation
            lengths = velocities = None
        twins.update(t, lengths, velocities, stamp=t if k % 3 else None)
    ctrl = twins.check()
    assert ctrl.state is ControllerState.HOLDING
    assert [e.event for e in ctrl.events] == [
        ControllerEvent.ENGAGE, ControllerEvent.START, ControllerEvent.TRAJECTORY_DONE]
    # The anti-windup and the integral limit were exercised.
    torques = np.array([row[:8] for row in twins.logs[0]])
    assert np.abs(np.diff(torques, axis=0)).max() == pytest.approx(ctrl._dtau)


@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_compiled_cycle_matches_the_numpy_reference_through_stop_and_faults(circle, variant):
    # A band wide enough for the derivative on the measurement (-kd l_dot while
    # moving), narrow enough for a slack cable to trip the guard.
    twins = Twins(circle, tension_tolerance=40.0, **VARIANTS[variant])
    for ctrl in twins.pair:
        ctrl.load(circle)
    k = 0
    for k in range(1500):
        twins.update(_jitter(k), *_feed(circle, k, k + 100))
    twins.call('stop')                                    # STOPPING: the ramp
    ctrl = twins.pair[0]
    for k in range(k + 1, k + 400):
        twins.update(_jitter(k), *_follow(ctrl, k))
    assert ctrl.state is ControllerState.HOLDING and ctrl.stop_latched
    bad = ctrl.reference_lengths + np.r_[np.zeros(7), np.nan]
    twins.update(_jitter(k + 1), bad, np.zeros(8))         # BAD_MEASUREMENT
    for k in range(k + 2, k + 150):                       # the ramp to the holding torques
        twins.update(_jitter(k), ctrl.reference_lengths, np.zeros(8))
    assert ctrl.state is ControllerState.FAULT and ctrl.fault is FaultKind.BAD_MEASUREMENT
    twins.call('reset')
    twins.update(_jitter(k + 1), ctrl.reference_lengths, np.zeros(8))
    for other in twins.pair:
        other.engage(circle.q[0], circle.lengths[0])
        other.load(circle)
    t0 = k + 2
    for k in range(t0, t0 + 300):                         # then a stop cut off by feedback loss
        twins.update(_jitter(k), *_feed(circle, k - t0, k))
    twins.call('stop')
    for k in range(k + 1, k + 100):
        twins.update(_jitter(k), *(_follow(ctrl, k) if k < t0 + 340 else (None, None)))
    assert ctrl.events[-2].event is ControllerEvent.STOP
    assert ctrl.fault is FaultKind.FEEDBACK_TIMEOUT
    twins.call('reset')
    for other in twins.pair:
        other.engage(circle.q[0], circle.lengths[0])
        other.load(circle)
    t0 = k + 1
    for k in range(t0, t0 + 300):                         # and a slack cable in tracking
        lengths, velocities = _feed(circle, k - t0, k)
        if k > t0 + 250:
            lengths[5] -= 0.05
        twins.update(_jitter(k), lengths, velocities)
    ctrl = twins.check()
    assert ctrl.fault is FaultKind.TENSION_LIMIT and ctrl.events[-1].cable == 5
    assert [e.event for e in ctrl.events].count(ControllerEvent.STOP_DONE) == 1
    assert [e.fault for e in ctrl.events if e.event is ControllerEvent.FAULT] == [
        FaultKind.BAD_MEASUREMENT, FaultKind.FEEDBACK_TIMEOUT, FaultKind.TENSION_LIMIT]


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_tension_guard_names_the_worst_of_several_cables(compiled):
    # Three cables measured short: the PID pays them out (capped by the torque-rate
    # limit, 0.2 N m per cycle); all three fall below f_min - tol, cable 3 the most.
    ctrl = JointSpaceController(PARAMS, ControllerConfig(
        tension_tolerance=1.0, error_projection=ErrorProjection.NONE),
        holding=lambda q: HOLD.copy(), compiled=compiled)
    lengths = np.full(8, 1.0)
    ctrl.engage(POSE, lengths)
    short = lengths.copy()
    short[[1, 3, 6]] -= [1.9e-3, 2.5e-3, 1.95e-3]
    ctrl.update(0.0, short, np.zeros(8))
    assert ctrl.fault is FaultKind.TENSION_LIMIT
    assert ctrl.events[-1].cable == 3
    implied = F0 - np.minimum(ctrl.config.kp * (lengths - short), 0.2) / PARAMS.r_w
    np.testing.assert_allclose(ctrl.implied_tensions, implied, rtol=1e-12)
    assert ctrl.events[-1].message == (
        'commanded torque implies %.2f N on cable 3, allowed [-1.00, 51.00] N' % implied[3])


SIGNATURES = r"""
import json
import numpy as np
from cdpr_control import control_kernel
from cdpr_control.controller import ControllerState, JointSpaceController
from cdpr_control.controller_config import AntiWindup, ControllerConfig, DerivativeOn
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import CableTrajectory

kernels = {'control_cycle': control_kernel.control_cycle, 'pid_step': control_kernel.pid_step}
def count():
    return {name: len(k.signatures) for name, k in kernels.items()}
params = load_robot_params()
before = count()
hold = -0.15 * np.ones(8)
ctrl = JointSpaceController(params, ControllerConfig(tension_tolerance=1e3),
                            holding=lambda q: hold)
warm = count()
n = 300
s = 0.5 - 0.5 * np.cos(np.pi * np.arange(n) / (n - 1))
pose = np.array([0.0, 0.0, 0.1, 0.0, 0.5 * np.pi])
start = np.full(8, 1.0)
traj = CableTrajectory(
    t=np.arange(n) / 1e3, q=np.tile(pose, (n, 1)), qd=np.zeros((n, 5)), qdd=np.zeros((n, 5)),
    lengths=start + 0.01 * s[:, None], velocities=np.gradient(0.01 * s, 1e-3)[:, None]
    * np.ones(8), accelerations=np.zeros((n, 8)), tensions=np.full((n, 8), 5.0),
    tension_feasible=np.ones(n, bool), tension_margin=np.full(n, 5.0))
frozen = start.copy()
frozen.setflags(write=False)
variants = [start, start.tolist(), frozen, np.repeat(start, 2)[::2], start.astype(np.float32),
            np.ones(8, dtype=int), np.asfortranarray(start)]
configs = [ControllerConfig(tension_tolerance=1e3),
           ControllerConfig(tension_tolerance=1e3, derivative_on=DerivativeOn.MEASUREMENT,
                            anti_windup=AntiWindup.CONDITIONAL, drive_feedforward=False)]
t = 0.0
for config in configs:
    ctrl = JointSpaceController(params, config, holding=lambda q: hold)
    ctrl.engage(pose.tolist(), frozen)
    for i, lengths in enumerate(variants):
        t += 1e-3
        ctrl.update(t, lengths, variants[-1 - i])
    ctrl.update(t + 1e-3, None, None)
    ctrl.update(t + 2e-3, start, start * 0.0, stamp=0.0)
    t += 2e-3                                   # the time never goes back
    ctrl.load(traj)
    for k in range(600):
        t += 1e-3 + (3e-4 if k % 2 else 0.0)
        ctrl.update(t, variants[k % len(variants)], variants[k % 3])
        if k == 150:
            ctrl.stop()
    assert ctrl.state is ControllerState.HOLDING and ctrl.stop_latched
    ctrl.resume()
    ctrl.update(t + 1e-3, start, np.zeros(8))
    ctrl.estop()
    ctrl.update(t + 2e-3, start, np.zeros(8))
    ctrl.reset()
    ctrl.engage(pose, start)
    ctrl.update(t + 3e-3, np.r_[np.nan, start[1:]], np.zeros(8))
    assert ctrl.state is ControllerState.FAULT
    ctrl.update(t + 4e-3, start, np.zeros(8))
after = count()
print(json.dumps({'before': before, 'warm': warm, 'after': after}))
"""


def test_the_kernels_are_loaded_in_the_constructor_and_never_compile_again():
    # In a fresh interpreter: nothing is compiled at import, the constructor loads (or
    # compiles) each kernel once, and no later call, whatever the measurement's type,
    # layout or the state, adds a signature (a compilation inside the 1 kHz loop).
    package = pathlib.Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, '-c', SIGNATURES], capture_output=True, text=True,
                          cwd=str(package), timeout=600)
    assert done.returncode == 0, done.stderr
    counts = json.loads(done.stdout.strip().splitlines()[-1])
    assert counts['before'] == {'control_cycle': 0, 'pid_step': 0}, counts
    assert counts['warm'] == {'control_cycle': 1, 'pid_step': 1}, counts
    assert counts['after'] == counts['warm'], counts


@pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'numpy'])
def test_a_start_offset_is_blended_out_not_stepped(compiled):
    # The hold set point 3 mm off the trajectory's first sample (within the start
    # tolerance): the reference starts at the set point, moves continuously (no
    # step, no velocity jump) and is the trajectory's after start_blend_time; with
    # start_blend_time 0 it steps by the offset.
    steps = {}
    for blend_time in (0.3, 0.0):
        plant = WinchDouble(np.full(8, 1.0))
        ctrl = JointSpaceController(PARAMS, ControllerConfig(
            error_projection=ErrorProjection.NONE, start_blend_time=blend_time),
            holding=lambda q: HOLD.copy(), compiled=compiled)
        ctrl.engage(POSE, plant.length)
        offset = np.linspace(-3e-3, 3e-3, 8)
        traj = _trajectory(plant.length - offset, np.full(8, 0.02), duration=0.6)
        ctrl.load(traj)
        record = []
        _run(ctrl, plant, len(traj) + 20, record=record)
        reference = np.array([r[1] for r in record])
        velocity = np.array([r[2] for r in record])
        hold = np.full(8, 1.0)                         # the set point before the start
        steps[blend_time] = np.max(np.abs(np.diff(np.vstack([hold, reference]), axis=0)))
        if blend_time > 0.0:
            np.testing.assert_allclose(reference[0], hold, atol=1e-12)
            k = int(round(blend_time / DT))
            np.testing.assert_allclose(reference[k:len(traj)], traj.lengths[k:], atol=1e-12)
            # The blended reference's velocity is the derivative of its lengths.
            np.testing.assert_allclose(np.diff(reference[:len(traj)], axis=0) / DT,
                                       0.5 * (velocity[1:len(traj)] + velocity[:len(traj) - 1]),
                                       atol=2e-4)
            assert ctrl.state is ControllerState.HOLDING
    assert steps[0.0] >= 3e-3 - 1e-9                   # the step of the offset
    assert steps[0.3] < 1e-4                           # m per cycle: continuous


def test_the_start_blend_is_the_same_compiled_and_in_numpy():
    logs = []
    for compiled in (True, False):
        plant = WinchDouble(np.full(8, 1.0))
        ctrl = JointSpaceController(PARAMS, ControllerConfig(start_blend_time=0.3),
                                    holding=lambda q: HOLD.copy(), compiled=compiled)
        ctrl.engage(POSE, plant.length)
        traj = _trajectory(plant.length - np.linspace(-3e-3, 3e-3, 8), np.full(8, 0.02),
                           duration=0.6)
        ctrl.load(traj)
        record = []
        _run(ctrl, plant, 150, record=record)
        ctrl.stop()                                   # a stop within the blend, too
        _run(ctrl, plant, 500, t0=0.15, record=record)
        logs.append(np.array([np.concatenate(r[:4]) for r in record]))
    np.testing.assert_allclose(logs[0], logs[1], rtol=1e-12, atol=1e-12)
