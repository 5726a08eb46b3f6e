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
cdpr_msgs/ControllerStatus is the controller's own enums, on the wire and back.

Three sides must agree: the controller core's enums
(:mod:`cdpr_control.controller`), the message's constants (the .msg file) and
the planner's ROS-free mirror (:mod:`cdpr_common.controller_status`), as
``GoalStatus`` REASON_* and :class:`~cdpr_planning.goal_check.Reason` do.
"""

import pathlib
import re
import types

from cdpr_common import controller_status
from cdpr_common.controller_status import (ControllerReport, Event, Fault, REFUSAL_NONE, State,
                                           TrajectoryRefusal)
from cdpr_control.controller import ControllerEvent, ControllerState, FaultKind
import pytest

MSG = (pathlib.Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'cdpr_msgs' / 'msg'
       / 'ControllerStatus.msg')


def _constants(prefix):
    text = MSG.read_text()
    return {name: int(value) for name, value in
            re.findall(r'^uint8 %s_(\w+)=(\d+)' % prefix, text, re.M)}


def _members(enum_class):
    return {member.name: int(member) for member in enum_class}


def test_state_codes_are_the_controller_states():
    assert _constants('STATE') == _members(ControllerState) == _members(State)


def test_fault_codes_are_the_fault_kinds():
    assert _constants('FAULT') == _members(FaultKind) == _members(Fault)


def test_event_codes_are_the_controller_events_and_none():
    constants = _constants('EVENT')
    assert constants.pop('NONE') == Event.NONE == 255
    assert constants == _members(ControllerEvent)
    assert constants == {name: code for name, code in _members(Event).items() if name != 'NONE'}


def test_refusal_codes_are_the_trajectory_refusals_and_none():
    constants = _constants('REFUSAL')
    assert constants.pop('NONE') == REFUSAL_NONE == 0
    assert constants == _members(TrajectoryRefusal)


def test_stopped_states_are_those_from_which_only_a_reset_leads_back():
    assert controller_status.STOPPED_STATES == {State.FAULT, State.QUICK_STOP, State.IDLE}
    assert ControllerReport(State.IDLE).stopped and not ControllerReport(State.HOLDING).stopped


@pytest.fixture
def fake_controller():
    from cdpr_control.controller import EventRecord
    event = EventRecord(time=2.5, event=ControllerEvent.FAULT, previous=ControllerState.TRACKING,
                        state=ControllerState.FAULT, fault=FaultKind.TENSION_LIMIT, cable=5,
                        message='cable 5 would go slack (Eq. 59)')
    return types.SimpleNamespace(state=ControllerState.FAULT, fault=FaultKind.TENSION_LIMIT,
                                 stop_latched=False, progress=0.375, events=[event])


def test_status_message_round_trips_to_the_report(rosless, fake_controller):
    from builtin_interfaces.msg import Time
    from cdpr_control.control_conversions import controller_status_msg
    from cdpr_msgs.msg import ControllerStatus
    refused_ns = 1_700_000_000_123_456_789
    msg = controller_status_msg(Time(sec=12, nanosec=5), fake_controller,
                                (TrajectoryRefusal.DOES_NOT_FIT, 'starts 4 mm away', refused_ns))
    assert isinstance(msg, ControllerStatus)
    assert msg.state == ControllerStatus.STATE_FAULT
    assert msg.fault == ControllerStatus.FAULT_TENSION_LIMIT
    report = controller_status.report_from_msg(msg)
    assert report == ControllerReport(
        state=State.FAULT, fault=Fault.TENSION_LIMIT, stop_latched=False, progress=0.375,
        last_event=Event.FAULT, last_event_message='cable 5 would go slack (Eq. 59)',
        last_event_cable=5, refusal=int(TrajectoryRefusal.DOES_NOT_FIT),
        refusal_message='starts 4 mm away', refused_stamp_ns=refused_ns)
    assert report.stopped
    assert report.event_text() == 'FAULT: cable 5 would go slack (Eq. 59)'
    assert report.refusal_name() == 'DOES_NOT_FIT'


@pytest.mark.parametrize('with_refusal', [False, True])
def test_report_of_a_controller_is_the_report_of_its_message(rosless, fake_controller,
                                                             with_refusal):
    """The ROS-less run's report (report_of) equals what the planner decodes."""
    from builtin_interfaces.msg import Time
    from cdpr_control.control_conversions import controller_status_msg
    refusal = ((TrajectoryRefusal.BUSY, 'a trajectory runs', 7_000_000_123)
               if with_refusal else None)
    for controller in (fake_controller, types.SimpleNamespace(
            state=ControllerState.IDLE, fault=FaultKind.NONE, stop_latched=True,
            progress=1.0, events=[])):
        msg = controller_status_msg(Time(sec=3, nanosec=0), controller, refusal)
        assert controller_status.report_of(controller, refusal) == \
            controller_status.report_from_msg(msg)


