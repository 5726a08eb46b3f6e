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
Closed-loop tests: the joint-space controller drives the simulated robot.

The plant (:class:`cdpr_simulation.simulated_robot.SimulatedRobot`) has elastic,
unilateral cables, set-valued Coulomb friction and encoder quantisation; the
controller sees only the encoder lengths and the drives' velocities, as on the
prototype.
"""

from cdpr_control.controller import ControllerState, FaultKind, JointSpaceController
from cdpr_control.controller_config import ControllerConfig
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
from cdpr_planning.goal_check import GoalRejected, GoalRequest, plan_checked_move, Reason
from cdpr_simulation.simulated_robot import SimulatedRobot
import numpy as np
import pytest

PARAMS = load_robot_params()
DT = 1e-3
#: Largest cable-length tracking error of the prototype on the circle (paper, Sec. 6).
PAPER_MAX_ERROR = 1.26e-3


class Run:
    """Controller + simulated robot, stepped together at 1 kHz."""

    def __init__(self, start_pose, config=None, seed=3):
        self.robot = SimulatedRobot(PARAMS, initial_pose=start_pose, seed=seed)
        self.ctrl = JointSpaceController(PARAMS, config or ControllerConfig())
        self.ctrl.engage(start_pose, self.robot.cable_lengths)
        self.t = 0.0
        self.errors, self.tensions, self.strands, self.torques, self.poses = [], [], [], [], []

    def step(self, steps, feed=True):
        for _ in range(steps):
            robot = self.robot
            tau = self.ctrl.update(self.t, robot.cable_lengths if feed else None,
                                   robot.cable_velocities if feed else None)
            self.errors.append(np.max(np.abs(self.ctrl.reference_lengths
                                             - robot.cable_lengths)))
            self.torques.append(tau.copy())
            robot.step(tau.copy(), DT)
            self.t += DT
            self.tensions.append(np.array(robot.actuated_tensions))
            self.strands.append(np.array(robot.tensions))
            self.poses.append(np.array(robot.true_pose))


@pytest.fixture(scope='module')
def circle_run():
    traj = sample_cable_trajectory(circle_trajectory(), PARAMS)
    run = Run(traj.q[0])
    run.ctrl.load(traj)
    run.step(len(traj) + 200)
    return run, traj


def test_circle_is_tracked_without_slack_and_with_tensions_in_bounds(circle_run):
    run, traj = circle_run
    assert run.ctrl.state is ControllerState.HOLDING and run.ctrl.fault is FaultKind.NONE
    tensions = np.array(run.tensions)
    strands = np.array(run.strands)
    assert strands.min() > 0.0                        # no slack cable, ever
    assert np.all(tensions >= PARAMS.f_min) and np.all(tensions <= PARAMS.f_max)
    # Cable-length tracking better than the prototype's 1.26 mm (paper, Fig. 8).
    assert max(run.errors) < PAPER_MAX_ERROR
    # The true pose follows the circle (the plant's cables stretch: a few mm at most).
    # poses[k] is the pose after step k, at time (k + 1) dt.
    poses = np.array(run.poses)[:len(traj) - 1]
    assert np.max(np.linalg.norm(poses[:, :3] - traj.q[1:, :3], axis=1)) < 5e-3
    np.testing.assert_allclose(poses[-1, :3], traj.q[-1, :3], atol=2e-3)
    half = 0.5 * np.array([PARAMS.L_A1, PARAMS.L_A2, PARAMS.L_A3])
    assert np.all(np.abs(poses[:, :3]) < half)
    assert np.all(np.abs(np.array(run.torques)) <= ControllerConfig().torque_max)


def _move_errors(config):
    start = np.array([0.0, 0.0, 0.1, 0.0, np.pi / 2])
    traj = plan_checked_move(start, GoalRequest(pose=(0.15, -0.1, 0.05, 0.15, 1.4),
                                                duration=1.0), PARAMS)
    run = Run(start, config)
    run.ctrl.load(traj)
    run.step(len(traj) + 100)
    assert run.ctrl.fault is FaultKind.NONE
    return np.array(run.errors)


def test_feedforward_reduces_the_tracking_error_against_pid_only():
    with_ff = _move_errors(ControllerConfig())
    pid_only = _move_errors(ControllerConfig(drive_feedforward=False,
                                             tension_feedforward=False))
    assert with_ff.max() < 0.5 * pid_only.max()
    assert np.sqrt(np.mean(with_ff ** 2)) < 0.5 * np.sqrt(np.mean(pid_only ** 2))


def test_goal_outside_the_workspace_is_rejected_before_any_torque_changes():
    start = np.array([0.0, 0.0, 0.1, 0.0, np.pi / 2])
    run = Run(start)
    run.step(50)
    before = np.array(run.torques[-10:])
    for pose in [(0.58, 0.58, -0.35, 0.0, 1.5), (0.0, 0.0, 0.5, 0.0, 1.5)]:
        with pytest.raises(GoalRejected) as info:
            plan_checked_move(run.robot.true_pose, GoalRequest(pose=pose), PARAMS)
        assert info.value.reason is Reason.OUTSIDE_WORKSPACE
    run.step(50)
    after = np.array(run.torques[-50:])
    assert run.ctrl.state is ControllerState.HOLDING and run.ctrl.trajectory is None
    np.testing.assert_allclose(after, np.broadcast_to(before.mean(axis=0), after.shape),
                               atol=1e-3)


def test_feedback_timeout_during_the_circle_stops_safely():
    traj = sample_cable_trajectory(circle_trajectory(), PARAMS)
    run = Run(traj.q[0], ControllerConfig(feedback_timeout_periods=10))
    run.ctrl.load(traj)
    run.step(1000)                       # 1 s into the circle, at speed
    run.step(600, feed=False)            # the measurements stop
    assert run.ctrl.state is ControllerState.FAULT
    assert run.ctrl.fault is FaultKind.FEEDBACK_TIMEOUT
    # Holding torques after the ramp; the platform stays inside the base.
    np.testing.assert_allclose(run.torques[-1], run.ctrl._hold_torque)
    half = 0.5 * np.array([PARAMS.L_A1, PARAMS.L_A2, PARAMS.L_A3])
    assert np.all(np.abs(np.array(run.poses)[:, :3]) < half)
    assert np.all(np.array(run.tensions)[-100:] <= PARAMS.f_max)


def test_stop_during_the_circle_comes_to_rest_with_taut_cables():
    traj = sample_cable_trajectory(circle_trajectory(), PARAMS)
    run = Run(traj.q[0])
    run.ctrl.load(traj)
    run.step(1500)
    run.ctrl.stop()
    run.step(800)
    assert run.ctrl.state is ControllerState.HOLDING and run.ctrl.stop_latched
    assert np.array(run.strands).min() > 0.0
    assert np.linalg.norm(run.robot.true_pose_rates[:3]) < 5e-3
    assert max(run.errors[1500:]) < PAPER_MAX_ERROR
