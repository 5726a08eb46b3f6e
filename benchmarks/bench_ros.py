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
Benchmark of the whole stack on real ROS 2 Jazzy: the circle of Eq. (65) through ROS.

Starts the simulated stack as a user does (``ros2 launch cdpr_bringup
cdpr.launch.py sim:=true``, own process group), then, from a small rclpy client
of its own:

1. idle: CPU of every process of the stack over ``--idle-seconds``;
2. goal-to-motion latency: a PoseGoal published on ``cdpr/pose_goal`` at t0, to
   the first loop cycle in TRACKING (``cdpr/control_samples``, whose stamps are
   the same wall clock); median of ``--goals`` goals;
3. the circle: ``cdpr/run_circle`` (approach, then the circle); over the circle
   itself: CPU per process and in total, the loop's period error (the per-cycle
   ``lateness`` of the control samples: wake-up minus deadline) p50 / p99 /
   p99.9, overruns (deadlines skipped: gaps in the cycles' deadlines) in % of
   the deadlines, and the max cable-length error |l - l_ref| of the loop, against
   the offline run of the same circle with the same plant
   (:func:`cdpr_simulation.offline_stack.run_offline`).

The simulated robot starts (and is homed) at the circle's start pose, as the
offline run is: with the plant's geometric mismatch, the encoders' error
pattern depends on where the robot was homed, so a run homed elsewhere is not
the same experiment. The latency goals are small moves around that pose.

Before the stack starts, a bare 1 kHz RealtimeLoop with an empty cycle runs in
this process for ``--baseline-seconds``: what the machine itself allows (on a
shared virtual machine the hypervisor takes the CPU away now and then: its
"steal" time, from /proc/stat, is printed for every phase).

Figures, not assertions (each beside its target, ``TARGETS``: overruns <= 0.1 %,
period error p99 <= 500 us, stack CPU <= 100 % during the circle, idle planner
<= 5 %, max cable-length error <= 1.1 x the offline run's). Runs in the
environment of the real-ROS stage (``make bench-ros``): ../shared/ros2/env.sh
sourced (loopback-only DDS; refused otherwise) and the workspace built. The
client's own CPU is not counted. ``--json`` prints the figures as JSON.
"""

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

TARGETS = {'overrun_percent': 0.1, 'period_error_p99_us': 500.0, 'stack_cpu_percent': 100.0,
           'idle_planner_cpu_percent': 5.0, 'tracking_ratio': 1.1}
STACK_EXECUTABLES = ('planner_node', 'controller_node', 'imu_listener_node')
STATE_TRACKING = 2


def _check_environment():
    uri = os.environ.get('CYCLONEDDS_URI', '')
    if 'cyclonedds-localhost' not in uri:
        sys.exit('bench_ros: CYCLONEDDS_URI does not point at the loopback configuration of '
                 '../shared/ros2/env.sh (got %r): refusing to start ROS (network rule)' % uri)


def _steal_ticks():
    """Return (steal, total) jiffies of all CPUs (/proc/stat): time the hypervisor took."""
    with open('/proc/stat') as stream:
        fields = [int(v) for v in stream.readline().split()[1:]]
    return fields[7], sum(fields[:8])


class StealMeter:
    """Share of the CPU time the hypervisor gave to other guests [%], between start and stop."""

    def start(self):
        self._start = _steal_ticks()

    def stop(self):
        steal, total = _steal_ticks()
        return 100.0 * (steal - self._start[0]) / max(1, total - self._start[1])


def _baseline_loop(seconds):
    """Run a bare 1 kHz RealtimeLoop (no ROS, empty cycle): what the machine itself allows."""
    from cdpr_control.realtime_loop import RealtimeLoop
    steal = StealMeter()
    steal.start()
    loop = RealtimeLoop(lambda now, deadline: None, period=1e-3, realtime=True,
                        stats_window=int(seconds * 1000) + 100)
    loop.start()
    time.sleep(seconds)
    loop.stop()
    stats = loop.stats()
    return {'cycles': stats['cycles'], 'overrun_percent': 100.0 * stats['overrun_ratio'],
            'period_error_p99_us': 1e6 * stats['period_error_p99'],
            'period_error_p999_us': 1e6 * stats['period_error_p999'],
            'sched_fifo': stats['sched_fifo'], 'steal_percent': steal.stop()}


def _cpu_ticks(pid):
    with open('/proc/%d/stat' % pid) as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return int(fields[11]) + int(fields[12])          # utime + stime


class CpuMeter:
    """CPU of the stack's processes between :meth:`start` and :meth:`stop` [% of one core]."""

    def __init__(self, pids):
        self.pids = dict(pids)
        self._tick = os.sysconf('SC_CLK_TCK')

    def start(self):
        self._t0 = time.monotonic()
        self._ticks = {name: _cpu_ticks(pid) for name, pid in self.pids.items()}

    def stop(self):
        seconds = time.monotonic() - self._t0
        return {name: 100.0 * (_cpu_ticks(pid) - self._ticks[name]) / self._tick / seconds
                for name, pid in self.pids.items()}


def _stack_pids(launch_pid, timeout=60.0):
    """Return {executable: pid} of the stack's processes (children of the launch)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = {'launch': launch_pid}
        for entry in os.listdir('/proc'):
            if not entry.isdigit():
                continue
            try:
                with open('/proc/%s/cmdline' % entry, 'rb') as stream:
                    argv = stream.read().split(b'\0')
                if os.getpgid(int(entry)) != launch_pid:
                    continue
            except (OSError, ProcessLookupError):
                continue
            for executable in STACK_EXECUTABLES:
                if any(arg.decode(errors='replace').endswith('/' + executable) for arg in argv):
                    found[executable] = int(entry)
        if len(found) == len(STACK_EXECUTABLES) + 1:
            return found
        time.sleep(0.5)
    raise RuntimeError('the stack did not start its processes: %s' % sorted(found))


class Client:
    """The benchmark's rclpy node: samples, goal statuses, controller state; goals, services."""

    def __init__(self):
        import rclpy
        from cdpr_common import names, ros_graph
        from cdpr_msgs.msg import ControlSamples, GoalStatus, PoseGoal
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from std_srvs.srv import Trigger
        rclpy.init()
        self.node = Node('cdpr_bench')
        self.lock = threading.Lock()
        self.batches = []            # (t_first [s], first_cycle, ControlSamples)
        self.statuses = []           # (t_received [s], goal_id, status, message)
        self.controller = {}
        qos = ros_graph.qos_profile
        self.node.create_subscription(ControlSamples, names.TOPIC_CONTROL_SAMPLES,
                                      self._samples, qos('samples'))
        self.node.create_subscription(GoalStatus, names.TOPIC_GOAL_STATUS, self._status,
                                      qos('command'))
        self.node.create_subscription(DiagnosticArray, names.TOPIC_DIAGNOSTICS,
                                      self._diagnostics, 10)
        self.goal_pub = self.node.create_publisher(PoseGoal, names.TOPIC_POSE_GOAL,
                                                   qos('command'))
        self.circle = self.node.create_client(Trigger, ros_graph.SERVICE_CIRCLE)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self._executor.spin()
        except Exception:     # noqa: B902 - shutdown of the benchmark
            pass

    def _samples(self, msg):
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        with self.lock:
            self.batches.append((t, msg.first_cycle, msg))

    def _status(self, msg):
        with self.lock:
            self.statuses.append((time.time(), msg.goal_id, msg.status, msg.message))

    def _diagnostics(self, msg):
        for status in msg.status:
            if status.name == 'cdpr controller':
                with self.lock:
                    self.controller = {kv.key: kv.value for kv in status.values}

    def wait(self, predicate, timeout, what):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if predicate():
                    return
            time.sleep(0.05)
        raise RuntimeError('timed out after %g s waiting for %s' % (timeout, what))

    def final_status(self, goal_id):
        for t, gid, status, message in self.statuses:
            if gid == goal_id and status in (1, 3, 4, 5):
                return t, status, message
        return None

    def send_goal(self, goal_id, pose, duration):
        from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
        x, y, z, psi, theta = (float(v) for v in pose)
        self.goal_pub.publish(PoseGoal(goal_id=goal_id, duration=float(duration),
                                       pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi,
                                                            theta=theta)))

    def run_circle(self):
        from std_srvs.srv import Trigger
        if not self.circle.wait_for_service(timeout_sec=10.0):
            raise RuntimeError('no /cdpr/run_circle service')
        future = self.circle.call_async(Trigger.Request())
        deadline = time.monotonic() + 30.0
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.02)
        if not future.done() or not future.result().success:
            raise RuntimeError('run_circle refused: %s' % (
                future.result().message if future.done() else 'no answer'))

    def samples(self, since=None, until=None):
        """Return per-cycle arrays of the batches received (optionally a wall-time window)."""
        with self.lock:
            batches = list(self.batches)
        t, lateness, position, reference, state, cycles = [], [], [], [], [], []
        for t0, first, msg in batches:
            n = len(msg.time)
            t.append(t0 + np.asarray(msg.time))
            lateness.append(np.asarray(msg.lateness))
            position.append(np.asarray(msg.position).reshape(n, 8))
            reference.append(np.asarray(msg.reference).reshape(n, 8))
            state.append(np.frombuffer(bytes(msg.state), dtype=np.uint8))
            cycles.append(first + np.arange(n))
        out = {key: np.concatenate(values) if values else np.zeros(0)
               for key, values in (('t', t), ('lateness', lateness), ('state', state),
                                   ('cycle', cycles))}
        out['position'] = np.concatenate(position) if position else np.zeros((0, 8))
        out['reference'] = np.concatenate(reference) if reference else np.zeros((0, 8))
        if since is not None:
            keep = (out['t'] >= since) & (out['t'] <= (math.inf if until is None else until))
            out = {key: value[keep] for key, value in out.items()}
        return out

    def close(self):
        import rclpy
        self._executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()


