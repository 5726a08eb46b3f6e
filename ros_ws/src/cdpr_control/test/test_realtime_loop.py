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
Tests of the real-time loop runner (behaviour, never timings).

The machine is shared, so no test asserts a latency; they assert the structure:
absolute deadlines on a fixed grid, skipped (not bunched) cycles after an overrun,
statistics, clean stop, errors kept, GC restored.
"""

import gc
import sys
import time
import weakref

from cdpr_control.realtime_loop import RealtimeLoop, RealtimeLoopError
import numpy as np
import pytest


def _run(loop, seconds):
    loop.start()
    time.sleep(seconds)
    loop.stop()


def test_deadlines_are_on_an_absolute_grid():
    deadlines = []
    loop = RealtimeLoop(lambda now, deadline: deadlines.append(deadline), period=2e-3,
                        realtime=False)
    _run(loop, 0.1)
    assert len(deadlines) >= 5
    steps = np.diff(deadlines) / 2e-3
    # Every deadline is start + k * period: steps are whole numbers of periods.
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    assert np.all(np.round(steps) >= 1)
    stats = loop.stats()
    assert stats['cycles'] == len(deadlines)
    assert stats['period_error_p50'] >= 0.0      # never woken before the deadline
    assert not loop.running


def test_overrun_skips_missed_cycles_instead_of_bunching():
    deadlines = []
    woke = []

    def slow(now, deadline):
        woke.append(now)
        deadlines.append(deadline)
        if len(deadlines) == 3:
            time.sleep(0.0105)                     # about 5 periods of 2 ms

    loop = RealtimeLoop(slow, period=2e-3, realtime=False)
    _run(loop, 0.08)
    stats = loop.stats()
    assert stats['overruns'] >= 4
    gap = (deadlines[3] - deadlines[2]) / 2e-3
    assert gap == pytest.approx(round(gap), abs=1e-6) and round(gap) >= 5
    # The cycle after the overrun runs once at its own deadline, not back to back.
    assert woke[3] >= deadlines[3] - 1e-6
    assert stats['overrun_ratio'] == pytest.approx(
        stats['overruns'] / (stats['cycles'] + stats['overruns']))


def test_callback_exception_stops_the_loop_and_is_kept():
    def boom(now, deadline):
        raise RuntimeError('sensor gone')

    loop = RealtimeLoop(boom, period=1e-3, realtime=False)
    gc_enabled = gc.isenabled()
    interval = sys.getswitchinterval()
    _run(loop, 0.02)
    assert isinstance(loop.error, RuntimeError)
    assert not loop.running
    assert gc.isenabled() == gc_enabled            # GC restored after the loop
    assert sys.getswitchinterval() == interval     # and the switch interval


def test_realtime_request_falls_back_with_a_warning_or_succeeds():
    messages = []
    loop = RealtimeLoop(lambda now, deadline: None, period=1e-3, realtime=True, priority=10,
                        warn=messages.append)
    loop.start()
    give_up = time.monotonic() + 5.0            # mlockall of a big process takes a while
    while loop.stats()['cycles'] < 5 and time.monotonic() < give_up:
        time.sleep(0.01)
    locked = loop.memory_locked
    loop.stop()
    # Either the process may use SCHED_FIFO / mlockall, or it says that it could not.
    assert loop.sched_fifo or any('SCHED_FIFO' in m for m in messages)
    assert locked or any('mlockall' in m for m in messages)
    assert loop.stats()['cycles'] >= 5
    assert not loop.memory_locked                # released when the loop ended


def test_statistics_window_wraps_and_empty_stats():
    loop = RealtimeLoop(lambda now, deadline: None, period=1e-3, realtime=False,
                        stats_window=10)
    assert loop.stats()['cycles'] == 0 and loop.stats()['period_error_p99'] == 0.0
    _run(loop, 0.05)
    stats = loop.stats()
    assert stats['cycles'] > 10
    assert stats['period_error_p50'] <= stats['period_error_p99'] <= stats['period_error_max']
    assert stats['compute_p50'] <= stats['compute_max']


def test_bad_parameters_and_double_start():
    with pytest.raises(RealtimeLoopError):
        RealtimeLoop(lambda now, deadline: None, period=0.0)
    with pytest.raises(RealtimeLoopError):
        RealtimeLoop(lambda now, deadline: None, period=float('nan'))
    with pytest.raises(RealtimeLoopError):
        RealtimeLoop(lambda now, deadline: None, priority=0)
    with pytest.raises(RealtimeLoopError):
        RealtimeLoop(lambda now, deadline: None, switch_interval=0.0)
    loop = RealtimeLoop(lambda now, deadline: None, realtime=False)
    loop.start()
    with pytest.raises(RuntimeError):
        loop.start()
    loop.stop()


class _Node:
    """A reference cycle: freed only by the garbage collector."""

    def __init__(self):
        self.me = self


def test_loop_collects_cyclic_garbage_although_gc_is_disabled():
    refs = []

    def make_garbage(now, deadline):
        refs.append(weakref.ref(_Node()))

    loop = RealtimeLoop(make_garbage, period=1e-3, realtime=False, gc_collect_period=0.02)
    loop.start()
    time.sleep(0.2)
    alive = sum(r() is not None for r in refs[:-30])
    collections = loop.gc_collections
    assert not gc.isenabled()                      # automatic collection paused
    loop.stop()
    assert collections >= 3
    assert alive <= 0.2 * len(refs[:-30])          # old cycles were collected
    assert loop.stats()['gc_collections'] == collections


def test_background_runs_after_each_cycle_and_is_timed_apart():
    order = []
    calls = []

    def cycle(now, deadline):
        order.append('cycle')

    def background(now, next_deadline):
        order.append('background')
        calls.append(next_deadline - now)
        return True

    loop = RealtimeLoop(cycle, period=2e-3, realtime=False, background=background)
    _run(loop, 0.05)
    assert order[:4] == ['cycle', 'background', 'cycle', 'background']
    assert len(calls) >= 5 and all(left < 2e-3 for left in calls)   # before the next deadline
    stats = loop.stats()
    assert stats['background_p50'] >= 0.0 and stats['background_overruns'] == 0


def test_a_slow_background_overrun_is_counted_as_its_own():
    def background(now, next_deadline):
        if background.calls in (2, 12, 22):
            time.sleep(0.0065)                     # past the next deadlines
        background.calls += 1
    background.calls = 0
    loop = RealtimeLoop(lambda now, deadline: None, period=2e-3, realtime=False,
                        background=background)
    _run(loop, 0.12)
    stats = loop.stats()
    # The machine is shared: a late wake-up may make one of them the cycle's own
    # overrun, and other overruns happen too; but the background's are counted apart.
    assert 3 <= stats['background_overruns'] <= stats['overruns']


def test_on_error_runs_on_the_loop_thread_before_it_ends():
    seen = []

    def cycle(now, deadline):
        raise RuntimeError('drive lost')

    loop = RealtimeLoop(cycle, period=1e-3, realtime=False,
                        on_error=lambda error: seen.append(repr(error)))
    _run(loop, 0.03)
    assert seen == ["RuntimeError('drive lost')"]
    assert isinstance(loop.error, RuntimeError) and not loop.running
