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
The planner learns at once why the controller will not run its motion.

A refused cable trajectory (stale, malformed, not starting at the hold set
point, lengths that fit no pose, controller busy or stopped) is published by the controller on
``cdpr/controller_status`` (cdpr_msgs/ControllerStatus, the planner's input) and
/diagnostics (text, for people) at once, with the stamp of the trajectory; the planner aborts
its goal with the reason of :data:`cdpr_common.controller_status.REFUSAL_REASONS`
and the controller's text. A state change (e-stop, fault) is published within
1/``publish_rate``, so an e-stop aborts the goal within tens of ms of
simulated time, not at the 1 Hz diagnostics period or the motion's timeout.
"""

import math

from cdpr_common import controller_status, kinematics_conversions as conv, names
from cdpr_common.controller_status import REFUSAL_REASONS, TrajectoryRefusal
from cdpr_kinematics.params import load_robot_params
from cdpr_planning import goal_check, planning_conversions
import node_graph
import numpy as np
import pytest

GOAL = (0.03, -0.02, 0.02, 0.05, 0.5 * math.pi + 0.05)
OTHER = (-0.02, 0.02, 0.01, -0.03, 0.5 * math.pi - 0.05)


def _goal(goal_id, pose, duration=1.0):
    from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
    x, y, z, psi, theta = (float(v) for v in pose)
    return PoseGoal(goal_id=goal_id, duration=float(duration),
                    pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta))


def _final(graph, goal_id):
    from cdpr_msgs.msg import GoalStatus
    final = (GoalStatus.STATUS_REJECTED, GoalStatus.STATUS_SUCCEEDED,
             GoalStatus.STATUS_ABORTED, GoalStatus.STATUS_CANCELED)
    for msg in graph.messages('/' + names.TOPIC_GOAL_STATUS):
        if msg.goal_id == goal_id and msg.status in final:
            return msg
    return None


def _seconds(stamp):
    return controller_status.stamp_nanoseconds(stamp) * 1e-9


def _controller_statuses(graph):
    """Return (stamp [s], values) of every controller DiagnosticStatus published so far."""
    out = []
    for msg in graph.messages(names.TOPIC_DIAGNOSTICS):
        for status in msg.status:
            if status.name == controller_status.CONTROLLER_DIAGNOSTIC:
                out.append((_seconds(msg.header.stamp),
                            {item.key: item.value for item in status.values}))
    return out


def _status_reports(graph):
    """Return (stamp [s], ControllerStatus) of every controller status published so far."""
    return [(_seconds(msg.header.stamp), msg)
            for msg in graph.messages('/' + names.TOPIC_CONTROLLER_STATUS)]


def _lengths(graph):
    return np.array(graph.last('/' + names.TOPIC_JOINT_STATES).position)


def _pose(graph):
    msg = graph.last('/' + names.TOPIC_POSE).pose
    return np.array([msg.x, msg.y, msg.z, msg.psi, msg.theta])


def _trajectory_msg(graph, node, lengths_offset=0.0, age=0.0, joint_names=None,
                    start_offset=0.0):
    """Return a checked move from the current FK pose (+ x offset) to OTHER, ``age`` s old."""
    start = _pose(graph) + np.array([start_offset, 0.0, 0.0, 0.0, 0.0])
    trajectory = goal_check.plan_checked_move(
        start, goal_check.GoalRequest(pose=OTHER), load_robot_params())
    stamp_ns = node.get_clock().now().nanoseconds - int(round(age * 1e9))
    stamp = node.get_clock().now().to_msg()
    stamp.sec, stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg = planning_conversions.cable_trajectory_msg(trajectory, stamp)
    if lengths_offset:
        for point in msg.points:
            point.positions[3] += lengths_offset
    if joint_names is not None:
        msg.joint_names = joint_names
    return msg


@pytest.fixture
def stack(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True, history_depth=400) as graph:
        nodes = node_graph.start_stack(graph)
        graph.advance(0.2)    # engage and settle at the start pose
        yield graph, nodes


@pytest.mark.parametrize('case, refusal, text', [
    ('off_start', TrajectoryRefusal.DOES_NOT_FIT, 'away from the hold set point on cable'),
    ('fits_no_pose', TrajectoryRefusal.DOES_NOT_FIT, 'fit no pose'),
    ('stale', TrajectoryRefusal.STALE, 'trajectory_max_age'),
    ('malformed', TrajectoryRefusal.MALFORMED, 'lacks joints'),
])
def test_controller_publishes_a_refusal_at_once(stack, case, refusal, text):
    from cdpr_common.ros_graph import qos_profile
    graph, nodes = stack
    before = _lengths(graph)
    msg = _trajectory_msg(graph, nodes['planner'],
                          start_offset=0.01 if case == 'off_start' else 0.0,
                          lengths_offset=0.01 if case == 'fits_no_pose' else 0.0,
                          age=3.0 if case == 'stale' else 0.0,
                          joint_names=['a'] * 8 if case == 'malformed' else None)
    published = len(_controller_statuses(graph))
    reported = len(_status_reports(graph))
    now = graph.now_ns * 1e-9
    graph.publish_message('/' + names.TOPIC_CABLE_TRAJECTORY, msg,
                          qos=qos_profile('trajectory'))
    # Published in the same instant, not at the next 1 Hz period.
    (stamp, values), = _controller_statuses(graph)[published:]
    assert stamp == pytest.approx(now, abs=1e-9)
    assert values[controller_status.KEY_REFUSAL] == refusal.name
    assert text in values[controller_status.KEY_REFUSED]
    assert values[controller_status.KEY_STAMP] == str(
        controller_status.stamp_nanoseconds(msg.header.stamp))
    assert values['state'] == 'HOLDING'
    # The typed status says the same, in the same instant.
    from cdpr_msgs.msg import ControllerStatus
    (stamp, report), = _status_reports(graph)[reported:]
    assert stamp == pytest.approx(now, abs=1e-9)
    assert report.refusal == int(refusal) and text in report.refusal_message
    assert controller_status.stamp_nanoseconds(report.refused_stamp) == \
        controller_status.stamp_nanoseconds(msg.header.stamp)
    assert report.state == ControllerStatus.STATE_HOLDING and not report.stop_latched
    # Nothing moves; a later periodic report still names the last refusal.
    graph.advance(1.0)
    assert nodes['controller'].controller.state.name == 'HOLDING'
    np.testing.assert_allclose(_lengths(graph), before, atol=2e-4)
    assert _controller_statuses(graph)[-1][1][controller_status.KEY_REFUSAL] == refusal.name
    assert _status_reports(graph)[-1][1].refusal == int(refusal)


def test_planner_aborts_at_once_when_the_controller_is_busy(stack):
    from cdpr_common.ros_graph import qos_profile
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = stack
    # Another client drives the controller (e.g. a trajectory file player) ...
    foreign = _trajectory_msg(graph, nodes['planner'])
    graph.publish_message('/' + names.TOPIC_CABLE_TRAJECTORY, foreign,
                          qos=qos_profile('trajectory'))
    graph.advance(0.05)
    assert nodes['controller'].controller.state.name == 'TRACKING'
    # ... so the planner's trajectory is refused: the goal ends now, not at its timeout.
    now = graph.now_ns * 1e-9
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('busy', GOAL))
    final = _final(graph, 'busy')
    assert final is not None and final.status == GoalStatus.STATUS_ABORTED
    assert final.reason == GoalStatus.REASON_BUSY == int(REFUSAL_REASONS[TrajectoryRefusal.BUSY])
    assert _seconds(final.header.stamp) == pytest.approx(now, abs=1e-9)
    assert 'BUSY' in final.message and 'state is TRACKING' in final.message
    # The foreign motion goes on undisturbed, and a later goal is not aborted by the
    # old refusal (it names another trajectory's stamp).
    graph.run_until(lambda: nodes['controller'].controller.state.name == 'HOLDING',
                    timeout=3.0)
    graph.advance(0.05)
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('after', GOAL))
    graph.run_until(lambda: _final(graph, 'after') is not None, timeout=4.0)
    assert _final(graph, 'after').status == GoalStatus.STATUS_SUCCEEDED, \
        _final(graph, 'after').message


@pytest.fixture
def planner_alone(rosless_graph_factory):
    # The test plays the controller: its joint states give the planner a pose.
    from cdpr_kinematics import inverse_kinematics
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True, history_depth=50) as graph:
        nodes = node_graph.start_stack(graph, names=('planner',))
        lengths = inverse_kinematics.cable_lengths(np.array(node_graph.START_POSE),
                                                   load_robot_params())
        graph.publish_message('/' + names.TOPIC_JOINT_STATES, conv.joint_state_msg(
            nodes['planner'].get_clock().now().to_msg(), lengths, np.zeros(8), np.zeros(8)))
        graph.advance(0.05)
        yield graph, nodes


def _controller_report(stamp, refusal, refused_stamp_ns):
    """Return a ControllerStatus of a HOLDING controller that refused a trajectory."""
    from builtin_interfaces.msg import Time
    from cdpr_msgs.msg import ControllerStatus
    sec, nanosec = divmod(refused_stamp_ns, 1_000_000_000)
    return ControllerStatus(
        header=conv.header(stamp, ''), state=ControllerStatus.STATE_HOLDING,
        last_event=ControllerStatus.EVENT_ENGAGE, last_event_cable=-1, refusal=int(refusal),
        refusal_message='the controller says why', refused_stamp=Time(sec=sec, nanosec=nanosec))


@pytest.mark.parametrize('refusal', list(TrajectoryRefusal))
def test_planner_maps_each_refusal_of_its_trajectory_to_its_reason(planner_alone, refusal):
    from cdpr_common.ros_graph import qos_profile
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = planner_alone
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('g', GOAL))
    trajectory = graph.last('/' + names.TOPIC_CABLE_TRAJECTORY)
    stamp = controller_status.stamp_nanoseconds(trajectory.header.stamp)
    clock_stamp = nodes['planner'].get_clock().now().to_msg()
    topic = '/' + names.TOPIC_CONTROLLER_STATUS
    qos = qos_profile('status')
    graph.publish_message(topic, _controller_report(clock_stamp, refusal, stamp - 1), qos=qos)
    assert _final(graph, 'g') is None                    # another trajectory's refusal
    graph.publish_message(topic, _controller_report(clock_stamp, refusal, stamp), qos=qos)
    final = _final(graph, 'g')
    assert final.status == GoalStatus.STATUS_ABORTED
    assert final.reason == int(REFUSAL_REASONS[refusal])
    assert final.message.endswith('(%s): the controller says why' % refusal.name)


def test_estop_aborts_the_goal_within_50_ms(stack):
    from cdpr_msgs.msg import GoalStatus
    from std_srvs.srv import Trigger
    graph, nodes = stack
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('moving', GOAL, duration=1.5))
    graph.advance(0.5)
    assert _final(graph, 'moving') is None
    assert nodes['controller'].controller.state.name == 'TRACKING'
    t_estop = graph.now_ns * 1e-9
    assert graph.call_service('/' + 'cdpr/estop', Trigger.Request()).success
    graph.run_until(lambda: _final(graph, 'moving') is not None, timeout=0.05)
    final = _final(graph, 'moving')
    assert final.status == GoalStatus.STATUS_ABORTED
    assert final.reason == GoalStatus.REASON_FAULT
    assert 'QUICK_STOP' in final.message and 'emergency stop' in final.message
    assert 0.0 < _seconds(final.header.stamp) - t_estop <= 0.05
    # The state change went out on /diagnostics at once, far from the 1 Hz period.
    quick = [stamp for stamp, values in _controller_statuses(graph)
             if stamp >= t_estop and values['state'] == 'QUICK_STOP']
    assert quick and quick[0] - t_estop <= 0.01
    from cdpr_msgs.msg import ControllerStatus
    typed = [(stamp, msg) for stamp, msg in _status_reports(graph)
             if stamp >= t_estop and msg.state == ControllerStatus.STATE_QUICK_STOP]
    assert typed and typed[0][0] - t_estop <= 0.01
    assert typed[0][1].last_event == ControllerStatus.EVENT_ESTOP


def test_action_goal_refused_by_the_controller_ends_with_its_reason(stack):
    from action_msgs.msg import GoalStatus as ActionStatus
    from cdpr_common.ros_graph import qos_profile
    from cdpr_msgs.action import MoveToPose
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = stack
    graph.publish_message('/' + names.TOPIC_CABLE_TRAJECTORY, _trajectory_msg(
        graph, nodes['planner']), qos=qos_profile('trajectory'))
    graph.advance(0.05)
    goal = MoveToPose.Goal()
    goal.pose.x, goal.pose.y, goal.pose.z, goal.pose.psi, goal.pose.theta = \
        (float(v) for v in GOAL)
    goal.duration = 1.0
    now = graph.now_ns
    handle = graph.send_goal('/' + names.ACTION_MOVE_TO_POSE, goal)
    assert handle.accepted
    result_future = handle.get_result_async()
    graph.run_until(result_future.done, timeout=0.01)
    assert graph.now_ns - now <= 10_000_000                       # ns: not the timeout
    result = result_future.result()
    assert result.status == ActionStatus.STATUS_ABORTED
    assert not result.result.success
    assert result.result.reason == GoalStatus.REASON_BUSY
    assert 'state is TRACKING' in result.result.message


def test_lost_feedback_during_a_motion_faults_aborts_and_logs_an_error(stack):
    from cdpr_msgs.msg import GoalStatus
    graph, nodes = stack
    graph.publish_message('/' + names.TOPIC_POSE_GOAL, _goal('moving', GOAL, duration=1.5))
    graph.advance(0.5)
    assert nodes['controller'].controller.state.name == 'TRACKING'
    nodes['sim_drive'].hardware.failure = 'plant stopped: injected by the test'
    graph.run_until(lambda: _final(graph, 'moving') is not None, timeout=0.1)
    final = _final(graph, 'moving')
    assert final.status == GoalStatus.STATUS_ABORTED
    assert final.reason == GoalStatus.REASON_FAULT
    assert nodes['controller'].controller.fault.name == 'FEEDBACK_TIMEOUT'
    errors = [r.message for r in graph.log if r.level == 'ERROR' and r.logger == 'controller']
    assert len(errors) == 1 and errors[0].startswith('FAULT FEEDBACK_TIMEOUT: '), errors
    graph.advance(0.2)                                   # logged once, not every cycle
    assert len([r for r in graph.log if r.level == 'ERROR' and r.logger == 'controller']) == 1