def _loop_figures(samples, period=1e-3):
    """Period error percentiles [us], overruns [% of deadlines] of a window of cycles."""
    late = samples['lateness'] * 1e6
    t = samples['t']
    skipped = 0
    if len(t) > 1:
        gaps = np.round(np.diff(t) / period).astype(int)
        skipped = int(np.sum(np.maximum(gaps - 1, 0)))
        # Cycles lost between batches (ring overrun) would show as cycle-number gaps.
        missing = int(np.sum(np.diff(samples['cycle']) - 1))
    else:
        missing = 0
    return {'cycles': int(len(t)), 'period_error_p50_us': float(np.percentile(late, 50)),
            'period_error_p99_us': float(np.percentile(late, 99)),
            'period_error_p999_us': float(np.percentile(late, 99.9)),
            'period_error_max_us': float(late.max()),
            'overruns': skipped,
            'overrun_percent': 100.0 * skipped / max(1, len(t) + skipped),
            'samples_missing': missing}


def _last_tracking_segment(samples):
    tracking = samples['state'] == STATE_TRACKING
    if not tracking.any():
        return slice(0, 0)
    end = len(tracking) - int(np.argmax(tracking[::-1]))
    start = end
    while start > 0 and tracking[start - 1]:
        start -= 1
    return slice(start, end)


