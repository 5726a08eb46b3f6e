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
QoS profiles of the fake rclpy (``rclpy.qos``) and the DDS matching rule.

:func:`incompatibilities` applies the request-versus-offered rule of DDS as
ROS 2 documents it ("About Quality of Service settings"): a publisher must
offer at least what a subscription requests. Reliability: a best-effort
publisher cannot serve a reliable subscription. Durability: a volatile
publisher cannot serve a transient-local subscription. Deadline: the offered
period must not be longer than the requested one. Liveliness is not modelled.
"""

import enum


class HistoryPolicy(enum.IntEnum):
    """History policy (``rclpy.qos.HistoryPolicy``)."""

    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3


class ReliabilityPolicy(enum.IntEnum):
    """Reliability policy (``rclpy.qos.ReliabilityPolicy``)."""

    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class DurabilityPolicy(enum.IntEnum):
    """Durability policy (``rclpy.qos.DurabilityPolicy``)."""

    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class LivelinessPolicy(enum.IntEnum):
    """Liveliness policy (``rclpy.qos.LivelinessPolicy``); not modelled."""

    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5


QoSHistoryPolicy = HistoryPolicy
QoSReliabilityPolicy = ReliabilityPolicy
QoSDurabilityPolicy = DurabilityPolicy
QoSLivelinessPolicy = LivelinessPolicy


class QoSProfile:
    """
    A QoS profile; like rclpy, it needs a history or a depth.

    ``deadline``, ``lifespan`` and ``liveliness_lease_duration`` are
    :class:`rosless.clock.Duration` or None (infinite).
    """

    __slots__ = ('history', 'depth', 'reliability', 'durability', 'liveliness',
                 'deadline', 'lifespan', 'liveliness_lease_duration',
                 'avoid_ros_namespace_conventions')

    def __init__(self, **kwargs):
        unknown = set(kwargs) - set(self.__slots__)
        if unknown:
            raise TypeError('Invalid arguments passed to QoSProfile: %s' % sorted(unknown))
        if 'history' not in kwargs and 'depth' not in kwargs:
            raise ValueError('A QoSProfile must have a history or a depth setting')
        self.history = HistoryPolicy(kwargs.get('history', HistoryPolicy.KEEP_LAST))
        depth = kwargs.get('depth', 0)
        if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
            raise TypeError('QoSProfile depth must be a non-negative int, got %r' % (depth,))
        if self.history == HistoryPolicy.KEEP_LAST and 'depth' in kwargs and depth == 0:
            raise ValueError('QoSProfile with KEEP_LAST history needs depth >= 1')
        self.depth = depth
        self.reliability = ReliabilityPolicy(
            kwargs.get('reliability', ReliabilityPolicy.RELIABLE))
        self.durability = DurabilityPolicy(kwargs.get('durability', DurabilityPolicy.VOLATILE))
        self.liveliness = LivelinessPolicy(
            kwargs.get('liveliness', LivelinessPolicy.SYSTEM_DEFAULT))
        self.deadline = kwargs.get('deadline')
        self.lifespan = kwargs.get('lifespan')
        self.liveliness_lease_duration = kwargs.get('liveliness_lease_duration')
        self.avoid_ros_namespace_conventions = bool(
            kwargs.get('avoid_ros_namespace_conventions', False))

    def __eq__(self, other):
        """Compare all policies."""
        if not isinstance(other, QoSProfile):
            return False
        return all(getattr(self, s) == getattr(other, s) for s in self.__slots__)

    __hash__ = None

    def __repr__(self):
        """Show the main policies."""
        return 'QoSProfile(history=%s, depth=%d, reliability=%s, durability=%s)' % (
            self.history.name, self.depth, self.reliability.name, self.durability.name)


def as_profile(qos):
    """Accept a QoSProfile or an int depth (rclpy's shortcut), else raise TypeError."""
    if isinstance(qos, QoSProfile):
        return qos
    if isinstance(qos, int) and not isinstance(qos, bool):
        return QoSProfile(depth=qos)
    raise TypeError('Expected QoSProfile or int, but received %s' % type(qos).__name__)


qos_profile_system_default = QoSProfile(
    history=HistoryPolicy.SYSTEM_DEFAULT, reliability=ReliabilityPolicy.SYSTEM_DEFAULT,
    durability=DurabilityPolicy.SYSTEM_DEFAULT)
qos_profile_sensor_data = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE)
qos_profile_services_default = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE)
qos_profile_parameters = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE)
qos_profile_parameter_events = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE)
qos_profile_action_status_default = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)
qos_profile_best_available = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_AVAILABLE,
    durability=DurabilityPolicy.BEST_AVAILABLE)


class QoSPresetProfiles(enum.Enum):
    """Named presets (``rclpy.qos.QoSPresetProfiles``)."""

    SYSTEM_DEFAULT = qos_profile_system_default
    SENSOR_DATA = qos_profile_sensor_data
    SERVICES_DEFAULT = qos_profile_services_default
    PARAMETERS = qos_profile_parameters
    PARAMETER_EVENTS = qos_profile_parameter_events
    ACTION_STATUS_DEFAULT = qos_profile_action_status_default
    BEST_AVAILABLE = qos_profile_best_available

    @classmethod
    def get_from_short_key(cls, name):
        """Look a preset up by its lower-case short name ('sensor_data')."""
        return cls[name.upper()].value

    @classmethod
    def short_keys(cls):
        """Return the lower-case short names."""
        return [m.name.lower() for m in cls]


def _effective(policy, system_default):
    return system_default if policy.name == 'SYSTEM_DEFAULT' else policy


def incompatibilities(offered, requested):
    """
    List the policies in which ``offered`` (publisher) cannot serve ``requested``.

    Returns
    -------
    list of str
        Policy names ('RELIABILITY', 'DURABILITY', 'DEADLINE'); empty if they match.

    """
    problems = []
    pub_rel = _effective(offered.reliability, ReliabilityPolicy.RELIABLE)
    sub_rel = _effective(requested.reliability, ReliabilityPolicy.RELIABLE)
    if pub_rel == ReliabilityPolicy.BEST_EFFORT and sub_rel == ReliabilityPolicy.RELIABLE:
        problems.append('RELIABILITY')
    pub_dur = _effective(offered.durability, DurabilityPolicy.VOLATILE)
    sub_dur = _effective(requested.durability, DurabilityPolicy.VOLATILE)
    if pub_dur == DurabilityPolicy.VOLATILE and sub_dur == DurabilityPolicy.TRANSIENT_LOCAL:
        problems.append('DURABILITY')
    if requested.deadline is not None and requested.deadline.nanoseconds > 0:
        if offered.deadline is None or offered.deadline.nanoseconds <= 0 or (
                offered.deadline.nanoseconds > requested.deadline.nanoseconds):
            problems.append('DEADLINE')
    return problems


def delivers_reliably(offered, requested):
    """Whether a matched pair delivers reliably (both sides reliable)."""
    return (_effective(offered.reliability, ReliabilityPolicy.RELIABLE)
            != ReliabilityPolicy.BEST_EFFORT
            and _effective(requested.reliability, ReliabilityPolicy.RELIABLE)
            != ReliabilityPolicy.BEST_EFFORT)
