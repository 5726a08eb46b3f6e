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
End to end under the harness: goal -> planner -> controller -> simulated drive -> FK.

The plant has the shipped mismatch preset (masses, friction, attachment points
off), so the loop is closed around a plant that is not the controller's model.
"""

import math

from cdpr_common import names
import node_graph
import numpy as np
import pytest

START = (0.0, 0.0, 0.0, 0.0, 0.5 * math.pi)   # initial_pose of nodes.yaml
GOAL = (0.03, -0.02, 0.02, 0.05, 0.5 * math.pi + 0.05)


def _goal(goal_id, pose, duration=1.0):
    from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
    x, y, z, psi, theta = (float(v) for v in pose)
    return PoseGoal(goal_id=goal_id, duration=float(duration),
                    pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta))


def _statuses(graph, goal_id):
    return [m for m in graph.messages('/' + names.TOPIC_GOAL_STATUS) if m.goal_id == goal_id]


def _final(graph, goal_id):
    from cdpr_msgs.msg import GoalStatus
    final = (GoalStatus.STATUS_REJECTED, GoalStatus.STATUS_SUCCEEDED,
             GoalStatus.STATUS_ABORTED, GoalStatus.STATUS_CANCELED)
    for msg in _statuses(graph, goal_id):
        if msg.status in final:
            return msg
    return None


def _seconds(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


def _pose(graph):
    msg = graph.last('/' + names.TOPIC_POSE).pose
    return np.array([msg.x, msg.y, msg.z, msg.psi, msg.theta])


def _lengths(graph):
    return np.array(graph.last('/' + names.TOPIC_JOINT_STATES).position)


@pytest.fixture
def stack(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True, history_depth=200) as graph:
        nodes = node_graph.start_stack(graph)
        graph.advance(0.2)    # engage and settle at the start pose
        yield graph, nodes


def test_goal_on_the_topic_moves_the_platform_to_the_goal(stack):
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = stack
    np.testing.assert_allclose(_pose(graph)[:3], START[:3], atol=1e-3)
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('flow', GOAL))
    accepted = [m.status for m in _statuses(graph, 'flow')]
    assert accepted[:2] == [GoalStatus.STATUS_ACCEPTED, GoalStatus.STATUS_EXECUTING]
    # One trajectory, handed over once, as waypoints every 10 ms with the tension as
    # effort (the controller interpolates them to 1 kHz).
    trajectories = graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)
    assert len(trajectories) == 1
    points = trajectories[0].points
    assert len(points) >= 100
    assert points[1].time_from_start.nanosec == 10_000_000
    assert all(0.0 < f for f in points[len(points) // 2].effort)
    graph.run_until(lambda: _final(graph, 'flow') is not None, timeout=4.0)
    final = _final(graph, 'flow')
    assert final.status == GoalStatus.STATUS_SUCCEEDED, final.message
    pose = _pose(graph)
    assert np.linalg.norm(pose[:3] - np.array(GOAL[:3])) < 2e-3
    assert abs(pose[3] - GOAL[3]) < 0.01 and abs(pose[4] - GOAL[4]) < 0.01
    # The desired pose ended at the goal and the drive commands were torques.
    desired = graph.last('/' + names.TOPIC_DESIRED_POSE).pose
    assert desired.x == pytest.approx(GOAL[0], abs=1e-9)
    assert graph.last('/' + names.TOPIC_CONTROL_SAMPLES).mode[-1] == 0    # MODE_TORQUE
    # No slack cable on the way (ground truth of the simulator).
    tensions = graph.messages('/' + names.TOPIC_CABLE_TENSIONS)
    assert min(min(m.actuated) for m in tensions) > 0.0


@pytest.mark.parametrize('pose, reason', [
    ((float('nan'), 0.0, 0.0, 0.0, 1.5), 'REASON_NOT_FINITE'),
    ((5.0, 0.0, 0.0, 0.0, 1.5), 'REASON_OUTSIDE_WORKSPACE'),
    ((0.0, 0.0, 0.0, 0.0, 3.1), 'REASON_OUT_OF_RANGE'),
])
def test_bad_goal_is_rejected_and_nothing_moves(stack, pose, reason):
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = stack
    before = _lengths(graph)
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('bad', pose))
    final = _final(graph, 'bad')
    assert final is not None and final.status == GoalStatus.STATUS_REJECTED
    assert final.reason == getattr(GoalStatus, reason), final.message
    assert final.message
    graph.advance(0.3)
    assert not graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)
    assert nodes['controller'].controller.state.name == 'HOLDING'
    np.testing.assert_allclose(_lengths(graph), before, atol=2e-4)


def test_estop_stops_the_motion(stack):
    from cdpr_msgs.msg import GoalStatus
    from std_srvs.srv import Trigger
    graph, nodes = stack
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('stopped', GOAL, duration=1.5))
    graph.advance(0.5)
    moving = np.abs(np.array(graph.last('/' + names.TOPIC_JOINT_STATES).velocity)).max()
    assert moving > 1e-3   # m/s: mid-motion
    # One motion at a time: a second goal now is refused, the first one goes on.
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('second', START))
    assert _final(graph, 'second').reason == GoalStatus.REASON_BUSY
    assert len(graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)) == 1
    response = graph.call_service('/cdpr/estop', Trigger.Request())
    assert response.success
    graph.advance(0.3)
    assert nodes['controller'].controller.state.name == 'QUICK_STOP'
    stopped_at = _lengths(graph)
    graph.advance(0.5)
    # The cables keep their lengths (quick stop holds), far from the goal's.
    np.testing.assert_allclose(_lengths(graph), stopped_at, atol=5e-4)
    velocity = np.abs(np.array(graph.last('/' + names.TOPIC_JOINT_STATES).velocity)).max()
    assert velocity < 0.1 * moving
    # The planner learns it from the controller's diagnostics and aborts the goal.
    graph.run_until(lambda: _final(graph, 'stopped') is not None, timeout=2.0)
    final = _final(graph, 'stopped')
    assert final.status == GoalStatus.STATUS_ABORTED
    assert final.reason == GoalStatus.REASON_FAULT
    # A new goal is refused until the controller is reset.
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('after', START))
    assert _final(graph, 'after').reason == GoalStatus.REASON_FAULT


def test_action_goal_reports_feedback_and_result(stack):
    from cdpr_msgs.action import MoveToPose
    graph, nodes = stack
    goal = MoveToPose.Goal()
    x, y, z, psi, theta = (float(v) for v in GOAL)
    goal.pose.x, goal.pose.y, goal.pose.z, goal.pose.psi, goal.pose.theta = x, y, z, psi, theta
    goal.duration = 1.0
    feedback = []
    handle = graph.send_goal('/' + names.ACTION_MOVE_TO_POSE, goal,
                             feedback_callback=feedback.append)
    assert handle.accepted
    result_future = handle.get_result_async()
    graph.run_until(result_future.done, timeout=4.0)
    result = result_future.result().result
    assert result.success, result.message
    assert result.final_position_error < 2e-3
    progress = [f.feedback.progress for f in feedback]
    assert progress and progress == sorted(progress) and progress[-1] == pytest.approx(1.0)


@pytest.fixture
def fast_stack(rosless_graph_factory):
    # Faster approach moves than the shipped defaults, to keep the test short.
    limits = {'planner': {'ros__parameters': {'max_linear_velocity': 0.5,
                                              'max_linear_acceleration': 1.5}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(limits),
                               init=True, history_depth=200) as graph:
        nodes = node_graph.start_stack(graph)
        graph.advance(0.2)
        yield graph, nodes


def test_circle_service_approaches_then_runs_the_paper_circle(fast_stack):
    from std_srvs.srv import Trigger
    graph, nodes = fast_stack
    response = graph.call_service('/cdpr/run_circle', Trigger.Request())
    assert response.success, response.message
    trajectories = graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)
    assert len(trajectories) == 1    # first the checked approach to the circle's start
    graph.run_until(lambda: len(graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)) == 2,
                    timeout=6.0)
    # At the start of Eq. (65): x = 0.3 m, y = 0, z = 0.1 m, psi = 0, theta = pi/2.
    np.testing.assert_allclose(_pose(graph), (0.3, 0.0, 0.1, 0.0, 0.5 * math.pi), atol=2e-3)
    circle = graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)[1]
    assert len(circle.points) == 501    # T = 5 s, a waypoint every 10 ms
    graph.advance(1.25)                 # tau = t / T = 0.25
    message = graph.last('/' + names.TOPIC_DESIRED_POSE)
    # The desired pose goes out at fk_rate: tau of its own stamp (after the circle's).
    tau = (_seconds(message.header.stamp) - _seconds(circle.header.stamp)) / 5.0
    assert tau == pytest.approx(0.25, abs=0.02 / 5.0)
    s = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5   # quintic time law of Eq. (65)
    desired = message.pose
    assert desired.x == pytest.approx(0.3 * math.cos(2 * math.pi * s), abs=2e-3)
    assert desired.y == pytest.approx(0.3 * math.sin(2 * math.pi * s), abs=2e-3)
    assert desired.theta == pytest.approx(0.5 * math.pi + math.radians(30)
                                          * math.sin(2 * math.pi * s), abs=5e-3)
    # Tracking: the FK pose follows within a few millimetres.
    assert np.linalg.norm(_pose(graph)[:3] - (desired.x, desired.y, desired.z)) < 5e-3
