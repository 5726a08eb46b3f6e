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
"""Tests of the offline run of the stack (planning, controller, plant, FK, recording)."""

import dataclasses
import re

from cdpr_common import names
from cdpr_control.controller import ControllerState, DriveMode
from cdpr_control.controller_config import EStopMode, load_controller_config
from cdpr_kinematics.params import load_robot_params
from cdpr_planning import goal_supervisor
from cdpr_planning.goal_check import GoalRejected, Reason
from cdpr_planning.goal_supervisor import Status
from cdpr_recording import report
from cdpr_recording.mcap_recording import topic_types
from cdpr_simulation import offline_stack, run_recording
from cdpr_simulation.simulation_config import load_simulation_config, SimulationConfigError
import numpy as np
import pytest

GOAL = (0.03, -0.02, 0.12, 0.05, 1.6)


def _short_config():
    config = load_simulation_config()
    return dataclasses.replace(config, offline=dataclasses.replace(
        config.offline, settle_time=0.1, final_hold_time=0.2))


@pytest.fixture(scope='module')
def goal_run():
    params = load_robot_params()
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.6)
    run = offline_stack.run_offline(trajectory, params, mismatch='default',
                                    sim_config=_short_config(), goal_id='g')
    return params, trajectory, run


def test_goal_run_reaches_the_goal_and_reports_statuses(goal_run):
    params, trajectory, run = goal_run
    assert run.info['failure'] == ''
    assert run.info['controller_fault'] == 'NONE'
    np.testing.assert_allclose(trajectory.q[-1], GOAL, atol=1e-12)
    # The true platform ends near the goal (plant != model: within a millimetre).
    assert np.linalg.norm(run.true_pose[-1, :3] - GOAL[:3]) < 1e-3
    assert [s[1] for s in run.goal_statuses] == [
        Status.ACCEPTED, Status.EXECUTING, Status.SUCCEEDED]
    # The planner's supervisor on simulated time: handed over after the settle time,
    # judged once the controller holds after the planned end, by the FK pose.
    (accepted, *_), (executing, *_), (t_end, _, reason, message) = run.goal_statuses
    assert accepted == executing == pytest.approx(run.trajectory_start)
    assert t_end >= run.trajectory_start + trajectory.duration - 1e-9 and reason == Reason.NONE
    error = float(re.search(r'within ([0-9.e+-]+) m', message).group(1))
    assert error <= goal_supervisor.DEFAULT_GOAL_TOLERANCE
    assert run.trajectory_start == pytest.approx(0.1)
    # Unpaced: no overruns by construction; the controller's compute time is measured.
    assert run.info['overruns'] == 0 and np.all(run.compute_time > 0.0)


def test_recording_round_trip_gives_the_same_summary(goal_run, tmp_path):
    params, trajectory, run = goal_run
    counts = offline_stack.write_recording(run, tmp_path / 'run.mcap', check='all')
    n = len(run.t)
    # Every cycle in batches of 10 (the publish rate, as the controller process does).
    batches = -(-n // 10)
    assert counts['/' + names.TOPIC_CONTROL_SAMPLES] == batches
    assert counts['/' + names.TOPIC_JOINT_STATES] == batches
    assert counts['/' + names.TOPIC_CABLE_TRAJECTORY] == 1
    assert counts['/' + names.TOPIC_IMU] == len(run.imu_index)
    assert topic_types(tmp_path / 'run.mcap')['/' + names.TOPIC_GOAL_STATUS] == \
        'cdpr_msgs/msg/GoalStatus'
    from_file = report.summarize(report.load_recording(tmp_path / 'run.mcap'), params)
    in_memory = report.summarize(run_recording.recording_from_run(run), params)
    for key in ('max_cable_length_error_m', 'cartesian_error_mean_m', 'cartesian_error_max_m',
                'rotation_error_min_deg', 'rotation_error_max_deg', 'rotation_error_mean_deg',
                'tension_min_n', 'tension_max_n', 'duration_s', 'overruns'):
        assert from_file[key] == pytest.approx(in_memory[key], rel=1e-9, abs=1e-12), key
    # The cable-length error of the report is measured against the planned lengths; the
    # controller's own reference is the plan once the start offset is blended out
    # (safety.start_blend_time).
    end = run.trajectory_start + trajectory.duration + 1e-9
    window = (run.t >= run.trajectory_start) & (run.t <= end)
    planned = np.stack([np.interp(run.t[window], run.trajectory_start + np.asarray(trajectory.t),
                                  np.asarray(trajectory.lengths)[:, k]) for k in range(8)], -1)
    independent = np.max(np.abs(run.lengths[window] - planned))
    assert from_file['max_cable_length_error_m'] == pytest.approx(independent, rel=1e-3)
    blended = window & (run.t >= run.trajectory_start
                        + load_controller_config().start_blend_time + 1e-9)
    assert np.max(np.abs(run.reference_lengths[blended] - planned[blended[window]])) < 1e-6


def test_goal_for_a_stopped_controller_is_rejected_and_nothing_moves():
    params = load_robot_params()
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.6)
    run = offline_stack.run_offline(trajectory, params, sim_config=_short_config(),
                                    goal_id='g', estop_at=0.05)   # before the handover
    (t, status, reason, message), = run.goal_statuses
    assert (status, reason) == (Status.REJECTED, Reason.FAULT) and 'QUICK_STOP' in message
    assert t == pytest.approx(0.1)
    assert not np.any(run.states == ControllerState.TRACKING)
    np.testing.assert_array_equal(run.lengths[-1], run.lengths[60])   # held on the brakes