def _circle_start():
    """Return the start pose of the circle of Eq. (65) (x, y, z, psi, theta)."""
    from cdpr_kinematics.params import load_robot_params
    from cdpr_simulation import offline_stack
    return [float(v) for v in offline_stack.plan_circle(load_robot_params()).q[0]]


def _nodes_config(start_pose, path):
    """Write the shipped nodes.yaml with the simulated robot starting at ``start_pose``."""
    import yaml
    from ament_index_python.packages import get_package_share_directory
    shipped = os.path.join(get_package_share_directory('cdpr_bringup'), 'config', 'nodes.yaml')
    with open(shipped) as stream:
        document = yaml.safe_load(stream)
    document['sim_drive']['ros__parameters']['initial_pose'] = list(start_pose)
    with open(path, 'w') as stream:
        yaml.safe_dump(document, stream)
    return path


def _offline_circle_error():
    from cdpr_simulation import offline_stack
    from cdpr_kinematics.params import load_robot_params
    params = load_robot_params()
    trajectory = offline_stack.plan_circle(params)
    run = offline_stack.run_offline(trajectory, params)
    window = (run.t >= run.trajectory_start) & \
        (run.t <= run.trajectory_start + trajectory.duration + 1e-9)
    return float(np.max(np.abs(run.lengths[window] - run.reference_lengths[window])))


