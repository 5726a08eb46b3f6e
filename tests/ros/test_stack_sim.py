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
The simulated stack under real ROS 2, started and used as a user does.

One ``ros2 launch cdpr_bringup cdpr.launch.py sim:=true`` for the whole module;
goals by ``ros2 topic pub``, ``ros2 action send_goal`` and ``cdpr goal``, the
paper's circle, rejected goals, e-stop / stop / resume / reset, parameters, QoS,
TF and markers; the last test stops the stack with SIGINT.
"""

import re
import time

import pytest

import ros_stack
from ros_stack import (ABORTED, call_trigger, describe_status, distance, make_ready_for_goal,
                       publish_goal, REASON_FAULT, REASON_NOT_FINITE, REASON_OUT_OF_RANGE,
                       REASON_OUTSIDE_WORKSPACE, REJECTED, SUCCEEDED)

#: Processes of the simulated stack, as ros2 launch names them.
PROCESSES = ('planner_node', 'controller_node', 'imu_listener_node')


@pytest.fixture(scope='module')
def stack(launch_stack):
    return launch_stack(['sim:=true'], ros_stack.SIM_NODES)


def _final(stack, goal_id, since, timeout=60.0):
    return stack.observer.wait_final_status(goal_id, timeout, since=since)


def _pose_steady(stack, seconds=1.0):
    """Return the newest pose after ``seconds`` of watching, and the largest excursion."""
    observer = stack.observer
    before = observer.latest_pose()
    t0 = time.monotonic()
    time.sleep(seconds)
    poses = observer.poses_since(t0)
    assert poses, 'no /cdpr/pose for %g s' % seconds
    return before, max(distance(p, before) for p in poses)


# ------------------------------------------------------------------ graph
def test_every_node_comes_up(stack):
    result = stack.ros2('node', 'list', '--no-daemon', '--spin-time', '2')
    assert result.returncode == 0, result.describe()
    listed = set(result.stdout.split())
    missing = [n for n in ros_stack.SIM_NODES if n not in listed]
    assert not missing, 'nodes missing from `ros2 node list`: %s\n%s' % (
        missing, result.describe())
    output = stack.output()
    started = re.findall(r'\[INFO\] \[([a-z_]+)-\d+\]: process started', output)
    assert sorted(started) == sorted(PROCESSES), (
        'processes started by the launch: %s, expected %s (the controller process hosts '
        '/controller and /sim_drive)' % (started, PROCESSES))
    stack.wait_output(r'^\[controller_node-\d+\] .*\[sim_drive\]')


# ------------------------------------------------------------------ goals
def test_goal_by_topic_pub_converges(stack):
    make_ready_for_goal(stack)
    goal = (0.05, 0.0, 0.02, 0.0, 1.5708)
    since = publish_goal(stack, 'g1', goal, 2.0)
    ros_stack.assert_goal_succeeded(stack, 'g1', goal, since)


def test_goal_by_action_converges(stack):
    make_ready_for_goal(stack)
    goal = (-0.04, 0.03, 0.0, 0.0, 1.5708)
    since = time.monotonic()
    result = stack.ros2('action', 'send_goal', '/cdpr/move_to_pose',
                        'cdpr_msgs/action/MoveToPose',
                        '{pose: %s, duration: 2.0}' % ros_stack.pose_yaml(goal), timeout=90.0)
    assert result.returncode == 0, result.describe()
    assert 'Goal accepted' in result.stdout, result.describe()
    rows = stack.observer.statuses_of(prefix='action_', since=since)
    goal_ids = sorted({r[1] for r in rows})
    assert len(goal_ids) == 1, 'action goal ids on /cdpr/goal_status: %s' % goal_ids
    ros_stack.assert_goal_succeeded(stack, goal_ids[0], goal, since)
    assert 'Goal finished with status: SUCCEEDED' in result.stdout, result.describe()
    assert re.search(r'success:\s*true', result.stdout, re.I), result.describe()


def test_goal_by_cdpr_cli_converges(stack):
    make_ready_for_goal(stack)
    goal = (0.0, -0.03, 0.03, 0.0, 1.5708)
    since = time.monotonic()
    result = stack.cdpr('goal', *[repr(v) for v in goal], '--duration', '2.0',
                        '--timeout', '60', timeout=90.0)
    match = re.search(r'sent goal (\S+):', result.stdout)
    assert match, result.describe()
    goal_id = match.group(1)
    ros_stack.assert_goal_succeeded(stack, goal_id, goal, since)
    assert result.returncode == 0, result.describe()
    assert re.search(r'goal %s: succeeded' % re.escape(goal_id), result.stdout), \
        result.describe()


#: A wake-up this late [s] is a stall of the machine, not of the stack: the world (the
#: simulated plant) moves on under the last torque, and the PID's correction after it
#: can trip the tension guard, as it would on the robot.
STALL = 0.04


def _largest_stall(stack, since):
    """Return the largest period_error_max [s] on /diagnostics after ``since``."""
    time.sleep(1.5)      # the next full loop statistics
    values = stack.observer.diagnostics_since(since)
    return max([float(v['period_error_max']) for v in values if 'period_error_max' in v],
               default=0.0)


def _run_circle(stack):
    """Run /cdpr/run_circle; return (final status rows of both goals, timeline, since)."""
    make_ready_for_goal(stack)
    since = time.monotonic()
    ok, message, result = call_trigger(stack, '/cdpr/run_circle')
    assert ok, 'run_circle refused: %r\n%s' % (message, result.describe())
    finals = []
    for goal_id in ('circle', 'circle/circle'):
        final = _final(stack, goal_id, since, timeout=90.0)
        finals.append(final)
        if final[2] != SUCCEEDED:
            return finals, ros_stack.goal_timeline(stack, goal_id, since), since
    return finals, '', since


def test_circle_runs_through_ros(stack):
    finals, timeline, since = _run_circle(stack)
    kind = next((k for k in ('TENSION_LIMIT', 'BAD_TIME') if k in finals[-1][4]), None)
    if finals[-1][2] == ABORTED and kind:
        # The tension guard is right to trip after a stall, and a stall beyond the
        # controller's MAX_TIME_STEP is a fault (BAD_TIME); the test is about the
        # stack, so it runs the circle once more then (and says so), never otherwise.
        stall = _largest_stall(stack, since)
        # The fault is in the log with its reason, never silent.
        assert re.search(r'ERROR\].*\[controller\]: FAULT %s: ' % kind, stack.output())
        if stall >= STALL:
            print('circle aborted (%s) after a %.0f ms stall of the loop thread: once more'
                  % (kind, stall * 1e3))
            finals, timeline, since = _run_circle(stack)
    final = finals[-1]
    assert final[2] == SUCCEEDED, '%s. Timeline: %s' % (describe_status(final), timeline)
    rows = stack.observer.statuses_of(prefix='circle', since=since)
    ends = [r for r in rows if r[2] in (REJECTED, SUCCEEDED, ABORTED, ros_stack.CANCELED)]
    assert ends and all(r[2] == SUCCEEDED for r in ends), \
        'circle statuses: %s' % [describe_status(r) for r in rows]


# ------------------------------------------------------------ bad goals
@pytest.mark.parametrize('goal_id, goal, reasons', [
    ('nan_goal', (float('nan'), 0.0, 0.0, 0.0, 1.5708), (REASON_NOT_FINITE,)),
    ('outside_goal', (2.0, 0.0, 0.0, 0.0, 1.5708),
     (REASON_OUTSIDE_WORKSPACE, REASON_OUT_OF_RANGE)),
], ids=['nan', 'outside_workspace'])
def test_bad_goal_is_rejected_and_nothing_moves(stack, goal_id, goal, reasons):
    make_ready_for_goal(stack)
    observer = stack.observer
    before = ros_stack.wait_settled(stack, tolerance=2e-5, window=1.5, timeout=30.0)
    since = publish_goal(stack, goal_id, goal, 2.0)
    final = _final(stack, goal_id, since, timeout=30.0)
    assert final[2] == REJECTED and final[3] in reasons, (
        '%s; expected REJECTED with reason %s' % (describe_status(final), reasons))
    assert final[4], 'the rejection carries no message'
    rows = observer.statuses_of(goal_id)
    assert all(r[2] == REJECTED for r in rows), [describe_status(r) for r in rows]
    time.sleep(1.0)
    poses = observer.poses_since(since) + [observer.latest_pose()]
    moved = max(distance(p, before) for p in poses)
    assert moved <= 1e-4, 'the platform moved %.6f m after a rejected goal' % moved
    states = {v.get('state') for v in observer.diagnostics_since(since)}
    assert states <= {'HOLDING'}, 'controller states after the rejected goal: %s' % states


# ------------------------------------------------------ stop and e-stop
def _start_long_motion(stack, goal_id, goal=(0.06, 0.04, 0.03, 0.0, 1.5708), duration=5.0):
    since = stack.observer.send_goal(goal_id, goal, duration)
    try:
        stack.observer.wait_state('TRACKING', 30.0, since=since)
    except AssertionError as error:
        raise AssertionError('%s. Timeline: %s' % (
            error, ros_stack.goal_timeline(stack, goal_id, since))) from None
    return since


def test_estop_while_holding_then_reset(stack):
    make_ready_for_goal(stack)
    observer = stack.observer
    since = time.monotonic()
    ok, message, result = call_trigger(stack, '/cdpr/estop')
    assert ok, result.describe()
    observer.wait_state('QUICK_STOP', 10.0, since=since)
    # A goal is refused while the controller is in QUICK_STOP.
    t = observer.send_goal('goal_in_quick_stop', (0.02, 0.0, 0.0, 0.0, 1.5708), 2.0)
    final = _final(stack, 'goal_in_quick_stop', t, timeout=30.0)
    assert final[2] == REJECTED and final[3] == REASON_FAULT, describe_status(final)
    since = time.monotonic()
    ok, message, result = call_trigger(stack, '/cdpr/reset')
    assert ok, result.describe()
    observer.wait_state('HOLDING', 10.0, since=since)


def test_estop_during_motion_aborts_the_goal(stack):
    make_ready_for_goal(stack)
    observer = stack.observer
    since = _start_long_motion(stack, 'goal_estopped')
    ok, message = observer.trigger('/cdpr/estop')
    assert ok, message
    final = _final(stack, 'goal_estopped', since, timeout=30.0)
    assert final[2] == ABORTED and final[3] == REASON_FAULT, describe_status(final)
    observer.wait_state('QUICK_STOP', 10.0)
    _, excursion = _pose_steady(stack, 1.0)
    assert excursion <= 5e-3, 'the platform still moved %.4f m after the e-stop' % excursion
    t = time.monotonic()
    ok, message = observer.trigger('/cdpr/reset')
    assert ok, message
    observer.wait_state('HOLDING', 10.0, since=t)


def test_stop_latches_until_resume(stack):
    make_ready_for_goal(stack)
    observer = stack.observer
    since = _start_long_motion(stack, 'goal_stopped')
    ok, message = observer.trigger('/cdpr/stop')
    assert ok, message
    final = _final(stack, 'goal_stopped', since, timeout=30.0)
    assert final[2] == ABORTED and final[3] == REASON_FAULT, describe_status(final)
    observer.wait_for(lambda: (observer.controller_values() or {}).get('state') == 'HOLDING'
                      and observer.controller_values().get('stop_latched') == 'True',
                      20.0, 'HOLDING with the stop latched (last: %s)'
                      % observer.controller_values())
    # Latched: the next goal is refused until /cdpr/resume.
    t = observer.send_goal('goal_while_latched', (0.0, 0.0, 0.0, 0.0, 1.5708), 2.0)
    final = _final(stack, 'goal_while_latched', t, timeout=30.0)
    assert final[2] == REJECTED and final[3] == REASON_FAULT, describe_status(final)
    assert 'resume' in final[4], describe_status(final)
    ok, message, result = call_trigger(stack, '/cdpr/resume')
    assert ok, result.describe()
    observer.wait_for(lambda: (observer.controller_values() or {}).get('stop_latched')
                      == 'False', 10.0, 'the stop latch cleared (last: %s)'
                      % observer.controller_values())
    goal = (0.0, 0.0, 0.0, 0.0, 1.5708)
    t = observer.send_goal('goal_after_resume', goal, 3.0)
    ros_stack.assert_goal_succeeded(stack, 'goal_after_resume', goal, t)


# ------------------------------------------------------------ parameters
def _param_set(stack, value):
    return stack.ros2('param', 'set', '/planner', 'goal_tolerance', value,
                      '--no-daemon', '--spin-time', '1')


def test_out_of_range_parameter_is_refused(stack):
    before = stack.observer.parameter('/planner', 'goal_tolerance')
    result = _param_set(stack, '5.0')
    assert 'Setting parameter failed' in result.output, result.describe()
    assert 'Set parameter successful' not in result.output, result.describe()
    assert stack.observer.parameter('/planner', 'goal_tolerance') == before


def test_in_range_parameter_is_set(stack):
    before = stack.observer.parameter('/planner', 'goal_tolerance')
    result = _param_set(stack, '0.003')
    assert 'Set parameter successful' in result.output, result.describe()
    assert stack.observer.parameter('/planner', 'goal_tolerance') == 0.003
    assert stack.observer.set_parameter('/planner', 'goal_tolerance', before).successful


# ------------------------------------------------------------------ QoS
def _incompatibility(pub, sub):
    """Return why publisher QoS ``pub`` and subscription QoS ``sub`` do not match, or None."""
    from rclpy.qos import DurabilityPolicy, LivelinessPolicy, ReliabilityPolicy
    if pub.reliability == ReliabilityPolicy.BEST_EFFORT and \
            sub.reliability == ReliabilityPolicy.RELIABLE:
        return 'reliability: best effort offered, reliable requested'
    if pub.durability == DurabilityPolicy.VOLATILE and \
            sub.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        return 'durability: volatile offered, transient local requested'
    if sub.deadline.nanoseconds and (not pub.deadline.nanoseconds
                                     or pub.deadline.nanoseconds > sub.deadline.nanoseconds):
        return 'deadline: %s offered, %s requested' % (pub.deadline, sub.deadline)
    if pub.liveliness == LivelinessPolicy.AUTOMATIC and \
            sub.liveliness == LivelinessPolicy.MANUAL_BY_TOPIC:
        return 'liveliness: automatic offered, manual by topic requested'
    if sub.liveliness_lease_duration.nanoseconds and (
            not pub.liveliness_lease_duration.nanoseconds
            or pub.liveliness_lease_duration.nanoseconds
            > sub.liveliness_lease_duration.nanoseconds):
        return 'liveliness lease: %s offered, %s requested' % (
            pub.liveliness_lease_duration, sub.liveliness_lease_duration)
    return None


#: Publisher -> subscription pairs of the stack that must exist (topic, publisher, subscriber).
EXPECTED_PAIRS = (
    ('/cdpr/cable_trajectory', 'planner', 'controller'),
    ('/cdpr/joint_states', 'controller', 'planner'),
    ('/cdpr/controller_status', 'controller', 'planner'),
    ('/cdpr/imu', 'sim_drive', 'imu_listener'),
    ('/cdpr/pose', 'planner', 'imu_listener'),
    ('/cdpr/desired_pose', 'planner', 'imu_listener'),
)


def test_no_incompatible_qos_on_any_topic(stack):
    node = stack.observer.node
    own = node.get_name()
    problems = []
    pairs = set()
    for topic, _ in node.get_topic_names_and_types():
        publishers = [i for i in node.get_publishers_info_by_topic(topic) if i.node_name != own]
        subscriptions = node.get_subscriptions_info_by_topic(topic)
        for pub in publishers:
            for sub in subscriptions:
                pairs.add((topic, pub.node_name, sub.node_name))
                why = _incompatibility(pub.qos_profile, sub.qos_profile)
                if why:
                    problems.append('%s: %s -> %s: %s' % (topic, pub.node_name,
                                                          sub.node_name, why))
    missing = [p for p in EXPECTED_PAIRS if p not in pairs]
    assert not missing, 'pairs missing from the graph: %s (present: %s)' % (
        missing, sorted(pairs))
    assert not problems, '\n'.join(problems)
    # The same as the CLI shows it, for the latched trajectory and status and the 1 kHz
    # stream.
    for topic in ('/cdpr/cable_trajectory', '/cdpr/controller_status', '/cdpr/joint_states'):
        result = stack.ros2('topic', 'info', '-v', '--no-daemon', '--spin-time', '1', topic)
        assert result.returncode == 0, result.describe()
        blocks = result.stdout.split('Node name:')[1:]
        offered = [b for b in blocks if 'Endpoint type: PUBLISHER' in b]
        requested = [b for b in blocks if 'Endpoint type: SUBSCRIPTION' in b]
        assert offered and requested, result.describe()
        for pub in offered:
            for sub in requested:
                assert not ('Reliability: BEST_EFFORT' in pub
                            and 'Reliability: RELIABLE' in sub), result.describe()
                assert not ('Durability: VOLATILE' in pub and
                            'Durability: TRANSIENT_LOCAL' in sub), result.describe()
    output = stack.output().lower()
    assert 'incompatible qos' not in output and 'incompatible_qos' not in output, \
        [line for line in stack.output().splitlines() if 'ncompatible' in line]


def test_controller_status_is_latched_and_agrees_with_diagnostics(stack):
    # A subscriber that comes late (transient local) gets the newest status at once,
    # long before the next periodic report.
    from cdpr_msgs.msg import ControllerStatus
    make_ready_for_goal(stack)
    observer = stack.observer
    status = observer.latched_controller_status(timeout=10.0)
    assert status.state == ControllerStatus.STATE_HOLDING and not status.stop_latched, status
    assert status.fault == ControllerStatus.FAULT_NONE, status
    assert observer.wait_state('HOLDING', 10.0)['state'] == 'HOLDING'


# ------------------------------------------------------------ TF, markers
def test_tf_and_markers_are_published(stack):
    observer = stack.observer
    observer.watch_tf_and_markers()
    frames = ('cdpr_platform', 'cdpr_subplatform_1', 'cdpr_subplatform_2', 'cdpr_end_effector')

    def tree():
        with observer._lock:
            edges = dict(observer.tf_edges)
        reach = {'cdpr_base'}
        grew = True
        while grew:
            grew = False
            for parent, child in edges:
                if parent in reach and child not in reach:
                    reach.add(child)
                    grew = True
        return all(f in reach for f in frames) and ('cdpr_base', 'cdpr_platform') in edges
    try:
        observer.wait_for(tree, 20.0, 'TF cdpr_base -> %s' % ', '.join(frames))
    except AssertionError as error:   # the edges seen by then, not at the start
        with observer._lock:
            seen = sorted(observer.tf_edges)
        raise AssertionError('%s (edges seen: %s)' % (error, seen)) from None
    translation = observer.tf_edges[('cdpr_base', 'cdpr_platform')]
    pose = observer.latest_pose()
    assert distance(translation, pose) <= 2e-3, (
        'TF cdpr_base -> cdpr_platform at %s, /cdpr/pose at %s' % (translation, pose))
    arrays = observer.wait_for(lambda: [m for m in list(observer.markers) if m.markers],
                               20.0, 'a non-empty MarkerArray on /cdpr/markers')
    markers = arrays[-1].markers
    known = {'cdpr_base'} | set(frames)
    assert all(m.header.frame_id in known for m in markers), \
        sorted({m.header.frame_id for m in markers})


# ------------------------------------------------------------- shutdown
def test_sigint_stops_every_process_cleanly(stack):
    stopped = stack.stop(timeout=ros_stack.SIGINT_WAIT)
    problems = ros_stack.clean_shutdown_problems(stopped, PROCESSES)
    assert not problems, '%s\n(SIGINT to exit: %.2f s)' % ('\n'.join(problems), stopped.seconds)