def test_status_before_any_event_or_refusal(rosless):
    from builtin_interfaces.msg import Time
    from cdpr_control.control_conversions import controller_status_msg
    idle = types.SimpleNamespace(state=ControllerState.IDLE, fault=FaultKind.NONE,
                                 stop_latched=False, progress=1.0, events=[])
    report = controller_status.report_from_msg(controller_status_msg(Time(), idle))
    assert report == ControllerReport(State.IDLE)
    assert report.event_text() == 'NONE' and report.refusal_name() == 'NONE'


@pytest.mark.parametrize('field, code', [('state', 6), ('fault', 9)])
def test_unknown_codes_of_a_newer_controller_are_refused_by_name(rosless, field, code):
    from builtin_interfaces.msg import Time
    from cdpr_control.control_conversions import controller_status_msg
    holding = types.SimpleNamespace(state=ControllerState.HOLDING, fault=FaultKind.NONE,
                                    stop_latched=False, progress=1.0, events=[])
    msg = controller_status_msg(Time(), holding)
    setattr(msg, field, code)
    with pytest.raises(ValueError, match=r'ControllerStatus\.%s %d' % (field, code)):
        controller_status.report_from_msg(msg)


def test_recorded_dict_decodes_to_the_nodes_message(rosless, fake_controller, tmp_path):
    # The offline run's recording (cdpr_recording._message_dicts) and the controller node
    # (control_conversions) write the same ControllerStatus.
    from builtin_interfaces.msg import Time
    from cdpr_recording import _message_dicts as md
    from cdpr_control.control_conversions import controller_status_msg
    from cdpr_recording.mcap_recording import McapRecorder, read_messages
    from cdpr_common import names
    stamp_ns, refused_ns = 12_000_000_005, 11_500_000_000
    node_msg = controller_status_msg(Time(sec=12, nanosec=5), fake_controller,
                                     (TrajectoryRefusal.BUSY, 'tracking', refused_ns))
    event = fake_controller.events[-1]
    record = md.controller_status_dict(
        stamp_ns, fake_controller.state, fake_controller.fault, False, 0.375, event.event,
        event.message, event.cable, TrajectoryRefusal.BUSY, 'tracking', refused_ns)
    topic = '/' + names.TOPIC_CONTROLLER_STATUS
    assert md.TOPIC_TYPES[names.TOPIC_CONTROLLER_STATUS] == 'cdpr_msgs/msg/ControllerStatus'
    with McapRecorder(tmp_path / 'status.mcap') as recorder:
        recorder.add_topic(topic, md.TOPIC_TYPES[names.TOPIC_CONTROLLER_STATUS])
        recorder.write(topic, record, stamp_ns)
    (_, _, _, decoded), = list(read_messages(tmp_path / 'status.mcap'))
    assert controller_status.report_from_msg(decoded) == \
        controller_status.report_from_msg(node_msg)
    assert controller_status.stamp_nanoseconds(decoded.header.stamp) == stamp_ns


def test_loop_thread_never_waits_for_a_status_the_executor_publishes(rosless_graph_factory):
    # The state job (loop thread) only tries the status lock: while the executor holds it
    # the job publishes nothing and says so; at its next slack it publishes the new state.
    import node_graph
    from cdpr_common import names
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        from cdpr_msgs.msg import ControllerStatus
        nodes = node_graph.start_stack(graph, names=('controller',))
        graph.advance(0.1)
        node = nodes['controller']
        node.controller.estop()
        graph.advance(0.002)                   # applied at the next cycle
        assert node.controller.state is ControllerState.QUICK_STOP
        topic = '/' + names.TOPIC_CONTROLLER_STATUS
        published = len(graph.messages(topic))
        node._published_state = None           # as if the change were not sent yet
        with node._status_lock:                # the executor is publishing
            assert node._state_job() is False
        assert len(graph.messages(topic)) == published
        assert node._state_job() is True
        assert graph.messages(topic)[-1].state == ControllerStatus.STATE_QUICK_STOP
