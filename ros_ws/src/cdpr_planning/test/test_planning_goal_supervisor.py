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
"""Tests of the ROS-free goal supervisor: one motion at a time, ended by the controller."""

import pathlib
import re
import threading

from cdpr_common.controller_status import (ControllerReport, Event, REFUSAL_REASONS, State,
                                           TrajectoryRefusal)
from cdpr_planning.goal_check import GoalRejected, GoalRequest, Reason
from cdpr_planning.goal_supervisor import GoalSupervisor, Status
import numpy as np
import pytest

GOAL_STATUS = pathlib.Path(__file__).resolve().parents[2] / 'cdpr_msgs' / 'msg' / 'GoalStatus.msg'
START = (0.0, 0.0, 0.1, 0.0, 0.5 * np.pi)
GOAL = (0.05, -0.02, 0.12, 0.1, 1.5)
HOLDING = ControllerReport(State.HOLDING, last_event=Event.ENGAGE)
TRACKING = ControllerReport(State.TRACKING, last_event=Event.START)
S = 1_000_000_000   # ns per s


class Line:
    """A straight motion sampled at ``rate``: the fields the supervisor reads."""

    def __init__(self, start, goal, duration=1.0, rate=100.0):
        n = int(round(duration * rate)) + 1
        s = np.linspace(0.0, 1.0, n)[:, None]
        self.q = (1.0 - s) * np.asarray(start, float) + s * np.asarray(goal, float)
        self.rate, self.duration = rate, duration

    def __len__(self):
        return len(self.q)


class World:
    """The supervisor's ports, recorded; a clock the test advances."""

    def __init__(self, **options):
        self.now_ns = 10 * S
        self.pose = np.array(START)
        self.statuses = []        # (goal id, status, reason, message)
        self.trajectories = []    # (trajectory, stamp [ns])
        self.ended = []           # (goal id, status, context)
        self.watching = []
        self.plan_hook = None
        kwargs = {'goal_tolerance': 0.002, 'settle_time': 0.5, 'start_timeout': 2.0}
        kwargs.update(options)
        self.supervisor = GoalSupervisor(
            clock=lambda: self.now_ns, current_pose=lambda: self.pose, plan=self.plan,
            publish_status=lambda *row: self.statuses.append(row),
            publish_trajectory=lambda traj, stamp: self.trajectories.append((traj, stamp)),
            finished=lambda m, status, reason, msg: self.ended.append(
                (m.goal_id, status, m.context)),
            watch=self.watching.append, **kwargs)

    def plan(self, pose, request):
        if self.plan_hook is not None:
            self.plan_hook(pose, request)
        return Line(pose, request.pose)

    def advance(self, seconds):
        self.now_ns += int(round(seconds * S))

    def final(self, goal_id):
        rows = [row for row in self.statuses if row[0] == goal_id and row[1] in (
            Status.REJECTED, Status.SUCCEEDED, Status.ABORTED, Status.CANCELED)]
        return rows[-1] if rows else None


@pytest.fixture
def world():
    return World()


def test_status_codes_mirror_the_goal_status_message():
    constants = dict(re.findall(r'^uint8 STATUS_(\w+)=(\d+)', GOAL_STATUS.read_text(), re.M))
    assert {name: int(value) for name, value in constants.items()} == {
        status.name: int(status) for status in Status}


def test_goal_runs_and_succeeds_once_the_controller_holds_at_the_goal(world):
    sup = world.supervisor
    sup.controller_status(HOLDING)
    motion = sup.submit('g', GoalRequest(pose=GOAL), context='handle')
    assert [row[:2] for row in world.statuses] == [('g', Status.ACCEPTED), ('g', Status.EXECUTING)]
    (trajectory, stamp), = world.trajectories
    assert stamp == world.now_ns == motion.stamp_ns and motion.start == world.now_ns * 1e-9
    np.testing.assert_allclose(trajectory.q[-1], GOAL)
    assert world.watching[-1] is True and sup.active
    sup.controller_status(TRACKING)
    world.advance(0.5)
    np.testing.assert_allclose(motion.desired_pose(world.now_ns * 1e-9),
                               0.5 * (np.array(START) + GOAL), atol=1e-12)
    assert motion.progress(world.now_ns * 1e-9) == pytest.approx(0.5)
    world.advance(0.6)              # past the planned end, still tracking: not judged yet
    world.pose = np.array(GOAL) + [0.001, 0.0, 0.0, 0.0, 0.0]
    sup.tick()
    assert world.final('g') is None
    sup.controller_status(HOLDING)
    sup.tick()
    goal_id, status, reason, message = world.final('g')
    assert (status, reason) == (Status.SUCCEEDED, Reason.NONE) and '0.001 m' in message
    assert world.ended == [('g', Status.SUCCEEDED, 'handle')]
    assert world.watching[-1] is False and not sup.active and sup.motion is None


