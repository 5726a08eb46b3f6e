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
Two goals served at the same time never start two motions.

The planner's action server is in a ReentrantCallbackGroup: under a
multi-threaded executor, a topic goal (``pose_goal_callback``) and an action
goal (``execute_callback``) run on two threads at once. Here the interleaving
is forced, not hoped for: the topic goal's thread is held inside its planning
(``goal_check.plan_checked_move``, the step between "no motion runs" and the
start of its motion) until the second goal has been served. The second goal
must be rejected with REASON_BUSY and exactly one trajectory must reach the
controller.
"""

import math
import threading

from cdpr_common import kinematics_conversions as conv, names
from cdpr_kinematics import inverse_kinematics
from cdpr_kinematics.params import load_robot_params
from cdpr_planning import goal_check
import node_graph
import numpy as np
import pytest

GOAL = (0.03, -0.02, 0.02, 0.05, 0.5 * math.pi + 0.05)
OTHER = (-0.02, 0.02, 0.01, -0.03, 0.5 * math.pi - 0.05)
WAIT = 60.0   # s: only a safety net against a hung test, never reached when it works


@pytest.fixture
def planner(rosless_graph_factory):
    """Start the planner alone; the test plays the controller's joint states (a pose)."""
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True, history_depth=50) as graph:
        nodes = node_graph.start_stack(graph, names=('planner',))
        lengths = inverse_kinematics.cable_lengths(np.array(node_graph.START_POSE),
                                                   load_robot_params())
        graph.publish_message('/' + names.TOPIC_JOINT_STATES, conv.joint_state_msg(
            nodes['planner'].get_clock().now().to_msg(), lengths, np.zeros(8), np.zeros(8)))
        graph.advance(0.05)
        yield graph, nodes['planner']


@pytest.fixture
def held_planning(monkeypatch):
    """Hold the first goal's planning until ``release`` is set; return the events."""
    real = goal_check.plan_checked_move
    inside, release = threading.Event(), threading.Event()
    calls = []
    lock = threading.Lock()

    def plan_checked_move(*args, **kwargs):
        with lock:
            calls.append(args[1].pose)
            first = len(calls) == 1
        if first:
            inside.set()
            assert release.wait(WAIT), 'the second goal was not served'
        return real(*args, **kwargs)

    monkeypatch.setattr(goal_check, 'plan_checked_move', plan_checked_move)
    return inside, release, calls


def _topic_goal(goal_id, pose):
    from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
    x, y, z, psi, theta = (float(v) for v in pose)
    return PoseGoal(goal_id=goal_id, duration=1.0,
                    pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta))


def _statuses(graph):
    return [(m.goal_id, m.status, m.reason, m.message)
            for m in graph.messages('/' + names.TOPIC_GOAL_STATUS)]


def _in_thread(target, *args):
    errors = []

    def run():
        try:
            target(*args)
        except BaseException as error:   # noqa: B902 (handed to the test's thread)
            errors.append(error)

    thread = threading.Thread(target=run, name='second_executor_thread')
    thread.start()
    return thread, errors


def test_topic_goal_and_action_goal_at_once_start_one_motion(planner, held_planning):
    from action_msgs.msg import GoalStatus as ActionStatus
    from cdpr_msgs.action import MoveToPose
    from cdpr_msgs.msg import GoalStatus
    graph, node = planner
    inside, release, calls = held_planning
    thread, errors = _in_thread(node.pose_goal_callback, _topic_goal('topic', GOAL))
    assert inside.wait(WAIT)
    # The topic goal is between its checks and its start: now the action goal comes in.
    goal = MoveToPose.Goal()
    goal.pose.x, goal.pose.y, goal.pose.z, goal.pose.psi, goal.pose.theta = \
        (float(v) for v in OTHER)
    goal.duration = 1.0
    handle = graph.send_goal('/' + names.ACTION_MOVE_TO_POSE, goal)
    assert handle.accepted                        # no motion runs yet: checks in execute
    result_future = handle.get_result_async()
    graph.advance(0.01)                           # s: the execute callback runs
    release.set()
    thread.join(WAIT)
    assert not thread.is_alive() and not errors, errors
    trajectories = graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)
    assert len(trajectories) == 1, 'two motions started at once'
    assert result_future.done()
    assert calls == [GOAL]                        # the action goal was never planned
    executing = [row[0] for row in _statuses(graph) if row[1] == GoalStatus.STATUS_EXECUTING]
    assert executing == ['topic']
    (action_id, _, reason, message), = [row for row in _statuses(graph)
                                        if row[1] == GoalStatus.STATUS_REJECTED]
    assert action_id.startswith('action_') and reason == GoalStatus.REASON_BUSY
    assert "'topic' is being planned" in message
    result = result_future.result()
    assert result.status == ActionStatus.STATUS_ABORTED
    assert not result.result.success and result.result.reason == GoalStatus.REASON_BUSY
    # The motion that runs is the topic goal's: it ends at GOAL.
    np.testing.assert_allclose(np.asarray(trajectories[0].points[-1].positions),
                               inverse_kinematics.cable_lengths(np.array(GOAL),
                                                                load_robot_params()),
                               atol=1e-9)


def test_two_topic_goals_at_once_start_one_motion(planner, held_planning):
    from cdpr_msgs.msg import GoalStatus
    graph, node = planner
    inside, release, calls = held_planning
    thread, errors = _in_thread(node.pose_goal_callback, _topic_goal('first', GOAL))
    assert inside.wait(WAIT)
    node.pose_goal_callback(_topic_goal('second', OTHER))
    release.set()
    thread.join(WAIT)
    assert not thread.is_alive() and not errors, errors
    assert len(graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)) == 1
    final = {row[0]: row for row in _statuses(graph)}
    assert final['first'][1] == GoalStatus.STATUS_EXECUTING
    assert final['second'][1:3] == (GoalStatus.STATUS_REJECTED, GoalStatus.REASON_BUSY)
