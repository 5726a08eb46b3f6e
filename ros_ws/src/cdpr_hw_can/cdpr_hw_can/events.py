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
Typed fault and status events of the drive bridge, in a bounded queue.

The cyclic path never logs: it appends an :class:`Event` to an
:class:`EventQueue` that the caller drains (the node publishes them on
/diagnostics).  When the queue is full the oldest event is dropped and counted.
"""

import collections
import dataclasses
import enum


class Severity(enum.IntEnum):
    """Levels matching diagnostic_msgs/DiagnosticStatus (OK, WARN, ERROR)."""

    OK = 0
    WARN = 1
    ERROR = 2


class EventKind(enum.IntEnum):
    """What happened."""

    BOOTED = 1                # NMT + SDO configuration of a drive done
    ENABLED = 2               # all drives in OPERATION_ENABLED
    DISABLED = 3
    HEARTBEAT_LOST = 10       # heartbeat consumer timeout
    DRIVE_REBOOTED = 11       # boot-up message while running: encoder count lost
    NMT_STATE = 12            # drive left OPERATIONAL
    EMCY = 13                 # emergency frame with an error code
    EMCY_RESET = 14           # emergency frame 'error reset'
    DRIVE_FAULT = 15          # statusword reports FAULT
    FAULT_RESET_FAILED = 16   # no fault reset after the configured retries
    FAULT_CLEARED = 17
    ERROR_REGISTER = 18       # 0x1001 read by SDO after an EMCY
    BUS_OFF = 20
    BUS_ERROR_PASSIVE = 21
    BUS_ERROR_WARNING = 22
    BUS_RECOVERED = 23        # controller restarted / back to error active
    BUS_SEND_FAILED = 24
    WATCHDOG = 30             # no drive command for watchdog_cycles
    BAD_COMMAND = 31          # NaN / wrong shape torque command
    TORQUE_CLAMPED = 32
    MALFORMED_FRAME = 40      # PDO of the wrong length and the like
    STALE_FRAME = 41
    OUT_OF_ORDER_FRAME = 42
    BAD_STAMP = 43            # NaN, infinite or future timestamp of a frame
    CLOCK_STEP = 44           # the wall clock stepped back: order check resynchronised
    QUICK_STOP = 50           # the bridge commanded a quick stop
    CALIBRATED = 60
    CALIBRATION_INVALID = 61


#: Kinds that put the bridge in its safe state (quick stop of every drive).
FAULT_KINDS = frozenset((
    EventKind.HEARTBEAT_LOST, EventKind.DRIVE_REBOOTED, EventKind.NMT_STATE,
    EventKind.EMCY, EventKind.DRIVE_FAULT, EventKind.BUS_OFF, EventKind.WATCHDOG,
    EventKind.BAD_COMMAND, EventKind.BUS_SEND_FAILED, EventKind.FAULT_RESET_FAILED,
))


@dataclasses.dataclass(frozen=True)
class Event:
    """One event: kind, severity, where, when and a readable message."""

    kind: EventKind
    severity: Severity
    time: float              # bridge clock [s]
    message: str
    bus: str = ''
    node_id: int = 0
    joint: str = ''
    code: int = 0            # EMCY error code, CAN error class, ...


class EventQueue:
    """Bounded FIFO of :class:`Event` (oldest dropped when full)."""

    def __init__(self, maxlen=256):
        """Create an empty queue holding at most ``maxlen`` events."""
        self._events = collections.deque(maxlen=maxlen)
        self.dropped = 0

    def push(self, event):
        """Append an event, dropping (and counting) the oldest one if full."""
        if len(self._events) == self._events.maxlen:
            self.dropped += 1
        self._events.append(event)

    def drain(self):
        """Return and remove every queued event, oldest first."""
        events = list(self._events)
        self._events.clear()
        return events

    def __len__(self):
        """Return the number of queued events."""
        return len(self._events)
