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
"""Timing helpers shared by the benchmark scripts (medians, interleaved rounds, p99)."""

import statistics
import timeit

import numpy as np


def median_us(func, number, repeat):
    """Return the median time per call [us] of ``func`` over ``repeat`` runs of ``number``."""
    times = timeit.repeat(func, number=number, repeat=repeat)
    return statistics.median(times) / number * 1e6


def interleaved_us(funcs, number, rounds):
    """
    Return the median time per call [us] of each function, over interleaved rounds.

    On a shared machine the load changes from second to second; interleaving
    exposes every function (and the calibration loop) to the same load.
    """
    samples = {name: [] for name in funcs}
    for _ in range(rounds):
        for name, func in funcs.items():
            samples[name].append(timeit.timeit(func, number=number) / number * 1e6)
    return {name: statistics.median(values) for name, values in samples.items()}


def median_p99_us(samples_ns):
    """Return (median, 99th percentile) [us] of durations given in nanoseconds."""
    arr = np.asarray(samples_ns, dtype=float) * 1e-3
    return float(np.median(arr)), float(np.percentile(arr, 99.0))
