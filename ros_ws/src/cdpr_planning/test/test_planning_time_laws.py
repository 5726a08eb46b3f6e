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
"""Tests of the quintic time law of Eq. (65) and its minimum-time scaling."""

import math

from cdpr_planning.time_laws import (quintic, quintic_in_time, quintic_min_duration,
                                     QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_VELOCITY,
                                     TimeLawError)
import numpy as np
import pytest


def test_quintic_boundary_conditions_rest_to_rest():
    s, ds, dds = quintic(np.array([0.0, 1.0]))
    np.testing.assert_allclose(s, [0.0, 1.0])
    np.testing.assert_allclose(ds, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(dds, [0.0, 0.0], atol=1e-12)
    # Outside [0, 1] the law holds its end values at rest.
    s, ds, dds = quintic(np.array([-0.5, 1.5]))
    np.testing.assert_allclose(s, [0.0, 1.0])
    assert np.all(ds == 0.0) and np.all(dds == 0.0)


def test_quintic_derivatives_match_finite_differences():
    tau = np.random.default_rng(1).uniform(0.01, 0.99, 50)
    h = 1e-6
    s_p, ds_p, _ = quintic(tau + h)
    s_m, ds_m, _ = quintic(tau - h)
    _, ds, dds = quintic(tau)
    np.testing.assert_allclose(ds, (s_p - s_m) / (2 * h), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(dds, (ds_p - ds_m) / (2 * h), rtol=1e-6, atol=1e-6)


def test_quintic_peaks_are_the_documented_constants():
    tau = np.linspace(0.0, 1.0, 200001)
    _, ds, dds = quintic(tau)
    assert ds.max() == pytest.approx(QUINTIC_PEAK_VELOCITY, rel=1e-9)
    assert np.abs(dds).max() == pytest.approx(QUINTIC_PEAK_ACCELERATION, rel=1e-6)


def test_quintic_in_time_scales_with_duration():
    duration = 2.5
    t = np.linspace(0.0, duration, 101)
    s, sd, sdd = quintic_in_time(t, duration)
    s1, ds1, dds1 = quintic(t / duration)
    np.testing.assert_allclose(s, s1)
    np.testing.assert_allclose(sd * duration, ds1)
    np.testing.assert_allclose(sdd * duration ** 2, dds1)


@pytest.mark.parametrize('distance, v_max, a_max', [
    (1.0, 0.1, 100.0),    # velocity limited
    (1.0, 100.0, 0.1),    # acceleration limited
    (0.3, 0.5, 1.0),
])
def test_min_duration_reaches_the_binding_limit_exactly(distance, v_max, a_max):
    duration = quintic_min_duration(distance, v_max, a_max)
    t = np.linspace(0.0, duration, 200001)
    _, sd, sdd = quintic_in_time(t, duration)
    speed = distance * sd.max()
    accel = distance * np.abs(sdd).max()
    assert speed <= v_max * (1 + 1e-9) and accel <= a_max * (1 + 1e-6)
    assert max(speed / v_max, accel / a_max) == pytest.approx(1.0, rel=1e-6)


def test_min_duration_zero_distance_and_bad_input():
    assert quintic_min_duration(0.0, 1.0, 1.0) == 0.0
    for args in [(-1.0, 1.0, 1.0), (1.0, 0.0, 1.0), (1.0, 1.0, -2.0), (math.nan, 1.0, 1.0),
                 (1.0, math.inf, 1.0)]:
        with pytest.raises(TimeLawError):
            quintic_min_duration(*args)
    with pytest.raises(TimeLawError):
        quintic_in_time(0.5, 0.0)
    with pytest.raises(TimeLawError):
        quintic(np.array([0.1, np.nan]))
