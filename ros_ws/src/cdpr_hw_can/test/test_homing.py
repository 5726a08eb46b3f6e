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
"""Homing calibration: offsets, file round trip with timestamp, validity checks."""

import datetime
import json

from cdpr_hw_can import can_config
from cdpr_hw_can import homing
from cdpr_hw_can import units
import numpy as np
import pytest

JOINTS = tuple('cable_%d' % k for k in range(8))
NODES = tuple(range(1, 9))


def per_count():
    """Return signed metres per increment of the shipped drives (r_w 0.03 m)."""
    config = can_config.load_can_config()
    return units.length_per_count([d.counts_per_rev for d in config.drives],
                                  [d.gear_ratio for d in config.drives],
                                  [d.sign for d in config.drives], np.full(8, 0.03))


def test_offsets_reproduce_home_lengths_and_motion():
    rng = np.random.default_rng(7)
    lpc = per_count()
    counts = rng.integers(-10 ** 6, 10 ** 6, 8)
    home = rng.uniform(0.6, 1.2, 8)
    cal = homing.calibrate(counts, home, lpc, JOINTS, NODES, (0, 0, 0, 0, 1.57))
    assert np.allclose(cal.offsets_array + lpc * counts, home, atol=1e-12)
    # 1000 increments further: the length changes by 1000 * length_per_count.
    moved = cal.offsets_array + lpc * (counts + 1000)
    assert np.allclose(moved - home, 1000 * lpc)


def test_file_round_trip_and_timestamp(tmp_path):
    lpc = per_count()
    when = datetime.datetime(2026, 12, 14, 12, 0, tzinfo=datetime.timezone.utc)
    cal = homing.calibrate(np.arange(8), np.full(8, 0.9), lpc, JOINTS, NODES,
                           (0, 0, 0, 0, 1.57), now=when)
    path = tmp_path / 'sub' / 'cal.json'
    homing.save_calibration(cal, path)
    loaded = homing.load_calibration(path)
    assert loaded == cal
    assert datetime.datetime.fromisoformat(loaded.timestamp) == when
    homing.check_calibration(loaded, JOINTS, NODES, lpc)
    assert [p.name for p in path.parent.iterdir()] == ['cal.json']   # no temp file left


def test_invalid_calibrations_are_refused(tmp_path):
    lpc = per_count()
    cal = homing.calibrate(np.zeros(8), np.full(8, 0.9), lpc, JOINTS, NODES, (0,) * 5)
    with pytest.raises(homing.CalibrationError, match='node ids'):
        homing.check_calibration(cal, JOINTS, NODES[::-1], lpc)
    with pytest.raises(homing.CalibrationError, match='joints'):
        homing.check_calibration(cal, JOINTS[::-1], NODES, lpc)
    flipped = lpc.copy()
    flipped[0] *= -1.0
    with pytest.raises(homing.CalibrationError, match='unit parameters'):
        homing.check_calibration(cal, JOINTS, NODES, flipped)
    with pytest.raises(homing.CalibrationError, match='does not exist'):
        homing.load_calibration(tmp_path / 'none.json')
    path = tmp_path / 'bad.json'
    path.write_text('{"version": 1, "offsets": [1, 2]')
    with pytest.raises(homing.CalibrationError, match='unreadable'):
        homing.load_calibration(path)
    homing.save_calibration(cal, path)
    data = json.loads(path.read_text())
    data['offsets'][3] = None
    path.write_text(json.dumps(data))
    with pytest.raises(homing.CalibrationError, match='not finite'):
        homing.load_calibration(path)
    del data['timestamp']
    path.write_text(json.dumps(data))
    with pytest.raises(homing.CalibrationError, match='malformed'):
        homing.load_calibration(path)
    with pytest.raises(homing.CalibrationError, match='8 finite'):
        homing.calibrate(np.full(8, np.nan), np.full(8, 0.9), lpc, JOINTS, NODES, (0,) * 5)
    with pytest.raises(homing.CalibrationError, match='> 0'):
        homing.calibrate(np.zeros(8), np.full(8, -0.9), lpc, JOINTS, NODES, (0,) * 5)


def test_home_lengths_from_the_model():
    params_module = pytest.importorskip('cdpr_kinematics.params',
                                        reason='model library not installed')
    params = params_module.load_robot_params()
    config = can_config.load_can_config()
    lengths = homing.home_cable_lengths(config.home_pose, params)
    assert lengths.shape == (8,) and np.all(lengths > 0.05)
    # The centred home pose is symmetric: all eight lengths are equal.
    assert np.allclose(lengths, lengths[0])
    with pytest.raises(homing.CalibrationError, match='5 finite'):
        homing.home_cable_lengths((0, 0, np.nan, 0, 1.0), params)
    assert 'home service' in homing.how_to_home(config.home_pose)
