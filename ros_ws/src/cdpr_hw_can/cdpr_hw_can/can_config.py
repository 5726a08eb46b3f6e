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
Configuration of the CAN side: buses, drives, timing and safety limits.

Read from a ROS 2 parameter file (``/**: ros__parameters: ...``), by default
the shipped ``cdpr_hw_can/config/can.yaml``.  Per-drive values are parallel
lists in :data:`cdpr_kinematics.names.JOINT_NAMES` order.
"""

import dataclasses
import math
import os
import pathlib

from cdpr_hw_can import objects
from cdpr_kinematics.parameter_file import read_parameter_file

DEFAULT_CONFIG = pathlib.Path(__file__).resolve().parent / 'config' / 'can.yaml'


class CanConfigError(ValueError):
    """A CAN configuration value that is missing or out of range."""


@dataclasses.dataclass(frozen=True)
class DriveConfig:
    """One servo drive: node, bus, direction and unit parameters."""

    joint: str
    node_id: int
    bus: str
    sign: int                  # +1 / -1: positive winch angle pays cable out
    rated_torque: float        # motor rated torque [N m] (0x6076)
    counts_per_rev: int        # encoder increments per motor revolution
    gear_ratio: float          # motor revolutions per winch revolution
    torque_limit: float        # clamp of the winch torque command [N m]


@dataclasses.dataclass(frozen=True)
class ImuCanConfig:
    """The LPMS-IG1 on CAN (CANopen-style TPDOs)."""

    enabled: bool
    bus: str
    node_id: int
    rate_hz: float             # samples per second
    frames_per_sample: int     # TPDOs sent per sample (8 data bytes each)


@dataclasses.dataclass(frozen=True)
class CanConfig:
    """The whole CAN configuration (SI units unless the name says otherwise)."""

    interface: str
    channels: dict             # bus name -> python-can channel
    bitrate: int               # [bit/s]
    rate_hz: float             # control / SYNC rate [Hz]
    load_ceiling_percent: float
    sync_mode: str             # 'bridge' (SYNC sent by write) or 'periodic' (send_periodic)
    heartbeat_producer_ms: int
    heartbeat_consumer_factor: float
    watchdog_cycles: int
    stale_cycles: int
    sdo_timeout: float         # [s]
    enable_timeout: float      # [s]
    fault_reset_retries: int
    calibration_file: str
    home_pose: tuple           # (x, y, z, psi, theta) [m, m, m, rad, rad]
    drives: tuple              # DriveConfig, in JOINT_NAMES order
    imu: ImuCanConfig

    @property
    def bus_names(self):
        """Return the bus names in first-use order."""
        return tuple(self.channels)

    @property
    def period(self):
        """Return the control period [s]."""
        return 1.0 / self.rate_hz

    @property
    def heartbeat_timeout(self):
        """Return the heartbeat consumer time [s]."""
        return self.heartbeat_producer_ms * 1e-3 * self.heartbeat_consumer_factor

    def replace(self, **changes):
        """Return a validated copy with ``changes`` applied."""
        new = dataclasses.replace(self, **changes)
        _validate(new)
        return new


def _get(params, key, kind, path):
    value = params
    for part in key.split('.'):
        if not isinstance(value, dict) or part not in value:
            raise CanConfigError('%s: missing parameter "%s"' % (path, key))
        value = value[part]
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        # ROS 2 would reject an int against a double parameter: say so here too.
        raise CanConfigError('%s: parameter "%s" must be a double written with a decimal '
                             'point (ROS 2 parameters are typed), got %r' % (path, key, value))
    if kind is list:
        if not isinstance(value, list):
            raise CanConfigError('%s: parameter "%s" must be a list' % (path, key))
    elif not isinstance(value, kind) or isinstance(value, bool) != (kind is bool):
        raise CanConfigError('%s: parameter "%s" must be %s, got %r'
                             % (path, key, kind.__name__, value))
    return value


def load_can_config(path=None):
    """
    Load and validate a CAN configuration file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        ROS 2 parameter file; None for the shipped ``config/can.yaml``.

    Raises
    ------
    CanConfigError
        Missing or out-of-range values (the message names the parameter).
    OSError
        Unreadable file.

    """
    path = pathlib.Path(DEFAULT_CONFIG if path is None else path)
    params = read_parameter_file(path, CanConfigError)
    joints = _get(params, 'drives.joints', list, path)
    n = len(joints)

    def per_drive(key, kind):
        values = _get(params, 'drives.' + key, list, path)
        if len(values) != n:
            raise CanConfigError('%s: drives.%s has %d entries, drives.joints has %d'
                                 % (path, key, len(values), n))
        for value in values:
            ok = isinstance(value, kind) and not isinstance(value, bool)
            if not ok:
                raise CanConfigError('%s: drives.%s entries must be %s, got %r'
                                     % (path, key, kind.__name__, value))
        return values

    node_ids = per_drive('node_ids', int)
    buses = per_drive('buses', str)
    signs = per_drive('direction_signs', int)
    rated = per_drive('rated_torque_nm', float)
    counts = per_drive('counts_per_rev', int)
    gears = per_drive('gear_ratios', float)
    limits = per_drive('torque_limit_nm', float)
    drives = tuple(DriveConfig(*fields) for fields in zip(
        joints, node_ids, buses, signs, rated, counts, gears, limits))
    bus_names = _get(params, 'bus_names', list, path)
    channels = _get(params, 'channels', list, path)
    if len(bus_names) != len(channels):
        raise CanConfigError('%s: bus_names and channels differ in length' % path)
    imu = ImuCanConfig(
        enabled=_get(params, 'imu.enabled', bool, path),
        bus=_get(params, 'imu.bus', str, path),
        node_id=_get(params, 'imu.node_id', int, path),
        rate_hz=_get(params, 'imu.rate_hz', float, path),
        frames_per_sample=_get(params, 'imu.frames_per_sample', int, path))
    config = CanConfig(
        interface=_get(params, 'interface', str, path),
        channels=dict(zip(bus_names, channels)),
        bitrate=_get(params, 'bitrate', int, path),
        rate_hz=_get(params, 'rate_hz', float, path),
        load_ceiling_percent=_get(params, 'load_ceiling_percent', float, path),
        sync_mode=_get(params, 'sync_mode', str, path),
        heartbeat_producer_ms=_get(params, 'heartbeat_producer_ms', int, path),
        heartbeat_consumer_factor=_get(params, 'heartbeat_consumer_factor', float, path),
        watchdog_cycles=_get(params, 'watchdog_cycles', int, path),
        stale_cycles=_get(params, 'stale_cycles', int, path),
        sdo_timeout=_get(params, 'sdo_timeout', float, path),
        enable_timeout=_get(params, 'enable_timeout', float, path),
        fault_reset_retries=_get(params, 'fault_reset_retries', int, path),
        calibration_file=os.path.expanduser(_get(params, 'calibration_file', str, path)),
        home_pose=tuple(float(v) for v in _get(params, 'home_pose', list, path)),
        drives=drives,
        imu=imu)
    _validate(config)
    return config


def _validate(config):
    def check(condition, message):
        if not condition:
            raise CanConfigError(message)

    check(config.rate_hz > 0 and math.isfinite(config.rate_hz),
          'rate_hz must be finite and > 0, got %r' % config.rate_hz)
    check(10000 <= config.bitrate <= 1000000,
          'bitrate must be 10000..1000000 bit/s (classic CAN), got %r' % config.bitrate)
    check(0.0 < config.load_ceiling_percent <= 100.0,
          'load_ceiling_percent must be in (0, 100], got %r' % config.load_ceiling_percent)
    check(config.sync_mode in ('bridge', 'periodic'),
          "sync_mode must be 'bridge' or 'periodic', got %r" % config.sync_mode)
    check(1 <= config.heartbeat_producer_ms <= 65535,
          'heartbeat_producer_ms must be 1..65535, got %r' % config.heartbeat_producer_ms)
    check(config.heartbeat_consumer_factor >= 1.0,
          'heartbeat_consumer_factor must be >= 1, got %r' % config.heartbeat_consumer_factor)
    check(config.watchdog_cycles >= 1,
          'watchdog_cycles must be >= 1, got %r' % config.watchdog_cycles)
    check(config.stale_cycles >= 1, 'stale_cycles must be >= 1, got %r' % config.stale_cycles)
    check(config.sdo_timeout > 0 and config.enable_timeout > 0,
          'sdo_timeout and enable_timeout must be > 0')
    check(config.fault_reset_retries >= 1,
          'fault_reset_retries must be >= 1, got %r' % config.fault_reset_retries)
    check(len(config.home_pose) == 5 and all(math.isfinite(v) for v in config.home_pose),
          'home_pose must be 5 finite numbers (x, y, z, psi, theta)')
    check(len(config.drives) >= 1, 'at least one drive must be configured')
    used = {}
    for drive in config.drives:
        check(objects.NODE_ID_MIN <= drive.node_id <= objects.NODE_ID_MAX,
              'drive %s: node id %d outside 1..127' % (drive.joint, drive.node_id))
        check(drive.bus in config.channels,
              'drive %s: bus %r is not in bus_names %s'
              % (drive.joint, drive.bus, list(config.channels)))
        key = (drive.bus, drive.node_id)
        check(key not in used, 'drives %s and %s share node id %d on %s'
              % (used.get(key), drive.joint, drive.node_id, drive.bus))
        used[key] = drive.joint
        check(drive.sign in (1, -1), 'drive %s: direction sign must be +1 or -1, got %r'
              % (drive.joint, drive.sign))
        check(drive.rated_torque > 0 and drive.counts_per_rev > 0 and drive.gear_ratio > 0,
              'drive %s: rated_torque_nm, counts_per_rev, gear_ratios must be > 0'
              % drive.joint)
        check(0 < drive.torque_limit <= 32.767 * drive.rated_torque * drive.gear_ratio,
              'drive %s: torque_limit_nm must be > 0 and within the INTEGER16 range of '
              '0x6071' % drive.joint)
    imu = config.imu
    if imu.enabled:
        check(imu.bus in config.channels, 'imu.bus %r is not in bus_names' % imu.bus)
        check(objects.NODE_ID_MIN <= imu.node_id <= objects.NODE_ID_MAX,
              'imu.node_id %d outside 1..127' % imu.node_id)
        check((imu.bus, imu.node_id) not in used,
              'imu.node_id %d on %s is used by drive %s'
              % (imu.node_id, imu.bus, used.get((imu.bus, imu.node_id))))
        check(imu.rate_hz > 0 and 1 <= imu.frames_per_sample <= 4,
              'imu.rate_hz must be > 0 and imu.frames_per_sample 1..4')


def drives_on_bus(config, bus):
    """Return the drive indices (JOINT_NAMES order) on ``bus``."""
    return tuple(k for k, drive in enumerate(config.drives) if drive.bus == bus)