def run(args):
    _check_environment()
    os.environ.setdefault('ROS_DOMAIN_ID', str(20 + os.getpid() % 70))
    baseline = _baseline_loop(args.baseline_seconds)
    log = tempfile.NamedTemporaryFile('w', prefix='cdpr_bench_ros_', suffix='.log',
                                      delete=False)
    start_pose = _circle_start()
    nodes_yaml = _nodes_config(start_pose, log.name + '.nodes.yaml')
    launch = subprocess.Popen(['ros2', 'launch', 'cdpr_bringup', 'cdpr.launch.py', 'sim:=true',
                               'nodes_config:=%s' % nodes_yaml],
                              stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    figures = {'launch_log': log.name, 'ros_domain_id': os.environ['ROS_DOMAIN_ID'],
               'baseline_loop': baseline}
    steal = StealMeter()
    client = None
    try:
        pids = _stack_pids(launch.pid)
        client = Client()
        client.wait(lambda: client.controller.get('state') == 'HOLDING' and client.batches,
                    120.0, 'the controller to hold and the samples to flow')
        time.sleep(2.0)
        meter = CpuMeter(pids)
        meter.start()
        steal.start()
        time.sleep(args.idle_seconds)
        figures['idle_cpu_percent'] = meter.stop()
        figures['idle_steal_percent'] = steal.stop()
        # Goal-to-motion latency: to the first loop cycle in TRACKING after the goal.
        latencies = []
        for k in range(args.goals):
            offset = np.array([-0.02, 0.0, 0.01, 0.0, 0.0]) if k % 2 == 0 else 0.0
            goal = np.array(start_pose) + offset
            goal_id = 'bench_%d' % k
            t0 = time.time()
            client.send_goal(goal_id, goal, 1.0)
            client.wait(lambda: client.final_status(goal_id) is not None, 30.0, goal_id)
            final = client.final_status(goal_id)
            if final[1] != 3:
                raise RuntimeError('goal %s did not succeed: %s' % (goal_id, final[2]))
            moving = client.samples(since=t0)
            first = np.flatnonzero(moving['state'] == STATE_TRACKING)
            latencies.append(float(moving['t'][first[0]] - t0) if len(first) else math.nan)
            time.sleep(0.3)
        figures['goal_to_motion_s'] = {'median': float(np.nanmedian(latencies)),
                                       'max': float(np.nanmax(latencies)),
                                       'all': latencies}
        # The circle: approach, then Eq. (65); the figures over the circle itself.
        client.run_circle()
        client.wait(lambda: any(gid == 'circle/circle' and status == 2
                                for _, gid, status, _ in client.statuses), 60.0,
                    'the circle to start')
        meter.start()
        steal.start()
        client.wait(lambda: client.final_status('circle/circle') is not None, 60.0,
                    'the circle to end')
        figures['circle_cpu_percent'] = meter.stop()
        figures['circle_steal_percent'] = steal.stop()
        end = client.final_status('circle/circle')
        if end[1] != 3:
            raise RuntimeError('the circle did not succeed: %s' % end[2])
        started = [t for t, gid, status, _ in client.statuses
                   if gid == 'circle/circle' and status == 2][0]
        window = client.samples(since=started - 1.0, until=end[0])
        segment = _last_tracking_segment(window)
        circle = {key: value[segment] for key, value in window.items()}
        figures['loop_during_circle'] = _loop_figures(circle)
        error = np.max(np.abs(circle['position'] - circle['reference']), axis=1)
        ros_error = float(np.max(error))
        since = circle['t'] - circle['t'][0] if len(circle['t']) else np.zeros(0)
        figures['tracking_error_by_half_second_mm'] = [
            round(1e3 * float(np.max(error[(since >= 0.5 * k) & (since < 0.5 * k + 0.5)])), 3)
            for k in range(int(since[-1] / 0.5) + 1)] if len(since) else []
        skipped = np.maximum(np.round(np.diff(circle['t']) / 1e-3) - 1, 0)
        figures['overruns_by_half_second'] = [
            int(np.sum(skipped[(since[1:] >= 0.5 * k) & (since[1:] < 0.5 * k + 0.5)]))
            for k in range(int(since[-1] / 0.5) + 1)] if len(since) > 1 else []
        offline_error = _offline_circle_error()
        figures['tracking'] = {'max_cable_length_error_mm': 1e3 * ros_error,
                               'offline_max_cable_length_error_mm': 1e3 * offline_error,
                               'ratio': ros_error / offline_error,
                               'circle_seconds': float(circle['t'][-1] - circle['t'][0])
                               if len(circle['t']) else 0.0}
    finally:
        if client is not None:
            client.close()
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=15.0)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()
        figures['launch_exit_code'] = launch.returncode
        log.close()
    return figures


