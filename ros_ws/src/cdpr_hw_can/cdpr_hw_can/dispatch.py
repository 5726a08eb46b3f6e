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
The receive path: frames by COB-ID to their handlers, and the TPDO consumer.

:class:`Dispatcher` drains every bus without blocking and hands each frame to the
handler subscribed to its (bus, COB-ID), as ``canopen.Network.subscribe`` does
(the drive bridge subscribes TPDO1/TPDO2 to :class:`TpdoConsumer`, EMCY,
heartbeat and SDO responses to :class:`cdpr_hw_can.supervision.Supervision`).
What it refuses, counted and never decoded:

* extended (29-bit) frames, even with an id equal to a drive's COB-ID: CANopen
  CiA 301 objects are 11-bit frames (``extended``);
* remote frames and ids of no subscribed object (``unknown``);
* error frames go to the bus-state handler (``error_frames``).

:class:`TpdoConsumer` decodes the drives' TPDOs (:mod:`cdpr_hw_can.pdo`) into
per-drive lists, after a plausibility check of the frame's timestamp.  The frames
are stamped on the wall clock (python-can's ``time.time``; 0 means "not stamped"
and is not checked); a stamp must lie within
``[wall - stale_window, wall + FUTURE_STAMP_TOLERANCE]``.  Older frames are
``stale``; NaN, infinite or future stamps are ``bad_stamp``.  Each such frame is
refused on its own: it does not become the reference of the order check, so one
bad stamp costs that frame only.  A TPDO older than the previous accepted one of
the same COB-ID is ``out_of_order``, unless that previous stamp now lies ahead of
the wall clock: then the clock stepped back, the order reference is
resynchronised to the new frame and ``clock_steps`` counts it (CLOCK_STEP).
"""

import can
from cdpr_hw_can import pdo
from cdpr_hw_can.events import EventKind
from cdpr_hw_can.events import Severity

#: How far a TPDO's timestamp may lie ahead of the wall clock read at the start of
#: a drain [s]: frames stamped while the bus is drained, scheduling jitter.
FUTURE_STAMP_TOLERANCE = 0.01


class Dispatcher:
    """(bus, COB-ID) -> handler table and the non-blocking receive loop."""

    def __init__(self, buses, counters, emit, on_error_frame):
        """
        Subscribe nothing yet.

        Parameters
        ----------
        buses : dict
            Bus name -> open python-can bus, drained in this order.
        counters : dict
            Shared counters (``extended``, ``unknown``).
        emit : callable
            Event sink (:meth:`cdpr_hw_can.supervision.Supervision.event`).
        on_error_frame : callable
            ``on_error_frame(bus_name, msg)`` for every error frame.

        """
        self.buses = buses
        self.counters = counters
        self._emit = emit
        self._on_error_frame = on_error_frame
        self._rx = {}

    def subscribe(self, bus_name, cob_id, handler, k):
        """Call ``handler(k, (bus_name, cob_id), msg, wall)`` for every such 11-bit frame."""
        self._rx[(bus_name, cob_id)] = (handler, k)

    def drain(self, wall):
        """Receive every pending frame of every bus; ``wall`` [s]: wall clock of this drain."""
        rx = self._rx
        counters = self.counters
        for bus_name, bus in self.buses.items():
            recv = bus.recv
            while True:
                try:
                    msg = recv(0.0)
                except can.CanError as error:
                    self._emit(EventKind.BUS_ERROR_WARNING, Severity.WARN,
                               'receive failed on %s: %s' % (bus_name, error), throttle=True)
                    break
                if msg is None:
                    break
                if msg.is_error_frame:
                    self._on_error_frame(bus_name, msg)
                    continue
                key = (bus_name, msg.arbitration_id)
                entry = rx.get(key)
                if entry is None or msg.is_remote_frame or msg.is_extended_id:
                    # A 29-bit frame is no CANopen object, whatever its id.
                    counters['extended' if msg.is_extended_id else 'unknown'] += 1
                    continue
                entry[0](entry[1], key, msg, wall)

    def on_foreign(self, k, key, msg, wall):
        """Count a frame of another device on a shared bus (``foreign``)."""
        self.counters['foreign'] += 1


class TpdoConsumer:
    """TPDO1 (statusword, position) and TPDO2 (velocity) of n drives, checked and decoded."""

    def __init__(self, n, stale_window, counters, emit, malformed):
        """
        Prepare the per-drive lists (plain lists: element access ~10x faster than numpy's).

        Parameters
        ----------
        n : int
            Number of drives.
        stale_window : float
            Largest plausible age [s] of a TPDO at the drain.
        counters : dict
            Shared counters (``stale``, ``bad_stamp``, ``out_of_order``, ``clock_steps``).
        emit : callable
            Event sink (:meth:`cdpr_hw_can.supervision.Supervision.event`).
        malformed : callable
            ``malformed(k, message)`` for a frame of the wrong length.

        """
        self.n = n
        self.stale_window = stale_window
        self.counters = counters
        self._emit = emit
        self._malformed = malformed
        #: Statusword 0x6041, position actual value 0x6064 [increments], velocity actual
        #: value 0x606C [increments/s] of each drive, from its last accepted TPDOs.
        self.statuswords = [0] * n
        self.positions = [0] * n
        self.velocities = [0] * n
        #: True where a TPDO1 was accepted since :meth:`begin`.
        self.fresh = [False] * n
        #: True where a TPDO1 was ever accepted.
        self.seen = [False] * n
        #: Stamp [s] of the last accepted TPDO per (bus, COB-ID): the order reference.
        self.last_stamp = {}

    def begin(self):
        """Start a cycle: no TPDO1 fresh yet."""
        fresh = self.fresh
        for k in range(self.n):
            fresh[k] = False

    def accept(self, k, key, msg, wall):
        """Return True for a plausible, in-order TPDO (module docstring; others counted)."""
        ts = msg.timestamp
        last = self.last_stamp.get(key)
        if last is not None and ts < last:
            if not last > wall:
                self.counters['out_of_order'] += 1
                self._emit(EventKind.OUT_OF_ORDER_FRAME, Severity.WARN,
                           'TPDO 0x%03X older than the previous one: ignored'
                           % msg.arbitration_id, k, throttle=True)
                return False
            # The previous stamp lies ahead of the clock: the clock stepped back.
            self.counters['clock_steps'] += 1
            self._emit(EventKind.CLOCK_STEP, Severity.WARN,
                       'TPDO 0x%03X: previous stamp %.3f s ahead of the clock (clock '
                       'stepped back): order check resynchronised'
                       % (msg.arbitration_id, last - wall), k, throttle=True)
            del self.last_stamp[key]
        # One chained comparison on the hot path; False for NaN too.
        if ts and not -FUTURE_STAMP_TOLERANCE <= wall - ts <= self.stale_window:
            self._refuse_stamp(k, msg, wall)
            return False
        self.last_stamp[key] = ts
        return True

    def _refuse_stamp(self, k, msg, wall):
        age = wall - msg.timestamp
        if age > self.stale_window:
            self.counters['stale'] += 1
            self._emit(EventKind.STALE_FRAME, Severity.WARN,
                       'TPDO 0x%03X %.1f ms old: ignored'
                       % (msg.arbitration_id, 1e3 * age), k, throttle=True)
        else:       # NaN, +-inf or in the future
            self.counters['bad_stamp'] += 1
            self._emit(EventKind.BAD_STAMP, Severity.WARN,
                       'TPDO 0x%03X stamped %r, clock %r: implausible, ignored'
                       % (msg.arbitration_id, msg.timestamp, wall), k, throttle=True)

    def on_tpdo1(self, k, key, msg, wall):
        """Receive handler of COB-ID 0x180 + node id: statusword, position actual value."""
        if not self.accept(k, key, msg, wall):
            return
        data = msg.data
        if len(data) != 6:      # pdo.TPDO1_STRUCT.size
            self._wrong_length(k, msg, pdo.TPDO1_STRUCT.size)
            return
        self.statuswords[k], self.positions[k] = pdo.TPDO1_STRUCT.unpack_from(data)
        self.fresh[k] = True
        self.seen[k] = True

    def on_tpdo2(self, k, key, msg, wall):
        """Receive handler of COB-ID 0x280 + node id: velocity actual value."""
        if not self.accept(k, key, msg, wall):
            return
        data = msg.data
        if len(data) != 4:      # pdo.TPDO2_STRUCT.size
            self._wrong_length(k, msg, pdo.TPDO2_STRUCT.size)
            return
        self.velocities[k] = pdo.TPDO2_STRUCT.unpack_from(data)[0]

    def _wrong_length(self, k, msg, expected):
        self._malformed(k, 'frame 0x%03X has %d data bytes, its mapping needs %d: ignored'
                        % (msg.arbitration_id, len(msg.data), expected))