@pytest.mark.parametrize('fail_at', ['middle', 'last'])
def test_a_plant_that_stops_aborts_the_goal_with_the_reason(monkeypatch, fail_at):
    from cdpr_simulation import simulated_robot
    params = load_robot_params()
    config = _short_config()
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.6)
    n_cycles = 100 + len(trajectory) + 200          # settle, motion, final hold (1 kHz)
    fail_cycle = 400 if fail_at == 'middle' else n_cycles - 1
    original, calls = simulated_robot.SimulatedRobot.step, []

    def step(self, torques, dt, out=None):
        calls.append(dt)
        if len(calls) > fail_cycle:
            raise simulated_robot.PlantStateError('injected at cycle %d' % fail_cycle)
        return original(self, torques, dt, out)

    monkeypatch.setattr(simulated_robot.SimulatedRobot, 'step', step)
    run = offline_stack.run_offline(trajectory, params, sim_config=config, goal_id='g')
    assert 'injected' in run.info['failure']
    t, status, reason, message = run.goal_statuses[-1]
    if fail_at == 'middle':          # during the motion: the goal ends with the plant
        assert (status, reason) == (Status.ABORTED, Reason.FAULT) and 'injected' in message
        assert t == pytest.approx((fail_cycle + 1) * 1e-3)
    else:                            # in the final hold: the goal was reached before
        assert (status, reason) == (Status.SUCCEEDED, Reason.NONE)
        assert t < fail_cycle * 1e-3


def test_feedforward_beats_pid_alone():
    params = load_robot_params()
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.6)
    errors = {}
    for feedforward in (True, False):
        run = offline_stack.run_offline(trajectory, params, feedforward=feedforward,
                                        sim_config=_short_config())
        errors[feedforward] = report.summarize(run_recording.recording_from_run(run), params)[
            'max_cable_length_error_m']
    assert errors[True] < 0.5 * errors[False]


def test_rejected_goal_moves_nothing():
    params = load_robot_params()
    with pytest.raises(GoalRejected) as info:
        offline_stack.plan_goal(params, (0.0, 0.0, 0.5, 0.0, 1.57))   # above the base
    assert info.value.reason is Reason.OUTSIDE_WORKSPACE
    with pytest.raises(GoalRejected) as info:
        offline_stack.plan_goal(params, (0.0, 0.0, float('nan'), 0.0, 1.57))
    assert info.value.reason is Reason.NOT_FINITE


def test_bad_requests_are_rejected():
    params = load_robot_params()
    with pytest.raises(offline_stack.OfflineStackError, match='period'):
        offline_stack.plan_circle(params, period=0.0)
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.3)
    with pytest.raises(SimulationConfigError, match='unknown mismatch preset'):
        offline_stack.run_offline(trajectory, params, mismatch='worst')


def test_paced_run_counts_its_cycles_on_the_realtime_loop():
    params = load_robot_params()
    trajectory = offline_stack.plan_goal(params, GOAL, duration=0.2)
    config = load_simulation_config()
    config = dataclasses.replace(config, offline=dataclasses.replace(
        config.offline, settle_time=0.05, final_hold_time=0.05))
    run = offline_stack.run_offline(trajectory, params, sim_config=config, paced=True)
    assert run.info['paced'] is True
    assert run.info['loop_stats']['cycles'] >= len(run.t)       # every cycle ran once
    assert run.info['overruns'] == run.info['loop_stats']['overruns'] >= 0
    assert np.linalg.norm(run.true_pose[-1, :3] - GOAL[:3]) < 1e-3


def test_estop_during_the_circle_holds_the_platform_on_the_brakes():
    # estop_mode zero: the drives get QUICK_STOP, not a torque; they brake like the
    # simulated drive node (without the brakes the platform fell out of the base).
    params = load_robot_params()
    trajectory = offline_stack.plan_circle(params)
    config = load_controller_config().replace(estop_mode=EStopMode.ZERO)
    estop_at = 1.6                                       # s: mid-circle, moving at ~0.5 m/s
    run = offline_stack.run_offline(trajectory, params, sim_config=_short_config(),
                                    controller_config=config, estop_at=estop_at,
                                    goal_id='circle')
    # Recorded to the planned end: no plant failure.
    assert run.info['failure'] == ''
    assert len(run.t) == 100 + len(trajectory) + 200
    after = run.t > estop_at + 1e-9
    assert np.all(run.states[after] == ControllerState.QUICK_STOP)
    assert np.all(run.modes[after] == DriveMode.QUICK_STOP)
    assert np.all(run.torques[after] == 0.0)
    speed = np.linalg.norm(run.true_pose[1600, :3] - run.true_pose[1599, :3]) / 1e-3
    assert speed > 0.1                                   # m/s: it was moving
    # The winches keep their lengths (encoder counts do not change) ...
    np.testing.assert_array_equal(run.lengths[after], np.broadcast_to(
        run.lengths[np.argmax(after) + 1], run.lengths[after].shape))
    # ... and the platform is held: drift < 1 mm over the last 0.5 s, cables taut.
    last = run.t >= run.t[-1] - 0.5
    drift = np.linalg.norm(run.true_pose[last, :3] - run.true_pose[last][0, :3], axis=1)
    assert drift.max() < 1e-3
    assert run.actuated_tensions[run.tension_index >= np.argmax(last)].min() > 0.5   # N
    assert run.goal_statuses[-1][1:3] == (Status.ABORTED, Reason.FAULT)
    assert 'QUICK_STOP' in run.goal_statuses[-1][3]
    with pytest.raises(offline_stack.OfflineStackError, match='estop_at'):
        offline_stack.run_offline(trajectory, params, sim_config=_short_config(),
                                  estop_at=float('nan'))
