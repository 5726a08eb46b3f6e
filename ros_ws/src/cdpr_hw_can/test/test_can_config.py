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
"""The CAN configuration file: kind, keys, types and ranges (issue 12)."""

import math
import os
import pathlib

from cdpr_hw_can import can_config
from cdpr_hw_can.can_config import CanConfigError, load_can_config
import pytest

TEXT = can_config.DEFAULT_CONFIG.read_text()
ROBOT_YAML = (pathlib.Path(__file__).resolve().parents[2] / 'cdpr_kinematics'
              / 'cdpr_kinematics' / 'config' / 'robot.yaml')


def _load(tmp_path, old, new):
    assert old in TEXT
    path = tmp_path / 'can.yaml'
    path.write_text(TEXT.replace(old, new, 1))
    return path


def test_the_shipped_file_loads():
    config = load_can_config()
    assert config.watchdog_cycles == 10 and len(config.drives) == 8
    assert all(math.isfinite(d.gear_ratio) for d in config.drives)
    # The shipped EDS, and the identity the simulated drive answers.
    shipped = os.path.join(os.path.dirname(can_config.DEFAULT_CONFIG), 'cdpr_sim_drive.eds')
    assert {d.eds for d in config.drives} == {shipped}
    assert {d.identity for d in config.drives} == {(0, 0x0CD9402A, 0x00010000)}


def test_a_relative_eds_is_found_next_to_the_file_first(tmp_path):
    path = _load(tmp_path, "eds: ['cdpr_sim_drive.eds',", "eds: ['vendor.eds',")
    (tmp_path / 'vendor.eds').write_text('', encoding='utf-8')
    config = load_can_config(path)
    assert config.drives[0].eds == str(tmp_path / 'vendor.eds')
    assert config.drives[1].eds == str(can_config.CONFIG_DIR / 'cdpr_sim_drive.eds')


@pytest.mark.parametrize('old, new, match', [
    ('gear_ratios: [1.0,', 'gear_ratios: [.inf,', r'drives.gear_ratios\[0\]" must be finite'),
    ('gear_ratios: [1.0,', 'gear_ratios: [.nan,', r'drives.gear_ratios\[0\]" must be finite'),
    ('gear_ratios: [1.0,', 'gear_ratios: [1.0e+9,',
     r'drives.gear_ratios\[0\] = 1000000000.0 is outside'),
    ('watchdog_cycles: 10 ', 'watchdog_cycles: 1e23 ', '"watchdog_cycles" must be an integer'),
    ('watchdog_cycles: 10 ', 'watchdog_cycles: 1.0e+23 ', '"watchdog_cycles" must be an integer'),
    ('watchdog_cycles: 10 ', 'watchdog_cycles: 100000000000000000000000 ', '64 bit'),
    ('watchdog_cycles: 10 ', 'watchdog_cycles: 10000000 ',
     r'watchdog_cycles = 10000000 is outside'),
    ('watchdog_cycles: 10 ', 'watchdog_cycles: ', 'watchdog_cycles is null'),
    ('rate_hz: 1000.0', 'rate_hz: [1000.0]', '"rate_hz" must be a number'),
    ('rate_hz: 1000.0', 'rate_hz: .inf', '"rate_hz" must be finite'),
    ('sdo_timeout: 0.3', 'sdo_timeout: -0.3', 'sdo_timeout = -0.3 is outside'),
    ('stale_cycles: 3', 'stale_cycles: [3]', '"stale_cycles" must be an integer'),
    ('rated_torque_nm: [1.27,', 'rated_torque_nm: [[1.27],', r'rated_torque_nm\[0\] is a list'),
    ('node_ids: [1,', 'node_ids: [1.0,', 'drives.node_ids mixes double, integer values'),
    ('node_ids: [1, 2, 3, 4, 5, 6, 7, 8]', 'node_ids: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]',
     r'drives.node_ids\[0\]" must be an integer'),
    ('counts_per_rev: [131072,', 'counts_per_rev: [0,', r'counts_per_rev\[0\] = 0 is outside'),
    ('frames_per_sample: 1', 'frames_per_sample: 9', 'imu.frames_per_sample = 9 is outside'),
    ('enabled: true', 'enabled: 1', '"imu.enabled" must be bool'),
    ("bus: 'can3'", 'bus: 3', '"imu.bus" must be str'),
    ('home_pose: [0.0, 0.0, 0.0, 0.0, 1.5707963267948966]', 'home_pose: [0.0, 0.0]',
     r'home_pose .* must have shape \(5,\)'),
    ("bus_names: ['can0',", "bus_names: ['can1',", 'bus_names must not repeat'),
    ('    imu:\n', '    imu:\n      colour: red\n', 'unknown parameter imu.colour'),
    ('    drives:\n', '    drives:\n      gains: [1.0]\n', 'unknown parameter drives.gains'),
    ('    bitrate: 1000000', '    bitrates: 1000000\n    bitrate: 1000000',
     r"unknown top-level parameter\(s\) 'bitrates'"),
    ('    imu:\n      enabled: true', '    imu: 5\n    imu_:\n      enabled: true',
     'unknown top-level'),
    ("eds: ['cdpr_sim_drive.eds',", "eds: ['real_drive.eds',",
     r"drives.eds\[0\]: drive cable_1: EDS file '.*real_drive.eds' does not exist"),
    ("eds: ['cdpr_sim_drive.eds',", 'eds: [3,', 'drives.eds mixes integer, string values'),
    ('vendor_ids: [0,', 'vendor_ids: [-1,', r'drives.vendor_ids\[0\] = -1 is outside'),
    ('product_codes: [215564330,', 'product_codes: [4294967296,',
     r'drives.product_codes\[0\] = 4294967296 is outside'),
    ('revision_numbers: [65536, 65536,', 'revision_numbers: [65536,',
     'drives.revision_numbers has 7 entries, drives.joints has 8'),
])
def test_bad_values_and_unknown_keys_name_the_file_and_the_key(tmp_path, old, new, match):
    path = _load(tmp_path, old, new)
    with pytest.raises(CanConfigError, match=match) as info:
        load_can_config(path)
    assert str(path) in str(info.value)


def test_a_file_of_another_kind_is_refused_and_recognised():
    with pytest.raises(CanConfigError, match=r"is not a CAN configuration: no 'drives', 'imu' "
                                             r'sections, missing parameters .*it looks like a '
                                             r'robot parameter file'):
        load_can_config(ROBOT_YAML)


@pytest.mark.parametrize('data', [
    TEXT.encode('utf-16'), TEXT.encode('utf-16-be'), b'\x00\x01\x02\xff' * 16])
def test_binary_and_utf16_files_name_the_file(tmp_path, data):
    path = tmp_path / 'can.yaml'
    path.write_bytes(data)
    with pytest.raises(CanConfigError, match='not a UTF-8 text file') as info:
        load_can_config(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize('changes, match', [
    ({'rate_hz': math.inf}, 'rate_hz must be finite'),
    ({'watchdog_cycles': 1e23}, 'watchdog_cycles must be an integer'),
    ({'stale_cycles': True}, 'stale_cycles must be an integer'),
    ({'home_pose': (0.0, 0.0, 0.0, 0.0, math.nan)}, 'home_pose'),
    ({'interface': ''}, 'interface must be a non-empty string'),
])
def test_replace_validates_like_the_file(changes, match):
    with pytest.raises(CanConfigError, match=match):
        load_can_config().replace(**changes)