def test_second_goal_while_the_first_is_planned_is_rejected_busy(world):
    # Two threads: A is inside its planning (held there by the hook) when B arrives.
    sup = world.supervisor
    inside, release = threading.Event(), threading.Event()
    outcome = {}

    def hold_first(pose, request):
        if request.pose == GOAL:
            inside.set()
            assert release.wait(30.0)

    world.plan_hook = hold_first

    def first():
        outcome['a'] = sup.submit('a', GoalRequest(pose=GOAL))

    thread = threading.Thread(target=first)
    thread.start()
    assert inside.wait(30.0)
    assert sup.active and sup.motion is None
    with pytest.raises(GoalRejected) as rejected:
        sup.submit('b', GoalRequest(pose=START))
    release.set()
    thread.join(30.0)
    assert not thread.is_alive()
    assert rejected.value.reason is Reason.BUSY and "'a' is being planned" in str(rejected.value)
    assert len(world.trajectories) == 1 and sup.motion is outcome['a']
    assert [row[:2] for row in world.statuses] == [('a', Status.ACCEPTED), ('a', Status.EXECUTING)]
    with pytest.raises(GoalRejected, match="motion 'a' still running"):
        sup.submit('c', GoalRequest(pose=START))


def test_many_threads_at_once_start_exactly_one_motion(world):
    sup = world.supervisor
    barrier = threading.Barrier(8)
    outcomes = []

    def submit(k):
        barrier.wait(30.0)
        try:
            outcomes.append(sup.submit('g%d' % k, GoalRequest(pose=GOAL)))
        except GoalRejected as rejection:
            outcomes.append(rejection.reason)

    threads = [threading.Thread(target=submit, args=(k,)) for k in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(30.0)
    assert len(world.trajectories) == 1
    assert sum(1 for outcome in outcomes if outcome is Reason.BUSY) == 7


@pytest.mark.parametrize('report, reason, text', [
    (ControllerReport(State.FAULT), Reason.FAULT, 'controller is FAULT: call /cdpr/reset'),
    (ControllerReport(State.IDLE), Reason.FAULT, 'controller is IDLE'),
    (ControllerReport(State.HOLDING, stop_latched=True), Reason.FAULT, '/cdpr/resume first'),
])
def test_goal_is_rejected_while_the_controller_cannot_run_it(world, report, reason, text):
    world.supervisor.controller_status(report)
    with pytest.raises(GoalRejected, match=text) as rejected:
        world.supervisor.submit('g', GoalRequest(pose=GOAL))
    assert rejected.value.reason is reason
    assert not world.trajectories and not world.statuses and not world.supervisor.active


def test_no_pose_and_planning_errors_reject_and_free_the_slot(world):
    sup = world.supervisor
    world.pose = None
    with pytest.raises(GoalRejected, match='no pose yet') as rejected:
        sup.submit('g', GoalRequest(pose=GOAL))
    assert rejected.value.reason is Reason.NOT_HOMED
    world.pose = np.array(START)

    def fail(pose, request):
        raise ValueError('point_to_point: duration too short')

    world.plan_hook = fail
    with pytest.raises(GoalRejected, match='duration too short') as rejected:
        sup.submit('g', GoalRequest(pose=GOAL))
    assert rejected.value.reason is Reason.OUT_OF_RANGE and not sup.active
    world.plan_hook = None
    sup.submit('h', GoalRequest(pose=GOAL))         # the slot was released
    assert len(world.trajectories) == 1


def test_fault_reported_during_the_planning_rejects_the_goal(world):
    sup = world.supervisor

    def fault_meanwhile(pose, request):
        sup.controller_status(ControllerReport(State.QUICK_STOP, last_event=Event.ESTOP))

    world.plan_hook = fault_meanwhile
    with pytest.raises(GoalRejected, match='QUICK_STOP') as rejected:
        sup.submit('g', GoalRequest(pose=GOAL))
    assert rejected.value.reason is Reason.FAULT
    assert not world.trajectories and not sup.active


@pytest.mark.parametrize('refusal', list(TrajectoryRefusal))
def test_refusal_of_its_own_trajectory_aborts_with_the_mapped_reason(world, refusal):
    sup = world.supervisor
    motion = sup.submit('g', GoalRequest(pose=GOAL))
    other = ControllerReport(State.HOLDING, refusal=int(refusal), refusal_message='why',
                             refused_stamp_ns=motion.stamp_ns - 1)
    sup.controller_status(other)
    assert world.final('g') is None                # another trajectory's refusal
    sup.controller_status(ControllerReport(State.HOLDING, refusal=int(refusal),
                                           refusal_message='why',
                                           refused_stamp_ns=motion.stamp_ns))
    _, status, reason, message = world.final('g')
    assert status == Status.ABORTED and reason is REFUSAL_REASONS[refusal]
    assert message == 'controller refused the trajectory (%s): why' % refusal.name


def test_controller_that_stops_or_is_stopped_aborts_the_motion(world):
    sup = world.supervisor
    sup.submit('g', GoalRequest(pose=GOAL))
    sup.controller_status(TRACKING)
    sup.controller_status(ControllerReport(State.QUICK_STOP, last_event=Event.ESTOP,
                                           last_event_message='emergency stop requested'))
    _, status, reason, message = world.final('g')
    assert (status, reason) == (Status.ABORTED, Reason.FAULT)
    assert message == ('controller is QUICK_STOP (fault NONE, last event ESTOP: emergency '
                       'stop requested)')
    sup.controller_status(HOLDING)
    sup.submit('h', GoalRequest(pose=GOAL))
    sup.controller_status(ControllerReport(State.STOPPING, stop_latched=True))
    _, status, reason, message = world.final('h')
    assert (status, reason) == (Status.ABORTED, Reason.FAULT) and '/cdpr/resume' in message


def test_motion_still_tracked_after_start_timeout_is_aborted(world):
    sup = world.supervisor
    sup.submit('g', GoalRequest(pose=GOAL))
    sup.controller_status(TRACKING)
    world.advance(1.0 + 1.99)
    sup.tick()
    assert world.final('g') is None
    world.advance(0.02)
    sup.tick()
    _, status, reason, message = world.final('g')
    assert (status, reason) == (Status.ABORTED, Reason.TIMEOUT)
    assert 'start_timeout 2 s' in message


def test_goal_missed_by_more_than_the_tolerance_aborts_after_settle_time(world):
    sup = world.supervisor
    sup.submit('g', GoalRequest(pose=GOAL))
    sup.controller_status(HOLDING)
    world.pose = np.array(GOAL) + [0.0, 0.003, 0.0, 0.0, 0.0]
    world.advance(1.0)
    sup.tick()                                     # settling starts now
    world.advance(0.49)
    sup.tick()
    assert world.final('g') is None
    world.advance(0.02)
    sup.tick()
    _, status, reason, message = world.final('g')
    assert (status, reason) == (Status.ABORTED, Reason.TIMEOUT)
    assert message == 'final position error 0.003 m > tolerance 0.002 m'


def test_follow_up_starts_after_settle_time_and_not_after_a_stop(world):
    sup = world.supervisor
    loop = Line(GOAL, START, duration=2.0)
    sup.submit('circle', GoalRequest(pose=GOAL), follow_up=loop, announce=False)
    assert [row[:2] for row in world.statuses] == [('circle', Status.EXECUTING)]
    world.pose = np.array(GOAL)
    world.advance(1.0)
    sup.tick()
    assert world.final('circle')[1] == Status.SUCCEEDED
    assert sup.active and sup.motion is None and world.watching[-1] is True
    with pytest.raises(GoalRejected, match="'circle/circle' is about to start"):
        sup.submit('g', GoalRequest(pose=START))
    world.advance(0.49)
    sup.tick()
    assert len(world.trajectories) == 1
    world.advance(0.02)
    sup.tick()
    assert world.trajectories[-1][0] is loop
    assert world.statuses[-1][:2] == ('circle/circle', Status.EXECUTING)
    # The same again, but the controller is stopped while the follow-up waits.
    world2 = World()
    world2.supervisor.submit('circle', GoalRequest(pose=GOAL), follow_up=loop)
    world2.pose = np.array(GOAL)
    world2.advance(1.0)
    world2.supervisor.tick()
    world2.supervisor.controller_status(ControllerReport(State.HOLDING, stop_latched=True))
    _, status, reason, message = world2.final('circle/circle')
    assert (status, reason) == (Status.ABORTED, Reason.FAULT)
    assert message == 'not started: the controller is HOLDING (stopped)'
    assert not world2.supervisor.active and world2.watching[-1] is False


def test_cancel_ends_only_the_running_motion(world):
    sup = world.supervisor
    first = sup.submit('g', GoalRequest(pose=GOAL), context='handle')
    assert sup.cancel(first, 'canceled by the user')
    assert world.final('g')[1:] == (Status.CANCELED, Reason.NONE, 'canceled by the user')
    assert world.ended == [('g', Status.CANCELED, 'handle')]
    assert not sup.cancel(first, 'again')           # already over
    sup.submit('h', GoalRequest(pose=GOAL))
    assert not sup.cancel(first, 'old handle')      # not the running motion
    assert sup.motion.goal_id == 'h'


def test_abort_ends_the_running_motion_with_its_reason(world):
    sup = world.supervisor
    assert not sup.abort(Reason.FAULT, 'nothing runs')          # no motion: no status
    assert world.statuses == []
    sup.submit('g', GoalRequest(pose=GOAL), context='handle')
    assert sup.abort(Reason.TIMEOUT, 'the run ended')
    assert world.final('g')[1:] == (Status.ABORTED, Reason.TIMEOUT, 'the run ended')
    assert world.ended == [('g', Status.ABORTED, 'handle')]
    assert sup.motion is None and not sup.active
    assert not sup.abort(Reason.FAULT, 'again')


@pytest.mark.parametrize('option, value', [
    ('goal_tolerance', 0.0), ('goal_tolerance', float('nan')), ('settle_time', -0.1),
    ('start_timeout', 0.0), ('start_timeout', float('inf')),
])
def test_bad_options_are_refused_by_name(option, value):
    with pytest.raises(ValueError, match=option):
        World(**{option: value})
