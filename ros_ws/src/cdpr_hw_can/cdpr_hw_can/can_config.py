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
lists in :data:`cdpr_common.names.JOINT_NAMES` order.

Each drive names the EDS (or DCF, CiA 306) that describes it, ``drives.eds``:
a relative path is looked up next to the configuration file, then among the
package's shipped files (``cdpr_sim_drive.eds``).  ``drives.vendor_ids``,
``drives.product_codes`` and ``drives.revision_numbers`` are the identity
(0x1018 sub 1..3) the bridge expects of each node at boot; a node that
answers another identity is not configured, not started, never enabled.
"""

import dataclasses
import os
import pathlib

from cdpr_hw_can import objects
from cdpr_kinematics.parameter_file import check_known_keys, FileKind, read_parameter_file
from cdpr_kinematics.validation import integer, real, real_array

CONFIG_DIR = pathlib.Path(__file__).resolve().parent / 'config'
DEFAULT_CONFIG = CONFIG_DIR / 'can.yaml'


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
    eds: str = str(CONFIG_DIR / 'cdpr_sim_drive.eds')   # EDS / DCF of the drive
    vendor_id: int = 0x00000000        # expected 0x1018 sub 1
    product_code: int = 0x0CD9402A     # expected 0x1018 sub 2
    revision_number: int = 0x00010000  # expected 0x1018 sub 3

    @property
    def identity(self):
        """Return the expected (vendor id, product code, revision number)."""
        return (self.vendor_id, self.product_code, self.revision_number)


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


#: Top-level values of a CAN configuration (``drives`` and ``imu`` are sections).
TOP_LEVEL_KEYS = ('interface', 'bus_names', 'channels', 'bitrate', 'rate_hz',
                  'load_ceiling_percent', 'sync_mode', 'heartbeat_producer_ms',
                  'heartbeat_consumer_factor', 'watchdog_cycles', 'stale_cycles', 'sdo_timeout',
                  'enable_timeout', 'fault_reset_retries', 'calibration_file', 'home_pose')
DRIVE_KEYS = ('joints', 'node_ids', 'buses', 'direction_signs', 'rated_torque_nm',
              'counts_per_rev', 'gear_ratios', 'torque_limit_nm', 'eds', 'vendor_ids',
              'product_codes', 'revision_numbers')
IMU_KEYS = ('enabled', 'bus', 'node_id', 'rate_hz', 'frames_per_sample')
#: Every parameter of a CAN configuration file, dotted.
KNOWN_PARAMETERS = (TOP_LEVEL_KEYS + tuple('drives.' + key for key in DRIVE_KEYS)
                    + tuple('imu.' + key for key in IMU_KEYS))
#: A CAN configuration: flat keys plus the ``drives`` and ``imu`` sections, all required.
CAN_FILE = FileKind('CAN configuration', sections=('drives', 'imu'), keys=TOP_LEVEL_KEYS,
                    required=TOP_LEVEL_KEYS + ('drives', 'imu'),
                    example='cdpr_hw_can/config/can.yaml')


def _get(params, key, kind, path):
    """Return parameter ``key`` of the file, of ROS type ``kind`` (float, int, str, bool, list)."""
    value = params
    for part in key.split('.'):
        if not isinstance(value, dict) or part not in value:
            raise CanConfigError('%s: missing parameter "%s"' % (path, key))
        value = value[part]
    return _typed(key, value, kind, path)


def _typed(key, value, kind, path):
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        # ROS 2 would reject an int against a double parameter: say so here too.
        raise CanConfigError('%s: parameter "%s" must be a double written with a decimal '
                             'point (ROS 2 parameters are typed), got %r' % (path, key, value))
    where = '%s: parameter "%s"' % (path, key)
    if kind is float:
        return real(where, value, CanConfigError)
    if kind is int:
        return integer(where, value, CanConfigError)
    if kind is list:
        if not isinstance(value, list):
            raise CanConfigError('%s must be a list, got %r' % (where, value))
    elif not isinstance(value, kind) or isinstance(value, bool) != (kind is bool):
        raise CanConfigError('%s must be %s, got %r' % (where, kind.__name__, value))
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
        Not UTF-8 YAML, not a CAN configuration (missing or unknown keys), a
        null, a wrong type (an integer where a double belongs, a list where a
        number belongs), a non-finite or out-of-range value; the message
        names the file and the parameter.
    OSError
        Unreadable file.

    """
    path = pathlib.Path(DEFAULT_CONFIG if path is None else path)
    params = read_parameter_file(path, CanConfigError, CAN_FILE)
    check_known_keys(params, KNOWN_PARAMETERS, path, CanConfigError)
    joints = _get(params, 'drives.joints', list, path)
    n = len(joints)

    def per_drive(key, kind):
        values = _get(params, 'drives.' + key, list, path)
        if len(values) != n:
            raise CanConfigError('%s: drives.%s has %d entries, drives.joints has %d'
                                 % (path, key, len(values), n))
        return [_typed('drives.%s[%d]' % (key, k), value, kind, path)
                for k, value in enumerate(values)]

    joints = per_drive('joints', str)
    node_ids = per_drive('node_ids', int)
    buses = per_drive('buses', str)
    signs = per_drive('direction_signs', int)
    rated = per_drive('rated_torque_nm', float)
    counts = per_drive('counts_per_rev', int)
    gears = per_drive('gear_ratios', float)
    limits = per_drive('torque_limit_nm', float)
    eds_files = [resolve_eds(name, path.parent) for name in per_drive('eds', str)]
    vendors = per_drive('vendor_ids', int)
    products = per_drive('product_codes', int)
    revisions = per_drive('revision_numbers', int)
    drives = tuple(DriveConfig(*fields) for fields in zip(
        joints, node_ids, buses, signs, rated, counts, gears, limits, eds_files, vendors,
        products, revisions))
    bus_names = [_typed('bus_names[%d]' % k, v, str, path)
                 for k, v in enumerate(_get(params, 'bus_names', list, path))]
    channels = [_typed('channels[%d]' % k, v, str, path)
                for k, v in enumerate(_get(params, 'channels', list, path))]
    if len(bus_names) != len(channels):
        raise CanConfigError('%s: bus_names and channels differ in length' % path)
    if len(set(bus_names)) != len(bus_names):
        raise CanConfigError('%s: bus_names must not repeat a name, got %s' % (path, bus_names))
    home_pose = [_typed('home_pose[%d]' % k, v, float, path)
                 for k, v in enumerate(_get(params, 'home_pose', list, path))]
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
        home_pose=tuple(home_pose),
        drives=drives,
        imu=imu)
    try:
        _validate(config)
    except CanConfigError as error:
        raise CanConfigError('%s: %s' % (path, error)) from None
    return config


