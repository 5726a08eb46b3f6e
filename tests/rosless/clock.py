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
Time, Duration and Clock of the fake rclpy (``rclpy.time/duration/clock``).

Every clock reads the simulated time of the active :class:`rosless.graph.Graph`
(ROS_TIME, SYSTEM_TIME and STEADY_TIME alike): time moves only when the test
calls ``graph.advance(dt)``.
"""

import enum

from . import runtime

S_TO_NS = 1000 * 1000 * 1000


class ClockType(enum.IntEnum):
    """rcl clock types (``rclpy.clock_type.ClockType``)."""

    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


def _check_int(name, value):
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError('%s must be an int, got %s' % (name, type(value).__name__))


class Duration:
    """A span of time in integer nanoseconds (``rclpy.duration.Duration``)."""

    def __init__(self, *, seconds=0, nanoseconds=0):
        total = int(seconds * S_TO_NS) + int(nanoseconds)
        if not -2 ** 63 <= total < 2 ** 63:
            raise OverflowError('Total nanoseconds value is too large to store in C duration')
        self._nanoseconds = total

    @property
    def nanoseconds(self):
        """Total duration [ns] (int)."""
        return self._nanoseconds

    def to_msg(self):
        """Return a builtin_interfaces/Duration message."""
        cls = runtime.message_class('builtin_interfaces/msg/Duration')
        seconds, nanoseconds = divmod(self._nanoseconds, S_TO_NS)
        return cls(sec=seconds, nanosec=nanoseconds)

    @classmethod
    def from_msg(cls, msg):
        """Build from a builtin_interfaces/Duration message."""
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec)

    def __eq__(self, other):
        """Compare with another Duration."""
        if not isinstance(other, Duration):
            raise TypeError("Can't compare duration with object of type: ", type(other))
        return self._nanoseconds == other._nanoseconds

    def __lt__(self, other):
        """Order durations."""
        if not isinstance(other, Duration):
            return NotImplemented
        return self._nanoseconds < other._nanoseconds

    def __le__(self, other):
        """Order durations."""
        return self == other or self < other

    def __hash__(self):
        """Hash by nanoseconds."""
        return hash(self._nanoseconds)

    def __repr__(self):
        """Show nanoseconds."""
        return 'Duration(nanoseconds=%d)' % self._nanoseconds


class Time:
    """A point in time in integer nanoseconds (``rclpy.time.Time``)."""

    def __init__(self, *, seconds=0, nanoseconds=0, clock_type=ClockType.SYSTEM_TIME):
        if seconds < 0 or nanoseconds < 0:
            raise ValueError('Seconds and nanoseconds value must not be negative')
        self._nanoseconds = int(seconds * S_TO_NS) + int(nanoseconds)
        self._clock_type = ClockType(clock_type)

    @property
    def nanoseconds(self):
        """Time since the clock's epoch [ns] (int)."""
        return self._nanoseconds

    @property
    def clock_type(self):
        """Clock type of this time."""
        return self._clock_type

    def seconds_nanoseconds(self):
        """Return ``(seconds, nanoseconds)`` integers."""
        return divmod(self._nanoseconds, S_TO_NS)

    def to_msg(self):
        """Return a builtin_interfaces/Time message."""
        cls = runtime.message_class('builtin_interfaces/msg/Time')
        seconds, nanoseconds = self.seconds_nanoseconds()
        return cls(sec=seconds, nanosec=nanoseconds)

    @classmethod
    def from_msg(cls, msg, clock_type=ClockType.ROS_TIME):
        """Build from a builtin_interfaces/Time message."""
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec, clock_type=clock_type)

    def __add__(self, other):
        """Time + Duration."""
        if not isinstance(other, Duration):
            return NotImplemented
        return Time(nanoseconds=self._nanoseconds + other.nanoseconds,
                    clock_type=self._clock_type)

    __radd__ = __add__

    def __sub__(self, other):
        """Time - Time -> Duration, Time - Duration -> Time."""
        if isinstance(other, Time):
            if other.clock_type != self._clock_type:
                raise TypeError("Can't subtract times with different clock types")
            return Duration(nanoseconds=self._nanoseconds - other.nanoseconds)
        if isinstance(other, Duration):
            return Time(nanoseconds=self._nanoseconds - other.nanoseconds,
                        clock_type=self._clock_type)
        return NotImplemented

    def _check(self, other):
        if not isinstance(other, Time):
            raise TypeError("Can't compare time with object of type: ", type(other))
        if other.clock_type != self._clock_type:
            raise TypeError("Can't compare times with different clock types")

    def __eq__(self, other):
        """Compare times of the same clock type."""
        self._check(other)
        return self._nanoseconds == other.nanoseconds

    def __lt__(self, other):
        """Order times of the same clock type."""
        self._check(other)
        return self._nanoseconds < other.nanoseconds

    def __le__(self, other):
        """Order times of the same clock type."""
        self._check(other)
        return self._nanoseconds <= other.nanoseconds

    def __gt__(self, other):
        """Order times of the same clock type."""
        self._check(other)
        return self._nanoseconds > other.nanoseconds

    def __ge__(self, other):
        """Order times of the same clock type."""
        self._check(other)
        return self._nanoseconds >= other.nanoseconds

    def __hash__(self):
        """Hash by nanoseconds and clock type."""
        return hash((self._nanoseconds, self._clock_type))

    def __repr__(self):
        """Show nanoseconds and clock type."""
        return 'Time(nanoseconds=%d, clock_type=%s)' % (self._nanoseconds, self._clock_type.name)


class Clock:
    """A clock reading the graph's simulated time (``rclpy.clock.Clock``)."""

    def __init__(self, *, clock_type=ClockType.SYSTEM_TIME):
        self._clock_type = ClockType(clock_type)

    @property
    def clock_type(self):
        """Clock type."""
        return self._clock_type

    def now(self):
        """Return the simulated time as a Time of this clock's type."""
        return Time(nanoseconds=runtime.graph().now_ns, clock_type=self._clock_type)

    def sleep_for(self, rel_time):
        """Refuse: sleeping would block the single test thread."""
        raise runtime.HarnessLimitation(
            'Clock.sleep_for/sleep_until block a thread; the ROS-less harness runs one '
            'thread driven by graph.advance(): use a timer instead')

    sleep_until = sleep_for


class ROSClock(Clock):
    """The ROS-time clock of a node."""

    def __init__(self):
        super().__init__(clock_type=ClockType.ROS_TIME)

    @property
    def ros_time_is_active(self):
        """Return True: the simulated time is the ROS time."""
        return True
