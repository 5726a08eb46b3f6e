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
``record:=true``: a rosbag2 MCAP of a goal, under real ROS 2.

``ros2 launch cdpr_bringup cdpr.launch.py sim:=true record:=true bag_dir:=<tmp>``,
one goal, SIGINT (which also closes the bag). The bag must be readable by
``ros2 bag info``, summarised by ``cdpr report <bag> --json``, and hold every
1 kHz loop cycle: ``cdpr/control_samples`` batches without a gap in
``first_cycle`` from one message to the next, at ~1000 samples/s over the recording.
"""

import json
import pathlib
import re
import time

import numpy as np
import pytest

import ros_stack
from ros_stack import publish_goal, SUCCEEDED

PROCESSES = ('planner_node', 'controller_node', 'imu_listener_node', 'ros2')
SAMPLES_TOPIC = '/cdpr/control_samples'
RECORDER = 'rosbag2_recorder'
GOAL = (0.04, -0.02, 0.02, 0.0, 1.5708)


@pytest.fixture(scope='module')
def stack(launch_stack):
    bag_dir = pathlib.Path(launch_stack.work_dir) / 'bags'
    bag_dir.mkdir()
    stack = launch_stack(['sim:=true', 'record:=true', 'bag_dir:=%s' % bag_dir],
                         ros_stack.SIM_NODES)
    stack.bag_dir = bag_dir
    node = stack.observer.node
    # Recording starts when the recorder has subscribed to the samples.
    stack.observer.wait_for(
        lambda: any(i.node_name == RECORDER
                    for i in node.get_subscriptions_info_by_topic(SAMPLES_TOPIC)),
        60.0, 'the recorder %s subscribed to %s' % (RECORDER, SAMPLES_TOPIC))
    return stack


@pytest.fixture(scope='module')
def recorded(stack):
    """Send the goal, stop the stack by SIGINT; return (Stopped, bag folder, goal status)."""
    ros_stack.make_ready_for_goal(stack)
    ros_stack.wait_steady_loop(stack)
    # Two subscribers of the goal topic: the planner and the recorder (`ros2 topic pub
    # -w 1` could match the recorder alone and the planner miss the goal).
    stack.goal_since = time.time()       # wall clock: the samples' stamps
    since = publish_goal(stack, 'rec_goal', GOAL, 2.0, wait_matching=2)
    try:
        final = stack.observer.wait_final_status('rec_goal', 60.0, since=since)
        time.sleep(1.0)    # a second of holding at the goal in the bag
    finally:
        stopped = stack.stop(timeout=ros_stack.SIGINT_WAIT)
    match = re.search(r'\[cdpr\] recording to (\S+)', stopped.output)
    assert match, 'no "[cdpr] recording to" in the launch output'
    return stopped, pathlib.Path(match.group(1)), final


def _mcap_file(bag):
    files = sorted(bag.glob('*.mcap'))
    contents = sorted(p.name for p in bag.iterdir()) if bag.is_dir() else 'missing'
    assert files, 'no .mcap in %s (contents: %s)' % (bag, contents)
    return files[0]


def test_goal_is_recorded_and_succeeds(recorded):
    _, _, final = recorded
    assert final[2] == SUCCEEDED, ros_stack.describe_status(final)


def test_sigint_stops_every_process_cleanly(recorded):
    stopped, _, _ = recorded
    problems = ros_stack.clean_shutdown_problems(stopped, PROCESSES)
    assert not problems, '%s\n(SIGINT to exit: %.2f s)' % ('\n'.join(problems), stopped.seconds)
    lowered = stopped.output.lower()
    assert 'incompatible qos' not in lowered, \
        [line for line in stopped.output.splitlines() if 'ncompatible' in line]


def test_ros2_bag_info_reads_the_bag(stack, recorded):
    _, bag, _ = recorded
    _mcap_file(bag)
    result = ros_stack.run(['ros2', 'bag', 'info', str(bag)], stack.env, timeout=60.0)
    assert result.returncode == 0, result.describe()
    assert re.search(r'Storage id:\s*mcap', result.stdout), result.describe()
    match = re.search(r'Topic: %s \| Type: cdpr_msgs/msg/ControlSamples \| Count: (\d+)'
                      % re.escape(SAMPLES_TOPIC), result.stdout)
    assert match and int(match.group(1)) > 0, result.describe()
    for topic in ('/cdpr/pose', '/cdpr/goal_status', '/cdpr/cable_trajectory', '/diagnostics'):
        assert 'Topic: %s |' % topic in result.stdout, '%s not in the bag:\n%s' % (
            topic, result.stdout)


def test_cdpr_report_summarises_the_bag(stack, recorded):
    _, bag, _ = recorded
    result = stack.cdpr('report', str(bag), '--json', timeout=180.0)
    assert result.returncode == 0, result.describe()
    summary = json.loads(result.stdout)
    assert summary['joint_source'].lstrip('/') == SAMPLES_TOPIC.lstrip('/'), summary
    # The goal's statuses as the stack published them (whatever the outcome).
    _, _, final = recorded
    assert [s['status'] for s in summary['goal_statuses'] if s['goal_id'] == 'rec_goal'][-1:] \
        == [final[2]], (summary['goal_statuses'], ros_stack.describe_status(final))
    # The report reads the 1 kHz ControlSamples, not the 100 Hz joint_states: more
    # than 3 times 100 samples per second (the loop's own rate, which late wake-ups
    # of a shared VM lower by its overruns, is a figure of bench-ros, not asserted).
    rate = summary['samples_joint_states'] / summary['duration_s']
    assert rate > 300.0, (
        '%d samples over the %.3f s of the motion: %.1f per second, not the loop cycles'
        % (summary['samples_joint_states'], summary['duration_s'], rate))
    assert summary['max_cable_length_error_m'] is not None, summary


def test_control_samples_hold_every_loop_cycle(stack, recorded):
    from mcap.reader import make_reader
    from mcap_ros2.reader import read_ros2_messages
    _, bag, _ = recorded
    path = _mcap_file(bag)
    batches = []
    controller = {}
    for message in read_ros2_messages(str(path), topics=[SAMPLES_TOPIC, '/diagnostics']):
        msg = message.ros_msg
        if message.channel.topic == '/diagnostics':
            for status in msg.status:
                if status.name == ros_stack.CONTROLLER_DIAGNOSTIC:
                    controller = {kv.key: kv.value for kv in status.values}
            continue
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        batches.append((int(msg.first_cycle), len(msg.time), int(msg.dropped), stamp,
                        list(msg.time), len(msg.position), len(msg.command), len(msg.mode),
                        len(msg.state)))
    assert len(batches) >= 100, 'only %d ControlSamples messages in the bag' % len(batches)
    batches.sort()
    gaps, bad = [], []
    for (c0, n0, *_), (c1, *_) in zip(batches, batches[1:]):
        if c1 != c0 + n0:
            gaps.append('first_cycle %d + %d samples -> next first_cycle %d' % (c0, n0, c1))
    for cycle, n, dropped, _, _, n_pos, n_cmd, n_mode, n_state in batches:
        if dropped or n == 0 or n_pos != 8 * n or n_cmd != 8 * n or n_mode != n or n_state != n:
            bad.append('cycle %d: %d samples, dropped %d, %d positions, %d commands, %d modes, '
                       '%d states' % (cycle, n, dropped, n_pos, n_cmd, n_mode, n_state))
    assert not gaps, '%d gaps between batches, e.g. %s' % (len(gaps), gaps[:5])
    assert not bad, '%d malformed batches, e.g. %s' % (len(bad), bad[:5])
    first, last = batches[0], batches[-1]
    span = (last[3] + last[4][-1]) - (first[3] + first[4][0])
    # Every cycle from the goal on (the stack's start-up, with every process loading
    # its kernels at once, is not what the rate is about; its cycles are in the bag).
    steady = [b for b in batches if b[3] >= stack.goal_since]
    assert steady, 'no samples after the goal'
    cycles = steady[-1][0] + steady[-1][1] - steady[0][0]
    steady_span = (steady[-1][3] + steady[-1][4][-1]) - (steady[0][3] + steady[0][4][0])
    assert steady_span > 0 and cycles > 0
    # Every sample is a cycle on the loop's grid of 1 ms deadlines: within a batch the
    # times step by whole periods (one, or more where the loop skipped periods after
    # an overrun). How many were skipped depends on the machine (a shared VM wakes
    # the thread late): a figure, printed, not asserted (bench-ros measures it).
    off_grid, skipped = [], 0
    for _, n, _, _, times, *_ in steady:
        steps = np.diff(np.asarray(times)) / 1e-3
        whole = np.round(steps)
        if np.any(whole < 1.0) or np.any(np.abs(steps - whole) > 1e-3):
            off_grid.append(times[:3])
        skipped += int(np.sum(whole - 1.0))
    assert not off_grid, 'sample times off the 1 ms grid, e.g. %s' % off_grid[:3]
    print('%d cycles over %.3f s (%.1f per second), %d periods skipped in the batches; the '
          'loop reported %s cycles, %s overruns' % (
              cycles, steady_span, cycles / steady_span, skipped, controller.get('cycles'),
              controller.get('overruns')))
    # The samples cover the recording (every topic's messages), but for a batch or so at
    # either end.
    with open(path, 'rb') as stream:
        statistics = make_reader(stream).get_summary().statistics
    recording = (statistics.message_end_time - statistics.message_start_time) * 1e-9
    assert span >= recording - 1.0, (
        'the samples cover %.3f s of a %.3f s recording' % (span, recording))