def _print(figures):
    base = figures['baseline_loop']
    print('Baseline: a bare 1 kHz loop, no ROS (%d cycles): overruns %.3f %%, period error '
          'p99 / p99.9 = %.0f / %.0f us, SCHED_FIFO %s; hypervisor steal %.1f %%'
          % (base['cycles'], base['overrun_percent'], base['period_error_p99_us'],
             base['period_error_p999_us'], base['sched_fifo'], base['steal_percent']))
    print('Hypervisor steal during idle / circle: %.1f / %.1f %% of the CPU time'
          % (figures['idle_steal_percent'], figures['circle_steal_percent']))
    idle, circle = figures['idle_cpu_percent'], figures['circle_cpu_percent']
    print('CPU [% of one core]      idle   circle')
    for name in ('launch',) + STACK_EXECUTABLES:
        print('  %-20s %6.1f %8.1f' % (name, idle[name], circle[name]))
    stack = list(STACK_EXECUTABLES)
    print('  %-20s %6.1f %8.1f   (target <= %g during the circle)'
          % ('stack (3 processes)', sum(idle[n] for n in stack), sum(circle[n] for n in stack),
             TARGETS['stack_cpu_percent']))
    print('  idle planner target <= %g' % TARGETS['idle_planner_cpu_percent'])
    loop = figures['loop_during_circle']
    print('Loop during the circle (%d cycles): period error p50 / p99 / p99.9 / max = '
          '%.0f / %.0f / %.0f / %.0f us (target p99 <= %g); overruns %d = %.3f %% '
          '(target <= %g %%); samples missing %d'
          % (loop['cycles'], loop['period_error_p50_us'], loop['period_error_p99_us'],
             loop['period_error_p999_us'], loop['period_error_max_us'],
             TARGETS['period_error_p99_us'], loop['overruns'], loop['overrun_percent'],
             TARGETS['overrun_percent'], loop['samples_missing']))
    latency = figures['goal_to_motion_s']
    print('Goal-to-motion latency: median %.0f ms, max %.0f ms (%d goals)'
          % (1e3 * latency['median'], 1e3 * latency['max'], len(latency['all'])))
    tracking = figures['tracking']
    print('Max cable-length error on the circle: %.3f mm through ROS, %.3f mm offline '
          '(ratio %.2f, target <= %.1f)'
          % (tracking['max_cable_length_error_mm'],
             tracking['offline_max_cable_length_error_mm'], tracking['ratio'],
             TARGETS['tracking_ratio']))
    print('  max error per half second of the circle [mm]: %s'
          % figures['tracking_error_by_half_second_mm'])
    print('  overruns per half second of the circle:       %s'
          % figures['overruns_by_half_second'])
    print('launch exit code after SIGINT: %s; log: %s' % (figures['launch_exit_code'],
                                                          figures['launch_log']))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--idle-seconds', type=float, default=10.0)
    parser.add_argument('--baseline-seconds', type=float, default=10.0)
    parser.add_argument('--goals', type=int, default=5)
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args(argv)
    figures = run(args)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        _print(figures)
    return 0


if __name__ == '__main__':
    sys.exit(main())
