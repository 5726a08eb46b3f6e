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

The loop runs on a simulated clock (``clock_ns`` and ``sleep_until`` injected): a
sleep jumps to its deadline (plus a chosen wake-up latency), a callback "takes"
the time it advances the clock by. So the deadline grid, the skipped periods after
an overrun, the overrun counts and the statistics are asserted exactly, whatever the
load of the machine. One test runs the default clock (CLOCK_MONOTONIC) and asserts
only the structure: deadlines on the grid, never woken before a deadline.
"""

import gc
import sys
import threading
import time
import weakref

from cdpr_control.realtime_loop import RealtimeLoop, RealtimeLoopError
import numpy as np
import pytest

#: Start of the simulated clock [ns] (any value: the loop only uses differences).
T0_NS = 5_000_000_000
#: Bound of every wait for the loop thread [s]: a safeguard, never reached by a passing test.
WAIT_S = 60.0


class FakeClock:
    """
    A simulated monotonic clock [ns] for :class:`RealtimeLoop`.

    ``sleep_until`` jumps to the deadline plus ``latency_ns(k)`` (the k-th sleep's
    wake-up latency [ns], default 0); ``advance`` is the time a callback takes.
    """

    def __init__(self, latency_ns=None):
        self.now = T0_NS
        self.latency_ns = latency_ns or (lambda k: 0)
        self.sleeps = []

    def __call__(self):
        return self.now

    def sleep_until(self, deadline_ns):
        self.now = max(self.now, deadline_ns + self.latency_ns(len(self.sleeps)))
        self.sleeps.append(deadline_ns)

    def advance(self, seconds):
        self.now += int(round(seconds * 1e9))


def _wait_until(condition):
    give_up = time.monotonic() + WAIT_S
    while not condition():
        assert time.monotonic() < give_up, 'the loop thread did not get there'
        time.sleep(1e-3)


def _run_cycles(callback, cycles, clock, loop_box=None, **options):
    """
    Run exactly ``cycles`` cycles of a loop on ``clock``; return the stopped loop.

    ``loop_box``: a list that gets the loop before it starts (for callbacks that read it).
    """
    def counted(now, deadline):
        callback(now, deadline)
        if loop.cycles == cycles - 1:       # loop.cycles counts the cycles before this one
            loop.request_stop()

    options.setdefault('realtime', False)
    loop = RealtimeLoop(counted, clock_ns=clock, sleep_until=clock.sleep_until, **options)
    if loop_box is not None:
        loop_box.append(loop)
    loop.start()
    _wait_until(lambda: not loop.running)
    loop.stop()
    assert loop.error is None
    return loop


def test_deadlines_are_on_an_absolute_grid_and_latency_does_not_accumulate():
    period_ns = 2_000_000
    clock = FakeClock(latency_ns=lambda k: 30_500 + 1_000 * (k % 3))   # 30.5..32.5 us late
    woke, deadlines = [], []

    def cycle(now, deadline):
        woke.append(now)
        deadlines.append(deadline)
        clock.advance(0.3e-3)

    loop = _run_cycles(cycle, 50, clock, period=2e-3)
    # The k-th deadline is start + (k + 1) periods: late wake-ups and the compute time
    # never shift the grid (unlike a chain of relative sleeps).
    expected = T0_NS + period_ns * np.arange(1, 51)
    np.testing.assert_array_equal(clock.sleeps, expected)
    np.testing.assert_allclose(deadlines, expected * 1e-9, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.subtract(woke, deadlines),
                               [30.5e-6 + 1e-6 * (k % 3) for k in range(50)], atol=1e-9)
    stats = loop.stats()
    assert stats['cycles'] == 50 and stats['overruns'] == 0
    assert stats['sleep_method'] == 'injected clock'
    # Histogram bins of 1 us, reported by their upper edges.
    assert stats['period_error_p50'] == pytest.approx(32e-6)
    assert stats['period_error_max'] == pytest.approx(33e-6)
    assert stats['period_jitter_p99'] == pytest.approx(3e-6)     # 2 us: bin [2, 3) us
    assert stats['compute_p50'] == pytest.approx(301e-6)
    assert not loop.running


def test_default_clock_deadlines_on_the_monotonic_grid():
    deadlines, woke = [], []

    def cycle(now, deadline):
        woke.append(now)
        deadlines.append(deadline)

    loop = RealtimeLoop(cycle, period=2e-3, realtime=False)
    loop.start()
    _wait_until(lambda: loop.cycles >= 5)
    loop.stop()
    steps = np.diff(deadlines) / 2e-3
    # Every deadline is start + k * period (whole numbers of periods, skipped ones
    # after an overrun of the loaded machine), and no cycle woke before its deadline.
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    assert np.all(np.round(steps) >= 1)
    assert all(w >= d - 1e-9 for w, d in zip(woke, deadlines))
    assert loop.stats()['cycles'] == len(deadlines)
    assert loop.sleep_method != 'injected clock'


def test_overrun_skips_missed_cycles_instead_of_bunching():
    clock = FakeClock()
    woke, deadlines = [], []

    def slow(now, deadline):
        woke.append(now)
        deadlines.append(deadline)
        if len(deadlines) == 3:
            clock.advance(10.5e-3)                # 5.25 periods of 2 ms

    loop = _run_cycles(slow, 10, clock, period=2e-3)
    stats = loop.stats()
    # The third cycle ends 10.5 ms after its deadline: the next 5 deadlines have
    # passed (overruns), the 6th period is the next cycle, run once at its deadline.
    assert stats['overruns'] == 5
    gaps = np.round(np.diff(deadlines) / 2e-3).astype(int).tolist()
    assert gaps == [1, 1, 6, 1, 1, 1, 1, 1, 1]
    assert woke[3] == pytest.approx(deadlines[3], abs=1e-12)
    assert stats['cycles'] == 10
    assert stats['overrun_ratio'] == pytest.approx(5 / 15)
    assert stats['background_overruns'] == 0


def test_an_overrun_ending_exactly_on_a_deadline_skips_it():
    clock = FakeClock()
    deadlines = []

    def cycle(now, deadline):
        deadlines.append(deadline)
        if len(deadlines) == 2:
            clock.advance(2e-3)                   # ends exactly at the next deadline

    loop = _run_cycles(cycle, 4, clock, period=2e-3)
    # A deadline that is due (not strictly in the future) when the cycle ends is missed.
    assert loop.overruns == 1
    assert np.round(np.diff(deadlines) / 2e-3).astype(int).tolist() == [1, 2, 1]


def test_callback_exception_stops_the_loop_and_is_kept():
    clock = FakeClock()

    def boom(now, deadline):
        raise RuntimeError('sensor gone')

    loop = RealtimeLoop(boom, period=1e-3, realtime=False, clock_ns=clock,
                        sleep_until=clock.sleep_until)
    gc_enabled = gc.isenabled()
    interval = sys.getswitchinterval()
    loop.start()
    _wait_until(lambda: not loop.running)
    loop.stop()
    assert isinstance(loop.error, RuntimeError)
    assert loop.cycles == 0 and len(clock.sleeps) == 1   # no further cycle after it
    assert gc.isenabled() == gc_enabled            # GC restored after the loop
    assert sys.getswitchinterval() == interval     # and the switch interval


def test_realtime_request_falls_back_with_a_warning_or_succeeds():
    messages = []
    locked = []
    box = []
    loop = _run_cycles(lambda now, deadline: locked.append(box[0].memory_locked), 5,
                       FakeClock(), loop_box=box, period=1e-3, realtime=True, priority=10,
                       warn=messages.append)
    # Either the process may use SCHED_FIFO / mlockall, or it says that it could not.
    assert loop.sched_fifo or any('SCHED_FIFO' in m for m in messages)
    assert all(locked) or any('mlockall' in m for m in messages)
    assert loop.stats()['cycles'] == 5
    assert not loop.memory_locked                # released when the loop ended


def test_statistics_window_wraps_and_empty_stats():
    # Wake-up latency: 500.5 us for the first 20 cycles, 10.5 us after.
    clock = FakeClock(latency_ns=lambda k: 500_500 if k < 20 else 10_500)
    loop = RealtimeLoop(lambda now, deadline: None, period=1e-3, realtime=False,
                        stats_window=10, clock_ns=clock, sleep_until=clock.sleep_until)
    assert loop.stats()['cycles'] == 0 and loop.stats()['period_error_p99'] == 0.0
    loop = _run_cycles(lambda now, deadline: None, 40, clock, period=1e-3, stats_window=10)
    stats = loop.stats()
    assert stats['cycles'] == 40
    # Only the last 10 cycles count: the early 500 us are out of the window.
    assert stats['period_error_p50'] == stats['period_error_max'] == pytest.approx(11e-6)
    assert stats['period_jitter_p99'] == pytest.approx(1e-6)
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
    with pytest.raises(RealtimeLoopError, match='both or neither'):
        RealtimeLoop(lambda now, deadline: None, clock_ns=time.monotonic_ns)
    with pytest.raises(RealtimeLoopError, match='callables'):
        RealtimeLoop(lambda now, deadline: None, clock_ns=1, sleep_until=2)
    clock = FakeClock()
    started = threading.Event()
    loop = RealtimeLoop(lambda now, deadline: started.set(), realtime=False,
                        clock_ns=clock, sleep_until=clock.sleep_until)
    loop.start()
    with pytest.raises(RuntimeError):
        loop.start()
    assert started.wait(WAIT_S)
    loop.stop(timeout=WAIT_S)
    assert not loop.running


class _Node:
    """A reference cycle: freed only by the garbage collector."""

    def __init__(self):
        self.me = self


def test_loop_collects_cyclic_garbage_although_gc_is_disabled():
    clock = FakeClock()
    refs = []
    collected_at = []
    gc_enabled_in_loop = []

    def make_garbage(now, deadline):
        if box[0].gc_collections > len(collected_at):
            collected_at.append(box[0].cycles - 1)
        gc_enabled_in_loop.append(gc.isenabled())
        refs.append(weakref.ref(_Node()))
        clock.advance(0.1e-3)                      # 0.9 ms slack left: enough (0.5 ms)

    box = []
    loop = _run_cycles(make_garbage, 100, clock, loop_box=box, period=1e-3,
                       gc_collect_period=0.02)
    # A collection when 20 ms have passed since the first deadline (the last one),
    # right after a cycle: cycles 20, 40, 60 and 80 (the 0.1 ms compute included).
    assert collected_at == [20, 40, 60, 80]
    assert loop.stats()['gc_collections'] == 4
    assert not any(gc_enabled_in_loop)             # automatic collection paused
    alive = sum(r() is not None for r in refs[:80])
    assert alive == 0                              # the cycles before the last collection
    assert loop.overruns == 0


def test_no_collection_without_the_slack_for_it():
    clock = FakeClock()
    loop = _run_cycles(lambda now, deadline: clock.advance(0.6e-3), 100, clock,
                       period=1e-3, gc_collect_period=0.02, gc_min_slack=5e-4)
    # 0.4 ms left before each next deadline, less than gc_min_slack: never collected.
    assert loop.gc_collections == 0 and loop.overruns == 0


def test_background_runs_after_each_cycle_and_is_timed_apart():
    clock = FakeClock()
    order = []
    calls = []

    def cycle(now, deadline):
        order.append('cycle')
        clock.advance(0.2e-3)

    def background(now, next_deadline):
        order.append('background')
        calls.append((now, next_deadline))
        clock.advance(0.5e-3)
        return True

    loop = _run_cycles(cycle, 20, clock, period=2e-3, background=background)
    assert order == ['cycle', 'background'] * 20
    # It gets the time after the cycle and the next deadline.
    deadlines = (T0_NS + 2_000_000 * np.arange(1, 21)) * 1e-9
    np.testing.assert_allclose([c[0] for c in calls], deadlines + 0.2e-3, atol=1e-9)
    np.testing.assert_allclose([c[1] for c in calls], deadlines + 2e-3, atol=1e-9)
    stats = loop.stats()
    assert stats['compute_p50'] == pytest.approx(201e-6)      # the cycle only
    assert stats['background_p50'] == pytest.approx(501e-6)
    assert stats['overruns'] == stats['background_overruns'] == 0


def test_a_slow_background_overrun_is_counted_as_its_own():
    clock = FakeClock()

    def cycle(now, deadline):
        if box[0].cycles == 30:
            clock.advance(5e-3)                    # the cycle's own overrun: 2 periods

    def background(now, next_deadline):
        if background.calls in (2, 12, 22):
            clock.advance(6.5e-3)                  # past the next 3 deadlines
        background.calls += 1
    background.calls = 0
    box = []
    loop = _run_cycles(cycle, 40, clock, loop_box=box, period=2e-3, background=background)
    stats = loop.stats()
    assert stats['background_overruns'] == 9
    assert stats['overruns'] == 9 + 2


def test_on_error_runs_on_the_loop_thread_before_it_ends():
    clock = FakeClock()
    seen = []

    def cycle(now, deadline):
        raise RuntimeError('drive lost')

    loop = RealtimeLoop(cycle, period=1e-3, realtime=False, clock_ns=clock,
                        sleep_until=clock.sleep_until,
                        on_error=lambda error: seen.append(
                            (repr(error), threading.current_thread().name)))
    loop.start()
    _wait_until(lambda: not loop.running)
    loop.stop()
    assert seen == [("RuntimeError('drive lost')", 'cdpr_rt_loop')]
    assert isinstance(loop.error, RuntimeError) and not loop.running
