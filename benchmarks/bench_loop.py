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
Benchmark of the real-time loop runner at 1 kHz, idle and with a CPU load.

Each phase runs :class:`cdpr_control.realtime_loop.RealtimeLoop` at 1 kHz for
``--seconds`` with the real controller step in the callback (tracking the circle
of Eq. 65 from precomputed samples; a non-real-time thread reloads the circle
whenever it is done, as the controller node does). Phase 2 adds a process that
spins on the other core. Printed per phase: period error (wake-up minus absolute
deadline) p50 / p99 / p99.9 / max, period jitter p99, overruns (missed deadlines,
skipped) in % of the deadlines, callback compute p50 / p99, and whether SCHED_FIFO
and mlockall were granted. Targets: p99 <= 200 us, overruns <= 0.1 %.

Reloading (the default) is what the controller node does once per motion: the
main thread builds the controller's tables (tens of ms of Python / numpy work),
so the loop thread waits for the GIL now and then; ``--no-reload`` measures the
loop alone.

Usage: ``python benchmarks/bench_loop.py [--seconds 60] [--no-realtime] [--no-reload]``.
"""

import argparse
import os
import subprocess
import sys
import time

from cdpr_control.controller import ControllerState, JointSpaceController
from cdpr_control.controller_config import ControllerConfig
from cdpr_control.realtime_loop import RealtimeLoop
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
import numpy as np

TARGET_P99 = 200e-6       # s
TARGET_OVERRUNS = 0.1     # %


def _cpus():
    try:
        return sorted(os.sched_getaffinity(0))
    except AttributeError:        # not Linux: no affinity control
        return []


def run_phase(params, trajectory, seconds, realtime, load_cpu=None, reload=True):
    """Run the loop for ``seconds``, optionally with a spinning process; return stats."""
    ctrl = JointSpaceController(params, ControllerConfig())
    ctrl.engage(trajectory.q[0], trajectory.lengths[0])
    ctrl.load(trajectory)
    rng = np.random.default_rng(1)
    noise = rng.normal(0.0, 1e-5, (4096, 8))
    state = {'k': 0, 't0': None}
    measured = np.zeros(8)
    velocity = np.zeros(8)

    def cycle(now, deadline):
        if state['t0'] is None:
            state['t0'] = deadline
        k = state['k']
        state['k'] = k + 1
        np.add(ctrl.reference_lengths, noise[k & 4095], out=measured)
        velocity[:] = ctrl.reference_velocities
        ctrl.update(deadline - state['t0'], measured, velocity)

    spinner = None
    if load_cpu is not None:
        spinner = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
        try:
            os.sched_setaffinity(spinner.pid, {load_cpu})
        except (AttributeError, OSError):   # affinity not available: load floats
            pass
    loop = RealtimeLoop(cycle, period=1e-3, realtime=realtime, priority=80,
                        stats_window=int(seconds * 1000) + 1000)
    try:
        loop.start()
        end = time.monotonic() + seconds
        if not reload:
            time.sleep(seconds)    # the main thread stays off the GIL the whole time
        while time.monotonic() < end and loop.running:
            # Rare polls: a thread that wakes up takes the GIL, and if the OS preempts
            # it there, the loop thread waits for the GIL (priority inversion).
            time.sleep(min(0.5, max(0.0, end - time.monotonic())))
            if reload and ctrl.state is ControllerState.HOLDING and ctrl.trajectory is None:
                ctrl.load(trajectory)            # non-real-time thread, like the node
        loop.stop()
    finally:
        if spinner is not None:
            spinner.kill()
            spinner.wait()
    if loop.error is not None:
        raise loop.error
    stats = loop.stats()
    stats['warnings'] = list(loop.warnings)
    return stats


def main(argv=None):
    """Run both phases and print the table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--seconds', type=float, default=60.0, help='duration of each phase')
    parser.add_argument('--no-realtime', action='store_true',
                        help='do not request SCHED_FIFO / mlockall')
    parser.add_argument('--no-reload', action='store_true',
                        help='load the circle once (then hold) instead of reloading it from '
                        'the main thread every 5 s')
    args = parser.parse_args(argv)
    params = load_robot_params()
    trajectory = sample_cable_trajectory(circle_trajectory(), params)
    cpus = _cpus()
    loop_cpu, load_cpu = (cpus[-1], cpus[0]) if len(cpus) >= 2 else (None, None)
    if loop_cpu is not None:
        os.sched_setaffinity(0, {loop_cpu})     # the loop thread inherits it
    phases = [('idle', None), ('cpu load on the other core', load_cpu
                               if load_cpu is not None else -1)]
    print('1 kHz RealtimeLoop, %.0f s per phase, cpus %s, loop on cpu %s, circle %s'
          % (args.seconds, cpus, loop_cpu,
             'loaded once' if args.no_reload else 'reloaded every 5 s by the main thread'))
    header = ('phase', 'p50 us', 'p99 us', 'p99.9 us', 'max us', 'jit99 us', 'overrun %',
              'cmp50 us', 'cmp99 us', 'cmpmax us', 'fifo', 'mlock')
    print('%-28s' % header[0] + ''.join('%10s' % h for h in header[1:]))
    for name, cpu in phases:
        stats = run_phase(params, trajectory, args.seconds, not args.no_realtime,
                          load_cpu=None if cpu is None else (cpu if cpu >= 0 else None),
                          reload=not args.no_reload)
        deadlines = stats['cycles'] + stats['overruns']
        overrun_pct = 100.0 * stats['overruns'] / deadlines if deadlines else 0.0
        timing = ('period_error_p50', 'period_error_p99', 'period_error_p999',
                  'period_error_max', 'period_jitter_p99')
        compute = ('compute_p50', 'compute_p99', 'compute_max')
        row = '%-28s' % name
        row += ''.join('%10.1f' % (1e6 * stats[key]) for key in timing)
        row += '%10.3f' % overrun_pct
        row += ''.join('%10.1f' % (1e6 * stats[key]) for key in compute)
        row += '%10s%10s' % (stats['sched_fifo'], stats['memory_lock_granted'])
        print(row)
        for message in stats['warnings']:
            print('  warning: %s' % message)
    print('targets: p99 <= %.0f us, overruns <= %.1f %%; sleep: %s'
          % (TARGET_P99 * 1e6, TARGET_OVERRUNS, stats['sleep_method']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
