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
A periodic loop on a dedicated thread with absolute deadlines (ros2_control style).

- Deadlines are absolute: the k-th cycle is due at ``t_start + k * period`` on
  CLOCK_MONOTONIC, slept to with ``clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)``:
  ``time.clock_nanosleep`` if the Python build has it, else libc's through ctypes
  (which releases the GIL while sleeping), else a sleep-until on
  ``time.monotonic_ns`` (a short sleep and a final spin of ``spin_ns``). Errors of
  one cycle never accumulate, unlike a chain of relative sleeps.
- Overruns: when a cycle ends after the next deadline, the missed deadlines are
  skipped (counted in ``overruns``), never run back to back.
- Real time when the process may: ``sched_setscheduler(SCHED_FIFO, priority)`` on
  the loop thread and ``mlockall(MCL_CURRENT | MCL_FUTURE)`` via ctypes (released by
  ``munlockall`` when the loop ends); otherwise a warning (``warnings`` list and the
  ``warn`` callback) and the loop carries on.
- Garbage collection: ``gc.freeze()`` before the loop and ``gc.disable()`` while it
  runs (restored at stop), so no automatic collector pause lands in a cycle. As GC
  is process-wide, the loop itself runs ``gc.collect(1)`` (young generations, the
  frozen objects are not scanned) right after a callback every
  ``gc_collect_period`` seconds, when at least ``gc_min_slack`` is left before the
  next deadline; so cyclic garbage of a long run is still collected, at a known
  place of the cycle (counted in the compute time).
- GIL hand-over: a thread that holds the GIL keeps it for up to the interpreter's
  switch interval (5 ms by default) before the woken loop thread gets it; the loop
  lowers it (``sys.setswitchinterval``, process-wide, default 200 us) while it
  runs and restores it at stop. Work in other threads still delays a cycle by up to
  that interval or one long C call holding the GIL: keep them short. Worse, a
  normal-priority thread that the OS preempts while it holds the GIL stalls the
  loop for a scheduler time slice (priority inversion through the GIL, measured
  as multi-ms outliers on a loaded machine by ``benchmarks/bench_loop.py``):
  threads that share the process with the loop should wake up rarely.
- Statistics of the last ``stats_window`` cycles from sliding-window histograms
  (:mod:`cdpr_control.loop_statistics`, O(1) per cycle): period error (wake-up
  time minus deadline) percentiles, jitter, compute time, overruns.
