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
Percentiles of a real-time loop's timings over its last cycles, in O(1) per cycle.

A sliding-window histogram of integer nanoseconds: the loop thread adds one
value per cycle (a bin index, two list updates: about a microsecond), and a
reader computes percentiles by walking the bins in plain Python. No numpy on
either side, on purpose: ``numpy.percentile`` over 10 000 samples takes about
3 ms here, in many short calls that release the GIL, and a thread that releases
the GIL that often keeps the loop thread waiting for it (the reader runs in the
loop's own process).

Bins: 1 us below 1 ms, 10 us below 10 ms, 1 ms below 1 s, then one overflow bin.
A percentile is reported as the upper edge of its bin (never below the true
value, at most one bin above it).
"""

#: (end of the range [ns], bin width [ns]) of the bin ranges, in order.
RANGES = ((1_000_000, 1_000), (10_000_000, 10_000), (1_000_000_000, 1_000_000))
_STARTS = []
_first = 0
_low = 0
for _end, _width in RANGES:
    _STARTS.append((_low, _end, _width, _first))
    _first += (_end - _low) // _width
    _low = _end
#: Number of bins, the overflow bin included.
N_BINS = _first + 1
del _end, _width, _first, _low


def bin_of(value_ns):
    """Return the bin index of a duration [ns] (negative durations count as 0)."""
    if value_ns < 1_000_000:
        return value_ns // 1_000 if value_ns > 0 else 0
    for low, end, width, first in _STARTS[1:]:
        if value_ns < end:
            return first + (value_ns - low) // width
    return N_BINS - 1


def upper_edge(index):
    """Return the upper edge of bin ``index`` [s] (inf for the overflow bin)."""
    for low, end, width, first in _STARTS:
        count = (end - low) // width
        if index < first + count:
            return (low + (index - first + 1) * width) * 1e-9
    return float('inf')


class WindowedHistogram:
    """
    Histogram of the last ``window`` durations added (loop thread: :meth:`add`).

    Parameters
    ----------
    window : int
        Number of values kept (>= 1).

    """

    def __init__(self, window):
        """Allocate the bins and the ring of bin indices."""
        self.window = int(window)
        if self.window < 1:
            raise ValueError('window must be >= 1, got %r' % window)
        self._counts = [0] * N_BINS
        self._ring = [0] * self.window
        self._next = 0
        self.added = 0

    def add(self, value_ns):
        """Add one duration [ns] (the oldest one leaves a full window)."""
        index = bin_of(value_ns)
        slot = self._next
        if self.added >= self.window:
            self._counts[self._ring[slot]] -= 1
        self._ring[slot] = index
        self._counts[index] += 1
        self._next = slot + 1 if slot + 1 < self.window else 0
        self.added += 1

    def __len__(self):
        """Return the number of values in the window."""
        return min(self.added, self.window)

    def percentiles(self, quantiles):
        """
        Return the upper bin edges [s] of the ``quantiles`` (0..100), and of the maximum.

        Returns
        -------
        list of float
            One per quantile, then the maximum's bin edge (0.0 for an empty window).

        """
        n = len(self)
        if n == 0:
            return [0.0] * (len(quantiles) + 1)
        counts = list(self._counts)       # one copy: the loop may add meanwhile
        targets = sorted((max(1, -(-q * n // 100)), k) for k, q in enumerate(quantiles))
        out = [0.0] * len(quantiles)
        cumulative = 0
        position = 0
        highest = 0
        for index, count in enumerate(counts):
            if not count:
                continue
            highest = index
            cumulative += count
            while position < len(targets) and cumulative >= targets[position][0]:
                out[targets[position][1]] = upper_edge(index)
                position += 1
        for k in range(position, len(targets)):      # a concurrent add: the top bin
            out[targets[k][1]] = upper_edge(highest)
        return out + [upper_edge(highest)]
