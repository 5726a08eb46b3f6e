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
"""The loop's sliding-window histograms against numpy's percentiles of the same values."""

from cdpr_control import loop_statistics
from cdpr_control.loop_statistics import bin_of, upper_edge, WindowedHistogram
import numpy as np
import pytest


def test_bins_cover_every_duration_and_edges_bound_from_above():
    rng = np.random.default_rng(2)
    values = np.concatenate([rng.integers(0, 2_000_000_000, 3000), [0, 999, 1000, 999_999,
                             1_000_000, 9_999_999, 10_000_000, 999_999_999, 10 ** 12]])
    for value in values.tolist():
        index = bin_of(value)
        assert 0 <= index < loop_statistics.N_BINS
        assert value * 1e-9 < upper_edge(index) or index == loop_statistics.N_BINS - 1
        if index:
            assert upper_edge(index - 1) <= value * 1e-9 + 1e-15
    assert bin_of(-5) == 0


@pytest.mark.parametrize('window', [50, 1000])
def test_percentiles_are_numpys_within_one_bin_over_the_window(window):
    rng = np.random.default_rng(7)
    histogram = WindowedHistogram(window)
    values = np.concatenate([rng.exponential(40_000, 3 * window),       # ~40 us
                             rng.exponential(3_000_000, window // 10)])  # a few ms
    rng.shuffle(values)
    values = values.astype(np.int64)
    for value in values.tolist():
        histogram.add(value)
    recent = np.sort(values[-window:])
    p50, p99, p999, peak = histogram.percentiles((50.0, 99.0, 99.9))
    for ours, q in ((p50, 50.0), (p99, 99.0), (p999, 99.9)):
        # The k-th smallest value, k = ceil(q n / 100) up to the rounding of q n / 100.
        rank = q * window / 100.0
        low = recent[max(0, int(np.floor(rank - 1e-9)) - 1)]
        high = recent[min(window - 1, int(np.ceil(rank + 1e-9)) - 1)]
        assert low * 1e-9 <= ours <= upper_edge(bin_of(int(high)))
    assert recent[-1] * 1e-9 <= peak <= upper_edge(bin_of(int(recent[-1])))
    assert len(histogram) == window


def test_an_empty_window_reports_zeros():
    assert WindowedHistogram(10).percentiles((50.0, 99.0)) == [0.0, 0.0, 0.0]