def resolve_eds(name, directory):
    """
    Return the path of EDS / DCF ``name``: as given if absolute, else in ``directory``.

    A relative name missing from ``directory`` is looked up among the
    package's shipped files (:data:`CONFIG_DIR`); ``~`` is expanded.
    """
    candidate = pathlib.Path(os.path.expanduser(name))
    if not candidate.is_absolute():
        local = pathlib.Path(directory) / candidate
        candidate = local if local.is_file() else CONFIG_DIR / candidate
    return str(candidate)


def _validate(config):
    """Check every field of a CanConfig: type, finiteness and range (also after replace)."""
    def check(condition, message):
        if not condition:
            raise CanConfigError(message)

    def number(name, value, low=None, high=None, low_open=False):
        return real(name, value, CanConfigError, low=low, high=high, low_open=low_open)

    def count(name, value, low=None, high=None):
        return integer(name, value, CanConfigError, low=low, high=high)

    def text(name, value):
        check(isinstance(value, str) and value, '%s must be a non-empty string, got %r'
              % (name, value))

    text('interface', config.interface)
    check(isinstance(config.channels, dict) and config.channels,
          'channels must name at least one bus')
    for bus, channel in config.channels.items():
        text('bus_names entry', bus)
        text('channels entry of bus %s' % bus, channel)
    number('rate_hz', config.rate_hz, 0.0, 20000.0, low_open=True)
    check(not isinstance(config.bitrate, bool) and isinstance(config.bitrate, int)
          and 10000 <= config.bitrate <= 1000000,
          'bitrate must be 10000..1000000 bit/s (classic CAN), got %r' % (config.bitrate,))
    number('load_ceiling_percent', config.load_ceiling_percent, 0.0, 100.0, low_open=True)
    check(config.sync_mode in ('bridge', 'periodic'),
          "sync_mode must be 'bridge' or 'periodic', got %r" % (config.sync_mode,))
    count('heartbeat_producer_ms', config.heartbeat_producer_ms, 1, 65535)
    number('heartbeat_consumer_factor', config.heartbeat_consumer_factor, 1.0, 1000.0)
    count('watchdog_cycles', config.watchdog_cycles, 1, 1000000)
    count('stale_cycles', config.stale_cycles, 1, 1000000)
    number('sdo_timeout', config.sdo_timeout, 0.0, 3600.0, low_open=True)
    number('enable_timeout', config.enable_timeout, 0.0, 3600.0, low_open=True)
    count('fault_reset_retries', config.fault_reset_retries, 1, 1000)
    check(isinstance(config.calibration_file, str),
          'calibration_file must be a string, got %r' % (config.calibration_file,))
    real_array('home_pose (x, y, z, psi, theta)', config.home_pose, shape=(5,),
               error=CanConfigError, low=-100.0, high=100.0)
    check(len(config.drives) >= 1, 'at least one drive must be configured')
    used = {}
    joints = set()
    for k, drive in enumerate(config.drives):
        text('drives.joints[%d]' % k, drive.joint)
        check(drive.joint not in joints, 'drives.joints names %s twice' % drive.joint)
        joints.add(drive.joint)
        node_id = count('drives.node_ids[%d]' % k, drive.node_id)
        check(objects.NODE_ID_MIN <= node_id <= objects.NODE_ID_MAX,
              'drives.node_ids[%d]: drive %s: node id %d outside 1..127'
              % (k, drive.joint, node_id))
        check(isinstance(drive.bus, str) and drive.bus in config.channels,
              'drives.buses[%d]: drive %s: bus %r is not in bus_names %s'
              % (k, drive.joint, drive.bus, list(config.channels)))
        key = (drive.bus, drive.node_id)
        check(key not in used, 'drives.node_ids[%d]: drives %s and %s share node id %d on %s'
              % (k, used.get(key), drive.joint, drive.node_id, drive.bus))
        used[key] = drive.joint
        check(not isinstance(drive.sign, bool) and drive.sign in (1, -1),
              'drives.direction_signs[%d]: drive %s: direction sign must be +1 or -1, got %r'
              % (k, drive.joint, drive.sign))
        rated = number('drives.rated_torque_nm[%d]' % k, drive.rated_torque, 0.0, 1000.0,
                       low_open=True)
        count('drives.counts_per_rev[%d]' % k, drive.counts_per_rev, 1, 2 ** 31)
        gear = number('drives.gear_ratios[%d]' % k, drive.gear_ratio, 0.0, 1000.0,
                      low_open=True)
        limit = number('drives.torque_limit_nm[%d]' % k, drive.torque_limit)
        check(0 < limit <= 32.767 * rated * gear,
              'drives.torque_limit_nm[%d] = %r: drive %s: torque_limit_nm must be > 0 and '
              'within the INTEGER16 range of 0x6071 (32.767 * rated_torque_nm * gear_ratios '
              '= %g N m)' % (k, limit, drive.joint, 32.767 * rated * gear))
        check(isinstance(drive.eds, str) and os.path.isfile(drive.eds),
              'drives.eds[%d]: drive %s: EDS file %r does not exist'
              % (k, drive.joint, drive.eds))
        for key, value in (('vendor_ids', drive.vendor_id),
                           ('product_codes', drive.product_code),
                           ('revision_numbers', drive.revision_number)):
            count('drives.%s[%d]' % (key, k), value, 0, 0xFFFFFFFF)
    imu = config.imu
    check(isinstance(imu.enabled, bool), 'imu.enabled must be true or false, got %r'
          % (imu.enabled,))
    if imu.enabled:
        check(isinstance(imu.bus, str) and imu.bus in config.channels,
              'imu.bus %r is not in bus_names' % (imu.bus,))
        node_id = count('imu.node_id', imu.node_id)
        check(objects.NODE_ID_MIN <= node_id <= objects.NODE_ID_MAX,
              'imu.node_id %d outside 1..127' % node_id)
        check((imu.bus, imu.node_id) not in used,
              'imu.node_id %d on %s is used by drive %s'
              % (imu.node_id, imu.bus, used.get((imu.bus, imu.node_id))))
        number('imu.rate_hz', imu.rate_hz, 0.0, 10000.0, low_open=True)
        count('imu.frames_per_sample', imu.frames_per_sample, 1, 4)


def drives_on_bus(config, bus):
    """Return the drive indices (JOINT_NAMES order) on ``bus``."""
    return tuple(k for k, drive in enumerate(config.drives) if drive.bus == bus)