"""

import ctypes
import ctypes.util
import gc
import os
import sys
import threading
import time

from cdpr_control.loop_statistics import WindowedHistogram
import numpy as np

MCL_CURRENT = 1
MCL_FUTURE = 2


class RealtimeLoopError(ValueError):
    """Invalid loop parameters."""


def _sleep_until_factory(spin_ns):
    clock_nanosleep = getattr(time, 'clock_nanosleep', None)
    timer_abstime = getattr(time, 'TIMER_ABSTIME', None)
    if clock_nanosleep is not None and timer_abstime is not None:
        clock = time.CLOCK_MONOTONIC

        def sleep_until(deadline_ns):
            now = time.monotonic_ns()
            if deadline_ns > now:
                clock_nanosleep(clock, timer_abstime, deadline_ns / 1e9)
        return sleep_until, 'clock_nanosleep'
    libc = _libc()
    if libc is not None and hasattr(libc, 'clock_nanosleep'):
        class Timespec(ctypes.Structure):
            _fields_ = [('tv_sec', ctypes.c_long), ('tv_nsec', ctypes.c_long)]
        spec = Timespec()
        clock_id = getattr(time, 'CLOCK_MONOTONIC', 1)
        call = libc.clock_nanosleep

        def sleep_until(deadline_ns):
            spec.tv_sec, spec.tv_nsec = divmod(deadline_ns, 1_000_000_000)
            call(clock_id, 1, ctypes.byref(spec), None)   # 1 = TIMER_ABSTIME
        return sleep_until, 'libc clock_nanosleep'

    def sleep_until(deadline_ns):
        remaining = deadline_ns - time.monotonic_ns()
        if remaining > spin_ns:
            time.sleep((remaining - spin_ns) / 1e9)
        while time.monotonic_ns() < deadline_ns:
            pass
    return sleep_until, 'sleep+spin'


def _libc():
    name = ctypes.util.find_library('c')
    if name is None:
        return None
    try:
        return ctypes.CDLL(name, use_errno=True)
    except OSError:     # no libc to load: fall back to time.sleep
        return None


class RealtimeLoop:
    """
    Run ``callback(t, period_error)`` every ``period`` seconds on its own thread.

    Parameters
    ----------
    callback : callable
        ``callback(time_s, deadline_s)``: time_s is the wake-up time on the monotonic
        clock [s], deadline_s the deadline of this cycle [s]. An exception stops the
        loop; it is kept in ``error``.
    period : float
        Cycle period [s] (1e-3 for 1 kHz).
    realtime : bool
        Try SCHED_FIFO and mlockall.
    priority : int
        SCHED_FIFO priority (1..99).
    stats_window : int
        Number of cycles kept for the statistics.
    warn : callable, optional
        ``warn(message)`` for fallbacks (default: kept in ``warnings`` only).
    name : str
        Thread name.
    spin_ns : int
        Final busy-wait of the plain sleep fallback [ns].
    switch_interval : float or None
        Interpreter switch interval while the loop runs [s] (None: unchanged).
    gc_collect_period : float or None
        Interval of the loop's own young-generation collections [s] (None: never).
    gc_min_slack : float
        Time left before the next deadline needed to run such a collection [s].
    background : callable, optional
        ``background(now_s, next_deadline_s) -> bool``, called on the loop thread
        after every cycle: work that must not run concurrently with the loop (in
        CPython another thread contends for the GIL and preempts the cycle), done
        in the cycle's slack instead. It decides itself whether the slack suffices
        (the controller's publisher, :mod:`cdpr_hardware_interface.loop_publisher`); its time
        is measured apart from the cycle's (``background_p99``) and an overrun it
        causes is counted in ``background_overruns`` too.
    on_error : callable, optional
        ``on_error(exception)`` on the loop thread when the callback raised, before
        the thread ends (bring the hardware to its safe state there).
    clock_ns, sleep_until : callable, optional
        Both or neither: ``clock_ns() -> int``, the monotonic time [ns], and
        ``sleep_until(deadline_ns)``, which returns once ``clock_ns()`` has reached the
        deadline. Default: ``time.monotonic_ns`` and the absolute sleep above. The tests
        pass a simulated clock, so that the deadline grid, the skipped periods and the
        overrun counts are checked exactly, independently of the machine's load.

    """

    def __init__(self, callback, period=1e-3, realtime=True, priority=80, stats_window=120000,
                 warn=None, name='cdpr_rt_loop', spin_ns=50_000, switch_interval=2e-4,
                 gc_collect_period=1.0, gc_min_slack=5e-4, background=None, on_error=None,
                 clock_ns=None, sleep_until=None):
        """Validate the parameters and allocate the statistics buffers."""
        if (clock_ns is None) != (sleep_until is None):
            raise RealtimeLoopError('clock_ns and sleep_until go together: give both or neither')
        if clock_ns is not None and not (callable(clock_ns) and callable(sleep_until)):
            raise RealtimeLoopError('clock_ns and sleep_until must be callables, got %r and %r'
                                    % (clock_ns, sleep_until))
        period = float(period)
        if not np.isfinite(period) or not 1e-5 <= period <= 10.0:
            raise RealtimeLoopError('period must be in [1e-5, 10] s, got %r' % period)
        if not 1 <= int(priority) <= 99:
            raise RealtimeLoopError('priority must be in 1..99, got %r' % priority)
        if int(stats_window) < 10:
            raise RealtimeLoopError('stats_window must be >= 10, got %r' % stats_window)
        if switch_interval is not None and not 1e-6 <= float(switch_interval) <= 0.1:
            raise RealtimeLoopError('switch_interval must be in [1e-6, 0.1] s, got %r'
                                    % switch_interval)
        self.switch_interval = switch_interval
        self.background = background
        self.on_error = on_error
        self.background_overruns = 0
        if gc_collect_period is not None and not float(gc_collect_period) > 0.0:
            raise RealtimeLoopError('gc_collect_period must be > 0 s or None, got %r'
                                    % gc_collect_period)
        self.gc_collect_period = gc_collect_period
        self.gc_min_slack = float(gc_min_slack)
        self.gc_collections = 0
        self.callback = callback
        self.period = period
        self.period_ns = int(round(period * 1e9))
        self.realtime = bool(realtime)
        self.priority = int(priority)
        self.name = name
        self.warnings = []
        self._warn = warn
        self._window = int(stats_window)
        # Sliding-window histograms of integer ns (loop_statistics: no numpy, O(1)).
        self._lateness = WindowedHistogram(self._window)     # wake-up minus deadline
        self._jitter = WindowedHistogram(self._window)       # |change of the lateness|
        self._compute = WindowedHistogram(self._window)      # callback duration
        self._background = WindowedHistogram(self._window)   # background duration
        self.cycles = 0
        self.overruns = 0
        self.error = None
        self.sched_fifo = False
        self.memory_locked = False
        self.memory_lock_granted = False
        if clock_ns is None:
            self._clock_ns = time.monotonic_ns
            self._sleep_until, self.sleep_method = _sleep_until_factory(spin_ns)
        else:
            self._clock_ns, self._sleep_until = clock_ns, sleep_until
            self.sleep_method = 'injected clock'
        self._running = threading.Event()
        self._thread = None

    # --------------------------------------------------------------- control
    def start(self):
        """Start the loop thread (once)."""
        if self._thread is not None:
            raise RuntimeError('RealtimeLoop already started')
        self._running.set()
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        self._thread.start()

    def request_stop(self):
        """Ask the loop to end after its current cycle, without waiting (also from it)."""
        self._running.clear()

    def stop(self, timeout=2.0):
        """Ask the loop to end after its current cycle and join the thread."""
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout)
            if self._thread.is_alive():
                raise RuntimeError('RealtimeLoop thread did not stop within %g s' % timeout)

    @property
    def running(self):
        """Whether the loop thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def _note(self, message):
        self.warnings.append(message)
        if self._warn is not None:
            self._warn(message)

    def _enter_realtime(self):
        if not self.realtime:
            return
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.priority))
            self.sched_fifo = True
        except (AttributeError, OSError) as exc:
            self._note('SCHED_FIFO not permitted (%s): running with normal priority' % exc)
        libc = _libc()
        if libc is None or not hasattr(libc, 'mlockall'):
            self._note('mlockall not available: memory not locked')
            return
        if libc.mlockall(MCL_CURRENT | MCL_FUTURE) == 0:
            self.memory_locked = True
            self.memory_lock_granted = True
        else:
            errno = ctypes.get_errno()
            self._note('mlockall not permitted (%s): memory not locked' % os.strerror(errno))

    # ------------------------------------------------------------------ loop
    def _run(self):
        self._enter_realtime()
        gc_was_enabled = gc.isenabled()
        gc.collect()
        if hasattr(gc, 'freeze'):
            gc.freeze()
        gc.disable()
        old_interval = sys.getswitchinterval()
        if self.switch_interval is not None:
            sys.setswitchinterval(float(self.switch_interval))
        period_ns = self.period_ns
        add_lateness, add_jitter = self._lateness.add, self._jitter.add
        add_compute, add_background = self._compute.add, self._background.add
        previous_late = None
        callback, sleep_until, now_ns = self.callback, self._sleep_until, self._clock_ns
        background = self.background
        deadline = now_ns() + period_ns
        collect_ns = (None if self.gc_collect_period is None
                      else int(self.gc_collect_period * 1e9))
        slack_ns = int(self.gc_min_slack * 1e9)
        next_collect = deadline if collect_ns is None else deadline + collect_ns
        try:
            while self._running.is_set():
                sleep_until(deadline)
                woke = now_ns()
                try:
                    callback(woke * 1e-9, deadline * 1e-9)
                except BaseException as exc:   # noqa: B902 - kept, loop ends, caller reads it
                    self.error = exc
                    self._running.clear()
                    if self.on_error is not None:
                        self.on_error(exc)
                    break
                done = cycle_done = now_ns()
                if background is not None:
                    try:
                        background(done * 1e-9, (deadline + period_ns) * 1e-9)
                    except BaseException as exc:   # noqa: B902 - as for the callback
                        self.error = exc
                        self._running.clear()
                        if self.on_error is not None:
                            self.on_error(exc)
                        break
                    done = now_ns()
                add_background(done - cycle_done)
                if collect_ns is not None and done >= next_collect and \
                        deadline + period_ns - done > slack_ns:
                    gc.collect(1)
                    self.gc_collections += 1
                    next_collect = done + collect_ns
                    done = now_ns()
                late = woke - deadline
                add_lateness(late)
                if previous_late is not None:
                    add_jitter(late - previous_late if late > previous_late
                               else previous_late - late)
                previous_late = late
                add_compute(cycle_done - woke)
                self.cycles += 1
                deadline += period_ns
                if done >= deadline:
                    # Skip the missed deadlines: next one strictly in the future.
                    missed = (done - deadline) // period_ns + 1
                    self.overruns += int(missed)
                    if cycle_done < deadline:
                        self.background_overruns += int(missed)
                    deadline += int(missed) * period_ns
        finally:
            sys.setswitchinterval(old_interval)
            if self.memory_locked:
                libc = _libc()
                if libc is not None and libc.munlockall() == 0:
                    self.memory_locked = False
            if gc_was_enabled:
                gc.enable()
            if hasattr(gc, 'unfreeze'):
                gc.unfreeze()

    # ----------------------------------------------------------------- stats
    def stats(self):
        """
        Return a snapshot of the loop statistics (plain Python numbers, seconds).

        Keys: cycles, overruns, overrun_ratio, period_error_p50/p99/p999/max (wake-up
        minus deadline), period_jitter_p50/p99/p999 (|period - nominal| between
        consecutive wake-ups), compute_p50/p99/max (the callback), background_p50/p99/max
        and background_overruns (the background work), sched_fifo, memory_locked (now),
        memory_lock_granted (at start), gc_collections, sleep_method. The timings are
        over the last ``stats_window`` cycles, from histograms
        (:mod:`cdpr_control.loop_statistics`): each value is the upper edge of its
        bin (1 us below 1 ms, 10 us below 10 ms). Plain Python, no numpy: the loop's
        own process may call it without keeping the loop from the GIL.
        """
        out = {'cycles': int(self.cycles), 'overruns': int(self.overruns),
               'overrun_ratio': (self.overruns / (self.cycles + self.overruns)
                                 if self.cycles else 0.0),
               'sched_fifo': self.sched_fifo, 'memory_locked': self.memory_locked,
               'memory_lock_granted': self.memory_lock_granted,
               'gc_collections': int(self.gc_collections),
               'background_overruns': int(self.background_overruns),
               'sleep_method': self.sleep_method}
        p50, p99, p999, peak = self._lateness.percentiles((50.0, 99.0, 99.9))
        j50, j99, j999, _ = self._jitter.percentiles((50.0, 99.0, 99.9))
        c50, c99, c_max = self._compute.percentiles((50.0, 99.0))
        b50, b99, b_max = self._background.percentiles((50.0, 99.0))
        out.update(period_error_p50=p50, period_error_p99=p99, period_error_p999=p999,
                   period_error_max=peak, period_jitter_p50=j50, period_jitter_p99=j99,
                   period_jitter_p999=j999, compute_p50=c50, compute_p99=c99,
                   compute_max=c_max, background_p50=b50, background_p99=b99,
                   background_max=b_max)
        return out
