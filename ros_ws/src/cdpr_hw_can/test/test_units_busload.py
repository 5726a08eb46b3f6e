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
"""Unit conversions, the bus-load calculator, the CAN configuration and the CLI."""

import json

from cdpr_hw_can import busload, can_config, units
from cdpr_kinematics.testing import cdpr_command
import numpy as np
import pytest


main = cdpr_command('cdpr_hw_can.can_cli')


CPR = np.full(8, 131072)
GEAR = np.array([1.0, 1.0, 2.5, 2.5, 1.0, 1.0, 10.0, 10.0])
SIGN = np.array([1, -1, 1, -1, 1, -1, 1, -1])
RW = np.full(8, 0.03)
RATED = np.full(8, 1.27)


def test_counts_length_round_trip():
    rng = np.random.default_rng(1)
    offset = rng.uniform(0.5, 1.5, 8)
    counts = rng.integers(-2 ** 30, 2 ** 30, (50, 8))
    length = units.counts_to_length(counts, offset, CPR, GEAR, SIGN, RW)
    assert np.array_equal(units.length_to_counts(length, offset, CPR, GEAR, SIGN, RW), counts)
    # One winch revolution of drive 0 = 2 pi r_w of cable.
    one_rev = units.counts_to_length(CPR * GEAR, 0.0, CPR, GEAR, SIGN, RW)
    assert np.allclose(one_rev, SIGN * 2 * np.pi * 0.03)


def test_angle_round_trip_and_cable_relation():
    rng = np.random.default_rng(2)
    angle = rng.uniform(-100, 100, (20, 8))
    counts = units.angle_to_counts(angle, CPR, GEAR, SIGN)
    back = units.counts_to_angle(counts, CPR, GEAR, SIGN)
    assert np.all(np.abs(back - angle) <= np.pi / (CPR * GEAR) + 1e-12)
    # Eq. (60) convention: l = r_w theta_m (offset 0).
    assert np.allclose(units.counts_to_length(counts, 0.0, CPR, GEAR, SIGN, RW), RW * back)


def test_torque_permille_round_trip_and_range():
    rng = np.random.default_rng(3)
    torque = rng.uniform(-3.0, 3.0, (30, 8))
    permille = units.torque_to_permille(torque, RATED, GEAR, SIGN)
    back = units.permille_to_torque(permille, RATED, GEAR, SIGN)
    assert np.all(np.abs(back - torque) <= 0.5e-3 * RATED * GEAR + 1e-12)
    assert units.torque_to_permille(np.full(8, 1.27), RATED, np.ones(8), SIGN)[1] == -1000
    with pytest.raises(units.UnitsError, match='INTEGER16'):
        units.torque_to_permille(np.full(8, 1e3), RATED, np.ones(8), SIGN)
    with pytest.raises(units.UnitsError, match='finite'):
        units.torque_to_permille(np.full(8, np.nan), RATED, GEAR, SIGN)


def test_drive_unit_checks():
    with pytest.raises(units.UnitsError, match='sign'):
        units.check_drive_units(CPR, GEAR, np.zeros(8), RATED, RW)
    with pytest.raises(units.UnitsError, match='winch_radius'):
        units.check_drive_units(CPR, GEAR, SIGN, RATED, -RW)


def test_frame_bits_and_two_drives_per_bus():
    assert busload.frame_bits(0) == 55 and busload.frame_bits(8) == 135
    # RPDO1 4 B + TPDO1 6 B + TPDO2 4 B.
    assert busload.DRIVE_BITS_PER_CYCLE == 95 + 115 + 95
    load = busload.bus_load(2, 1000.0, 1_000_000, 70.0)
    assert load.frames_per_cycle == 7 and load.bits_per_cycle == 665
    assert load.load_percent == pytest.approx(66.5) and load.accepted
    assert not busload.bus_load(3, 1000.0, 1_000_000, 70.0).accepted
    assert busload.max_drives_per_bus(1000.0, 1_000_000, 70.0) == 2
    assert busload.max_drives_per_bus(500.0, 1_000_000, 70.0) == 4
    rate = busload.max_rate_hz(3, 1_000_000, 70.0)
    assert busload.bus_load(3, rate, 1_000_000, 70.0).load_percent == pytest.approx(70.0)
    with pytest.raises(ValueError):
        busload.frame_bits(9)


