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
"""The in-process CAN channel of the simulated drives (python-can interface cdpr_loopback)."""

import threading
import time
import uuid

import can
from cdpr_hw_can.loopback_bus import LoopbackBus
import pytest


@pytest.fixture
def channel():
    buses = []

    def open_bus(**kwargs):
        bus = can.Bus(interface='cdpr_loopback', channel=name, **kwargs)
        buses.append(bus)
        return bus
    name = 'test-%s' % uuid.uuid4().hex[:8]
    yield open_bus
    for bus in buses:
        bus.shutdown()


def frame(cob, data=b''):
    return can.Message(arbitration_id=cob, data=data, is_extended_id=False)


def test_python_can_opens_it_by_interface_name(channel):
    assert isinstance(channel(), LoopbackBus)


def test_every_other_bus_receives_each_frame_in_order_the_sender_none(channel):
    a, b, c = channel(), channel(), channel()
    for cob in (0x80, 0x201, 0x181):
        a.send(frame(cob, bytes([cob & 0xFF])))
    for bus in (b, c):
        got = [bus.recv(0.0) for _ in range(3)]
        assert [(m.arbitration_id, bytes(m.data), m.is_rx) for m in got] == [
            (0x80, b'\x80', True), (0x201, b'\x01', True), (0x181, b'\x81', True)]
        assert bus.recv(0.0) is None
    assert a.recv(0.0) is None
    own = channel(receive_own_messages=True)
    own.send(frame(0x700, b'\x05'))
    echo = own.recv(0.0)
    assert echo.arbitration_id == 0x700 and not echo.is_rx


def test_the_received_frame_is_a_copy(channel):
    a, b = channel(), channel()
    sent = frame(0x201, bytearray(b'\x01\x02'))
    a.send(sent)
    sent.data[0] = 0xFF                     # the bridge refills its preallocated frames
    sent.arbitration_id = 0x301
    got = b.recv(0.0)
    assert got.arbitration_id == 0x201 and bytes(got.data) == b'\x01\x02'
    for flag in ('is_extended_id', 'is_remote_frame', 'is_error_frame'):
        assert getattr(got, flag) is False
    a.send(can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, is_remote_frame=True,
                       dlc=4))
    got = b.recv(0.0)
    assert got.is_extended_id and got.is_remote_frame and got.dlc == 4


def test_channels_are_separate(channel):
    a = channel()
    other = can.Bus(interface='cdpr_loopback', channel='other-%s' % uuid.uuid4().hex)
    try:
        a.send(frame(0x80))
        assert other.recv(0.0) is None
    finally:
        other.shutdown()


def test_a_blocking_recv_times_out_and_wakes_on_a_frame(channel):
    a, b = channel(), channel()
    t0 = time.monotonic()
    assert b.recv(0.05) is None
    assert time.monotonic() - t0 >= 0.04
    threading.Timer(0.05, a.send, args=(frame(0x80),)).start()
    got = b.recv(5.0)
    assert got is not None and got.arbitration_id == 0x80


def test_a_notifier_receives_on_it(channel):
    a, b = channel(), channel()
    reader = can.BufferedReader()
    notifier = can.Notifier(b, [reader], timeout=0.01)
    try:
        for cob in range(0x181, 0x189):
            a.send(frame(cob))
        got = [reader.get_message(2.0) for _ in range(8)]
    finally:
        notifier.stop()
    assert [m.arbitration_id for m in got] == list(range(0x181, 0x189))


def test_a_shut_down_bus_leaves_the_channel_and_refuses_to_send(channel):
    a, b = channel(), channel()
    b.shutdown()
    a.send(frame(0x80))                     # nobody left to receive: not an error
    with pytest.raises(can.CanOperationError, match='shut down'):
        b.send(frame(0x80))
