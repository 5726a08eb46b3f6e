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
An in-process CAN channel for the simulated drives: python-can interface ``cdpr_loopback``.

The "simulated over CAN" mode (``simulate_drives``) puts the drive bridge and eight
simulated CiA 402 drives on private channels of one process, and the control loop
thread carries both sides of every frame: about 12 frames out (8 RPDOs, 4 SYNCs) and
16 back (TPDOs) per 1 kHz cycle. python-can's ``virtual`` interface is made for tests
across threads: every send deep-copies the frame for each receiver and passes it
through a ``queue.Queue`` (a lock and a condition); on this 2-core machine that was
about 30 us per frame sent and received, about half of the simulated cycle, and the
loop missed 60 % of its deadlines under load (the CAN path simulated, 2026-12-18;
``benchmarks/bench_can.py`` times both interfaces).

:class:`LoopbackBus` is the same channel semantics (every other bus on the channel
receives each frame, in order; the sender does not, unless ``receive_own_messages``)
with a cheap copy of the frame (a new :class:`can.Message` of the same fields, the
payload copied: the bridge fills preallocated messages again in the next cycle) and
a :class:`collections.deque` per receiver. ``recv`` with a timeout blocks on an event,
so that a :class:`can.Notifier` works on it too. It is registered in python-can's
entry-point group ``can.interface`` (setup.py), so ``can.Bus(interface='cdpr_loopback',
channel=...)`` opens it like any other interface. Not a model of bus timing or
arbitration: frames arrive at once, as on ``virtual``.
"""

import collections
import threading
import time

import can

#: Channel name -> the receive queues of the buses open on it.
_CHANNELS = {}
_CHANNELS_LOCK = threading.Lock()


class LoopbackBus(can.BusABC):
    """One bus on an in-process channel (module docstring)."""

    def __init__(self, channel='cdpr_loopback', receive_own_messages=False, **kwargs):
        """Join ``channel`` (created with its first bus)."""
        super().__init__(channel=channel, **kwargs)
        self.channel_info = 'cdpr loopback channel %r' % (channel,)
        self.channel_id = channel
        self.receive_own_messages = bool(receive_own_messages)
        self._queue = collections.deque()
        self._arrived = threading.Event()
        self._open = True
        with _CHANNELS_LOCK:
            self._peers = _CHANNELS.setdefault(channel, [])
            self._peers.append(self)

    def _check_open(self):
        if not self._open:
            raise can.CanOperationError('cdpr_loopback bus %r is shut down'
                                        % (self.channel_id,))

    def send(self, msg, timeout=None):
        """Deliver a copy of ``msg`` to every other bus of the channel (never blocks)."""
        self._check_open()
        now = time.time()
        data = bytes(msg.data)
        for peer in tuple(self._peers):
            if peer is self and not self.receive_own_messages:
                continue
            peer._queue.append(can.Message(
                timestamp=now, arbitration_id=msg.arbitration_id,
                is_extended_id=msg.is_extended_id, is_remote_frame=msg.is_remote_frame,
                is_error_frame=msg.is_error_frame, dlc=msg.dlc, data=data,
                is_fd=msg.is_fd, bitrate_switch=msg.bitrate_switch,
                error_state_indicator=msg.error_state_indicator,
                channel=self.channel_id, is_rx=peer is not self, check=False))
            if not peer._arrived.is_set():    # (a receiver clears it before it waits)
                peer._arrived.set()

    def _recv_internal(self, timeout):
        self._check_open()
        queue = self._queue
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            try:
                return queue.popleft(), False
            except IndexError:
                pass
            if timeout is not None and timeout <= 0.0:
                return None, False
            # Clear, look again, then wait: a frame sent in between sets the event.
            self._arrived.clear()
            if queue:
                continue
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0.0:
                return None, False
            self._arrived.wait(remaining)
            if not self._open:
                return None, False

    def shutdown(self):
        """Leave the channel (the channel goes with its last bus)."""
        super().shutdown()
        if self._open:
            self._open = False
            self._arrived.set()
            with _CHANNELS_LOCK:
                self._peers.remove(self)
                if not self._peers:
                    _CHANNELS.pop(self.channel_id, None)