def test_shipped_config_is_accepted_and_a_crowded_one_refused():
    config = can_config.load_can_config()
    loads = busload.check_config_load(config)
    assert [load.drives for load in loads] == [2, 2, 2, 2]
    assert all(load.accepted for load in loads)
    with pytest.raises(busload.BusLoadError, match='at most 1 drive'):
        busload.check_config_load(config, rate_hz=1500.0)
    assert busload.check_config_load(config, rate_hz=500.0, ceiling_percent=40.0)


def test_config_errors_name_the_parameter(tmp_path):
    text = can_config.DEFAULT_CONFIG.read_text()
    cases = {
        'rate_hz: 1000.0': ('rate_hz: 1000', 'decimal point'),
        'node_ids: [1, 2, 3, 4, 5, 6, 7, 8]': ('node_ids: [1, 1, 3, 4, 5, 6, 7, 8]',
                                               'share node id 1'),
        'node_id: 32': ('node_id: 7', 'used by drive cable_33'),
        'direction_signs: [1, -1, 1, -1, 1, -1, 1, -1]': (
            'direction_signs: [1, -1, 1, -1, 1, -1, 1, 0]', 'direction sign'),
        "buses: ['can0', 'can0',": ("buses: ['can9', 'can0',", 'not in bus_names'),
    }
    for old, (new, message) in cases.items():
        assert old in text
        path = tmp_path / 'bad.yaml'
        path.write_text(text.replace(old, new))
        with pytest.raises(can_config.CanConfigError, match=message):
            can_config.load_can_config(path)
    path.write_text('a: [')
    with pytest.raises(can_config.CanConfigError, match='YAML'):
        can_config.load_can_config(path)


def test_cli_busload_json(capsys, tmp_path):
    assert main(['can', 'busload', '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['accepted'] is True and report['rate_hz'] == 1000.0
    assert [b['bus'] for b in report['buses']] == ['can0', 'can1', 'can2', 'can3']
    assert report['buses'][0]['bits_per_cycle'] == 665
    assert report['buses'][3]['load_percent'] > report['buses'][0]['load_percent']  # IMU
    assert main(['can', 'busload', '--rate', '1500', '--json']) == 1
    report = json.loads(capsys.readouterr().out)
    assert report['accepted'] is False and 'at most 1 drive' in report['advice']
    assert main(['can', 'busload', '--config', str(tmp_path / 'missing.yaml')]) == 2
    assert 'missing.yaml' in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:       # refused by its argument type
        main(['can', 'busload', '--ceiling', '150'])
    assert usage.value.code == 2
    assert 'argument --ceiling' in capsys.readouterr().err


def test_cli_sim_drives_runs_and_stops(capsys, tmp_path):
    text = can_config.DEFAULT_CONFIG.read_text().replace("interface: 'socketcan'",
                                                         "interface: 'virtual'")
    path = tmp_path / 'can.yaml'
    path.write_text(text)
    channels = ','.join('cli-sim-%s-%d' % (tmp_path.name, k) for k in range(4))
    assert main(['can', 'sim-drives', '--config', str(path), '--channels', channels,
                 '--duration', '0.1']) == 0
    out = capsys.readouterr().out
    assert 'simulated drives [1, 2, 3, 4, 5, 6, 7, 8]' in out and '0 cycles' in out
    assert main(['can', 'sim-drives', '--config', str(path), '--channels', 'a,b']) == 2
    assert 'needs 4' in capsys.readouterr().err
