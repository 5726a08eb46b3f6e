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
The machinery of the system tests under real ROS 2 (tests/ros/).

- :func:`loopback_problem`: the NETWORK RULE of these machines. Nothing of ROS runs
  unless ``CYCLONEDDS_URI`` points at the loopback Cyclone DDS configuration of
  ``../shared/ros2/env.sh``; :func:`install_rclpy_guard` makes ``rclpy.init()``
  (every ``Context.init``) in the test process refuse otherwise.
- :func:`pick_domain_id`: a ``ROS_DOMAIN_ID`` in 1..100 that no running process
  uses and this test run has not used yet (one per stack).
- :class:`Stack`: the stack as a user starts it, ``setsid ros2 launch cdpr_bringup
  cdpr.launch.py ...`` (its own session and process group), its output in a file,
  stopped by SIGINT to the process group as Ctrl-C would, then SIGKILL of leftovers.
- :class:`Observer`: an rclpy node of the test process (its own context on the
  stack's domain, spun on a thread) that keeps the pose, goal statuses, the
  controller's diagnostics, TF and markers.
- :func:`run`: every CLI call (``ros2 ...``, ``cdpr ...``) with a timeout, in a
  process group of its own that is killed on timeout: a hanging call never hangs
  the suite.

rclpy and the message packages are imported only when used, so that this module
imports without ROS (the fixtures then fail with the reason).
"""

import collections
import math
import os
import pathlib
import re
import shutil
import signal
import subprocess
import threading
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
#: ../shared/ros2 of the repository: install.sh, env.sh and the loopback DDS config.
SHARED_ROS2 = REPO.parent / 'shared' / 'ros2'
LOOPBACK_CONFIG = 'cyclonedds-localhost.xml'

#: Nodes of the simulated stack (the controller process hosts /controller and /sim_drive).
SIM_NODES = ('/planner', '/controller', '/sim_drive', '/imu_listener')
#: Nodes of the CAN stack (the controller process hosts /controller and /drive_bridge).
CAN_NODES = ('/planner', '/controller', '/drive_bridge', '/imu_listener')

CONTROLLER_DIAGNOSTIC = 'cdpr controller'
BRIDGE_DIAGNOSTIC = 'cdpr drive bridge'

_ANSI = re.compile(r'\x1b\[[0-9;]*[A-Za-z]')


class RosEnvironmentError(RuntimeError):
    """The environment does not allow a ROS process (network rule, no ROS 2)."""


# --------------------------------------------------------------- network rule
def loopback_problem(environ=None):
    """
    Return why ROS must not run in this environment, or None when it may.

    It may when ``RMW_IMPLEMENTATION`` is Cyclone DDS and ``CYCLONEDDS_URI`` names
    env.sh's loopback configuration: the file ``../shared/ros2/cyclonedds-localhost.xml``
    (or, where that folder is elsewhere, a file of that name that keeps DDS on
    127.0.0.1 with multicast off).
    """
    env = os.environ if environ is None else environ
    hint = 'source %s/env.sh first (NETWORK RULE: DDS on loopback only)' % SHARED_ROS2
    uri = env.get('CYCLONEDDS_URI', '')
    if not uri:
        return 'CYCLONEDDS_URI is not set: ' + hint
    if env.get('RMW_IMPLEMENTATION', '') != 'rmw_cyclonedds_cpp':
        return ('RMW_IMPLEMENTATION is %r, not rmw_cyclonedds_cpp (the loopback config is '
                'a Cyclone DDS one): %s' % (env.get('RMW_IMPLEMENTATION', ''), hint))
    if ',' in uri or '<' in uri:
        return 'CYCLONEDDS_URI=%r is not a single file: %s' % (uri, hint)
    path = pathlib.Path(uri[len('file://'):] if uri.startswith('file://') else uri)
    if path.name != LOOPBACK_CONFIG or not path.is_file():
        return 'CYCLONEDDS_URI=%r is not the loopback config %s: %s' % (uri, LOOPBACK_CONFIG, hint)
    expected = SHARED_ROS2 / LOOPBACK_CONFIG
    if expected.is_file() and path.resolve() != expected.resolve():
        return 'CYCLONEDDS_URI=%r is not %s: %s' % (uri, expected, hint)
    text = path.read_text(encoding='utf-8', errors='replace')
    if '<NetworkInterface address="127.0.0.1"' not in text or \
            '<AllowMulticast>false</AllowMulticast>' not in text:
        return '%s does not keep DDS on 127.0.0.1 without multicast: %s' % (path, hint)
    return None


def check_ros_environment():
    """Raise RosEnvironmentError unless ROS 2 may run here and is installed."""
    problem = loopback_problem()
    if problem:
        raise RosEnvironmentError('refusing to start anything of ROS 2: ' + problem)
    if shutil.which('ros2') is None:
        raise RosEnvironmentError('no ros2 on PATH: source %s/env.sh and the workspace '
                                  '(ros_ws/install/setup.bash); `make test-ros` does both'
                                  % SHARED_ROS2)
    try:
        import rclpy  # noqa: F401
        import cdpr_msgs.msg  # noqa: F401
    except ImportError as error:
        raise RosEnvironmentError(
            'rclpy / cdpr_msgs not importable (%s): run the system tests with the venv '
            '.venv-ros and the workspace sourced, as `make test-ros` does' % error) from None


_GUARD_INSTALLED = False


def install_rclpy_guard():
    """Make every rclpy ``Context.init`` (``rclpy.init()``) refuse without the loopback config."""
    global _GUARD_INSTALLED
    if _GUARD_INSTALLED:
        return
    try:
        import rclpy.context
    except ImportError:
        return          # no rclpy: nothing to guard (the fixtures fail with the reason)
    original = rclpy.context.Context.init

    def guarded_init(self, *args, **kwargs):
        problem = loopback_problem()
        if problem:
            raise RosEnvironmentError('refusing rclpy.init() in the test process: ' + problem)
        return original(self, *args, **kwargs)

    guarded_init.__wrapped__ = original
    rclpy.context.Context.init = guarded_init
    _GUARD_INSTALLED = True


# -------------------------------------------------------------------- domains
_USED_DOMAINS = set()


def _domains_of_running_processes():
    used = set()
    for entry in pathlib.Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            data = (entry / 'environ').read_bytes()
        except OSError:
            continue
        for item in data.split(b'\0'):
            if item.startswith(b'ROS_DOMAIN_ID='):
                try:
                    used.add(int(item.split(b'=', 1)[1]))
                except ValueError:
                    pass
    return used


def pick_domain_id():
    """Return a ROS_DOMAIN_ID in 1..100 that no process uses and this run has not used."""
    used = _domains_of_running_processes() | _USED_DOMAINS
    start = os.getpid() % 100
    for offset in range(100):
        domain = (start + offset) % 100 + 1
        if domain not in used:
            _USED_DOMAINS.add(domain)
            return domain
    raise RosEnvironmentError('no free ROS_DOMAIN_ID in 1..100 (used: %s)' % sorted(used))


def ros_environment(domain_id, log_dir=None):
    """Return the environment of a ROS process on ``domain_id`` (after the network check)."""
    check_ros_environment()
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['PYTHONUNBUFFERED'] = '1'
    if log_dir is not None:
        env['ROS_LOG_DIR'] = str(log_dir)
    return env


# ----------------------------------------------------------------- processes
class CommandResult:
    """What a CLI call returned."""

    def __init__(self, argv, returncode, stdout, stderr):
        self.argv, self.returncode, self.stdout, self.stderr = argv, returncode, stdout, stderr

    @property
    def output(self):
        return self.stdout + self.stderr

    def describe(self):
        return '$ %s\n[exit %s]\n--- stdout\n%s\n--- stderr\n%s' % (
            ' '.join(self.argv), self.returncode, self.stdout[-4000:], self.stderr[-4000:])


def run(argv, env, timeout=60.0, cwd=None):
    """
    Run a command in its own process group and return a CommandResult.

    On timeout the whole group is killed and AssertionError names the command and
    what it printed so far.
    """
    argv = [str(a) for a in argv]
    process = subprocess.Popen(argv, env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill_group(process.pid, signal.SIGKILL)
        stdout, stderr = process.communicate()
        raise AssertionError('command did not finish within %g s (killed):\n%s' % (
            timeout, CommandResult(argv, None, stdout, stderr).describe())) from None
    finally:
        if _group_members(process.pid):            # leftovers of the call, if any
            _kill_group(process.pid, signal.SIGKILL)
    return CommandResult(argv, process.returncode, stdout, stderr)


def _kill_group(pgid, sig):
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _group_members(pgid):
    """Return the pids of the live (not zombie) processes of process group ``pgid``."""
    members = []
    for entry in pathlib.Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / 'stat').read_text().rsplit(')', 1)[1].split()
        except (OSError, IndexError):
            continue
        # fields: state ppid pgrp ...
        if len(fields) > 2 and int(fields[2]) == pgid and fields[0] != 'Z':
            members.append(int(entry.name))
    return members


def strip_ansi(text):
    return _ANSI.sub('', text)


def cdpr_command():
    """Return the ``cdpr`` console script of cdpr_bringup (PATH or the sourced workspace)."""
    found = shutil.which('cdpr')
    if found:
        return found
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        candidate = pathlib.Path(prefix) / 'lib' / 'cdpr_bringup' / 'cdpr'
        if prefix and candidate.is_file():
            return str(candidate)
    raise RosEnvironmentError('no cdpr console script: neither on PATH nor in '
                              '<prefix>/lib/cdpr_bringup of AMENT_PREFIX_PATH')


class Stopped:
    """How a stack ended: exit status, seconds from SIGINT to exit, leftovers, output."""

    def __init__(self, returncode, seconds, leftovers, output):
        self.returncode, self.seconds, self.leftovers, self.output = (
            returncode, seconds, leftovers, output)


class Stack:
    """
    ``setsid ros2 launch cdpr_bringup cdpr.launch.py <args>`` and its observer.

    ``start_new_session`` is setsid(2) in the child: the launch gets a session and
    a process group of its own (pgid = its pid), and SIGINT is not ignored in it
    (the test process restores the default SIGINT handling, see conftest).
    """

    def __init__(self, launch_args, work_dir, name):
        self.launch_args = [str(a) for a in launch_args]
        self.work_dir = pathlib.Path(work_dir)
        self.name = name
        self.domain_id = pick_domain_id()
        self.log_path = self.work_dir / ('%s.launch.log' % name)
        self.ros_log_dir = self.work_dir / 'ros_log'
        self.env = ros_environment(self.domain_id, self.ros_log_dir)
        self.process = None
        self.observer = None
        self.stopped = None
        self._log_file = None

    # ----------------------------------------------------------- processes
    def start(self):
        argv = ['ros2', 'launch', 'cdpr_bringup', 'cdpr.launch.py'] + self.launch_args
        self.work_dir.mkdir(parents=True, exist_ok=True)
        self._log_file = open(self.log_path, 'wb')
        self._log_file.write(('$ ROS_DOMAIN_ID=%d setsid %s\n'
                              % (self.domain_id, ' '.join(argv))).encode())
        self._log_file.flush()
        self.process = subprocess.Popen(argv, env=self.env, stdin=subprocess.DEVNULL,
                                        stdout=self._log_file, stderr=subprocess.STDOUT,
                                        start_new_session=True)
        self.observer = Observer(self.domain_id)
        return self

    def output(self):
        """Return the launch output so far (ANSI colours removed)."""
        try:
            return strip_ansi(self.log_path.read_text(encoding='utf-8', errors='replace'))
        except OSError:
            return ''

    def wait_output(self, pattern, timeout=10.0):
        """Wait until a line of the launch output matches ``pattern`` (re, multiline)."""
        deadline = time.monotonic() + timeout
        while True:
            match = re.search(pattern, self.output(), re.M)
            if match:
                return match
            if time.monotonic() > deadline:
                raise AssertionError('no line matching %r in the launch output within %g s'
                                     % (pattern, timeout))
            time.sleep(0.1)

    def tail(self, lines=60):
        return '\n'.join(self.output().splitlines()[-lines:])

    def running(self):
        return self.process is not None and self.process.poll() is None

    def assert_running(self):
        assert self.stopped is None, 'the stack of %s was already stopped' % self.name
        assert self.running(), ('ros2 launch exited with %s; output (%s):\n%s'
                                % (self.process.poll(), self.log_path, self.tail()))

    def ros2(self, *args, timeout=60.0):
        """Run ``ros2 <args>`` on the stack's domain; return the CommandResult."""
        return run(['ros2'] + list(args), self.env, timeout=timeout)

    def cdpr(self, *args, timeout=60.0):
        """Run the ``cdpr`` console script on the stack's domain."""
        return run([cdpr_command()] + list(args), self.env, timeout=timeout)

    def wait_ready(self, nodes, timeout=180.0, pose=True, state='HOLDING'):
        """
        Wait until the stack is ready, else fail with the launch output.

        Ready: every node of ``nodes`` is in the graph, and (optionally) the pose
        is published and the controller's state on /diagnostics is ``state`` (``'ANY'``:
        the controller reports at all, so its process has finished its constructor).
        """
        deadline = time.monotonic() + timeout
        observer = self.observer
        missing = list(nodes)
        while time.monotonic() < deadline:
            self.assert_running()
            missing = [n for n in nodes if n not in observer.node_names()]
            waiting = list(missing)
            if pose and observer.latest_pose() is None:
                waiting.append('a message on /cdpr/pose')
            if state == 'ANY' and observer.controller_state() is None:
                waiting.append('the controller on /diagnostics')
            elif state not in (None, 'ANY') and observer.controller_state() != state:
                waiting.append('controller state %s on /diagnostics (now %s)'
                               % (state, observer.controller_state()))
            if not waiting:
                return
            time.sleep(0.2)
        raise AssertionError('the stack of %s was not ready within %g s; still waiting for: %s'
                             '\nlaunch output (%s):\n%s'
                             % (self.name, timeout, ', '.join(waiting), self.log_path,
                                self.tail()))

    def stop(self, timeout=2.0, kill_after=20.0):
        """
        SIGINT to the launch's process group (Ctrl-C), a bounded wait, SIGKILL of leftovers.

        Returns :class:`Stopped`: ``returncode`` None when ros2 launch was still running
        after ``timeout`` s (it is then given ``kill_after`` s more, then killed),
        ``leftovers`` the pids of the group still alive after the launch exited.
        """
        if self.stopped is not None:
            return self.stopped
        if self.observer is not None:
            self.observer.close()
        pgid = self.process.pid
        started = time.monotonic()
        _kill_group(pgid, signal.SIGINT)
        returncode = None
        try:
            returncode = self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:
                self.process.wait(timeout=kill_after)
            except subprocess.TimeoutExpired:
                pass
        seconds = time.monotonic() - started
        leftovers = []
        limit = time.monotonic() + 2.0
        while time.monotonic() < limit:
            leftovers = _group_members(pgid)
            if not leftovers:
                break
            time.sleep(0.1)
        if leftovers or self.process.poll() is None:
            _kill_group(pgid, signal.SIGKILL)
        try:
            self.process.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            pass
        if self._log_file is not None:
            self._log_file.close()
        self.stopped = Stopped(returncode, seconds, leftovers, self.output())
        return self.stopped

    def close(self):
        """Stop everything (idempotent) and the ros2 daemon of the domain, if any."""
        if self.process is not None:
            self.stop()
        try:
            run(['ros2', 'daemon', 'stop'], self.env, timeout=30.0)
        except AssertionError:
            pass


# ------------------------------------------------------- CAN stack config
def shipped_nodes_yaml():
    """Return the installed nodes.yaml of cdpr_bringup (the source tree's without install)."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = pathlib.Path(prefix) / 'share' / 'cdpr_bringup' / 'config' / 'nodes.yaml'
        if prefix and path.is_file():
            return path
    return REPO / 'ros_ws' / 'src' / 'cdpr_bringup' / 'config' / 'nodes.yaml'


def can_nodes_yaml(work_dir, calibration_file):
    """Write a copy of nodes.yaml whose drive bridge homes into ``calibration_file``."""
    import yaml
    config = yaml.safe_load(shipped_nodes_yaml().read_text(encoding='utf-8'))
    config['drive_bridge']['ros__parameters']['calibration_file'] = str(calibration_file)
    path = pathlib.Path(work_dir) / 'nodes.yaml'
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding='utf-8')
    return path


# ------------------------------------------------------------------ observer
def _values(status):
    values = {item.key: item.value for item in status.values}
    values['_message'] = status.message
    return values


class Observer:
    """An rclpy node of the test process on the stack's domain, spun on a thread."""

    def __init__(self, domain_id):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
        from rclpy.signals import SignalHandlerOptions
        from cdpr_msgs.msg import GoalStatus, SchoenfliesPoseStamped
        from diagnostic_msgs.msg import DiagnosticArray

        self._lock = threading.Lock()
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('cdpr_system_test_%d' % os.getpid(), context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        reliable = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                              reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE)
        self.poses = collections.deque(maxlen=20000)       # (monotonic, (x, y, z, psi, theta))
        self.statuses = []                                 # (monotonic, id, status, reason, text)
        self.diagnostics = collections.deque(maxlen=5000)  # (monotonic, name, values)
        self.tf_edges = {}                                 # (parent, child) -> translation
        self.markers = []                                  # MarkerArray messages
        self.node.create_subscription(SchoenfliesPoseStamped, '/cdpr/pose', self._pose, reliable)
        self.node.create_subscription(GoalStatus, '/cdpr/goal_status', self._status, reliable)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diagnostics, 50)
        # Goals sent from here where no CLI is the point of the test (the QoS of
        # `ros2 topic pub`: reliable, volatile, depth 10).
        from cdpr_msgs.msg import PoseGoal
        self.goal_pub = self.node.create_publisher(PoseGoal, '/cdpr/pose_goal', 10)
        self._clients = {}
        self._closed = False
        self._thread = threading.Thread(target=self._spin, name='observer', daemon=True)
        self._thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException
        try:
            while not self._closed and self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass
        except Exception:   # noqa: BLE001 - a closing context; the tests see missing data
            if not self._closed:
                raise

    # ------------------------------------------------------------- callbacks
    def _pose(self, msg):
        p = msg.pose
        with self._lock:
            self.poses.append((time.monotonic(), (p.x, p.y, p.z, p.psi, p.theta)))

    def _status(self, msg):
        with self._lock:
            self.statuses.append((time.monotonic(), msg.goal_id, msg.status, msg.reason,
                                  msg.message))

    def _diagnostics(self, msg):
        now = time.monotonic()
        with self._lock:
            for status in msg.status:
                self.diagnostics.append((now, status.name, _values(status)))

    def _tf(self, msg):
        with self._lock:
            for transform in msg.transforms:
                t = transform.transform.translation
                self.tf_edges[(transform.header.frame_id, transform.child_frame_id)] = (
                    t.x, t.y, t.z)

    def _marker(self, msg):
        with self._lock:
            self.markers.append(msg)

    def watch_tf_and_markers(self):
        """Subscribe to /tf and /cdpr/markers (on demand: /tf runs at up to 100 Hz)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
        from tf2_msgs.msg import TFMessage
        from visualization_msgs.msg import MarkerArray
        self.node.create_subscription(TFMessage, '/tf', self._tf, 100)
        self.node.create_subscription(
            MarkerArray, '/cdpr/markers', self._marker,
            QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE))

    # --------------------------------------------------------------- queries
    def node_names(self):
        names = self.node.get_node_names_and_namespaces()
        return {(ns.rstrip('/') + '/' + name) for name, ns in names}

    def latest_pose(self):
        with self._lock:
            return self.poses[-1][1] if self.poses else None

    def poses_since(self, t0):
        with self._lock:
            return [p for t, p in self.poses if t >= t0]

    def controller_values(self):
        return self.last_diagnostic(CONTROLLER_DIAGNOSTIC)

    def last_diagnostic(self, name):
        with self._lock:
            for _, status_name, values in reversed(self.diagnostics):
                if status_name == name:
                    return values
        return None

    def diagnostics_since(self, t0, name=CONTROLLER_DIAGNOSTIC):
        with self._lock:
            return [v for t, n, v in self.diagnostics if t >= t0 and n == name]

    def drive_events(self, since):
        """Return 'name: kind: message' of the drive bridge's events after ``since``."""
        with self._lock:
            return ['%s: %s: %s' % (n, v.get('kind'), v.get('_message'))
                    for t, n, v in self.diagnostics
                    if t >= since and n.startswith('cdpr drive ') and n != BRIDGE_DIAGNOSTIC]

    def controller_state(self):
        values = self.controller_values()
        return None if values is None else values.get('state')

    def statuses_of(self, goal_id=None, since=None, prefix=None):
        with self._lock:
            rows = list(self.statuses)
        return [r for r in rows
                if (goal_id is None or r[1] == goal_id)
                and (prefix is None or r[1].startswith(prefix))
                and (since is None or r[0] >= since)]

    def wait_for(self, predicate, timeout, what):
        """Poll ``predicate()`` until it returns a true value; return it, else fail."""
        deadline = time.monotonic() + timeout
        while True:
            value = predicate()
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError('timed out after %g s waiting for %s' % (timeout, what))
            time.sleep(0.05)

    def wait_final_status(self, goal_id, timeout, since=None):
        """Return the final GoalStatus row of ``goal_id`` (REJECTED/SUCCEEDED/ABORTED/CANCELED)."""
        final = (1, 3, 4, 5)

        def find():
            for row in self.statuses_of(goal_id, since=since):
                if row[2] in final:
                    return row
            return None
        return self.wait_for(find, timeout, 'a final status of goal %r (seen: %s)'
                             % (goal_id, self.statuses_of(goal_id, since=since)))

    def wait_state(self, state, timeout, since=None):
        """Wait until the controller's newest diagnostics (after ``since``) say ``state``."""
        def check():
            rows = (self.diagnostics_since(since) if since is not None
                    else [self.controller_values() or {}])
            return bool(rows) and rows[-1].get('state') == state
        self.wait_for(check, timeout, 'controller state %s (last: %s)'
                      % (state, self.controller_values()))
        return self.controller_values()

    def latched_controller_status(self, timeout):
        """Subscribe now to the latched cdpr/controller_status; return its first message."""
        from cdpr_msgs.msg import ControllerStatus
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        received = []
        done = threading.Event()

        def take(msg):
            received.append(msg)
            done.set()

        subscription = self.node.create_subscription(
            ControllerStatus, '/cdpr/controller_status', take, latched)
        try:
            if not done.wait(timeout):
                raise AssertionError('no latched /cdpr/controller_status within %g s' % timeout)
        finally:
            self.node.destroy_subscription(subscription)
        return received[0]

    # ------------------------------------------------- requests from here
    def call(self, srv_type, name, request=None, timeout=30.0, retry_after=None):
        """
        Call service ``name`` from the observer node; return the response.

        ``retry_after`` [s], for idempotent queries only, sends the request again when
        no response came within that time, until ``timeout``. A server whose process
        has not yet discovered this client's response reader drops the response
        ("failed to send response (timeout)", rmw_cyclonedds #74 and PR #187): a
        discovery race that ``wait_for_service`` cannot rule out, seen on a loaded
        machine in CI. A repeated request finds the reader discovered.
        """
        client = self._clients.get(name)
        if client is None:
            client = self._clients[name] = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            raise AssertionError('service %s not available within %g s' % (name, timeout))
        deadline = time.monotonic() + timeout
        attempts = 0
        while True:
            attempts += 1
            future = client.call_async(request if request is not None else srv_type.Request())
            done = threading.Event()
            future.add_done_callback(lambda _: done.set())
            left = deadline - time.monotonic()
            if done.wait(max(0.0, min(left, retry_after or left))):
                return future.result()
            client.remove_pending_request(future)
            if time.monotonic() >= deadline:
                raise AssertionError('no response from %s within %g s (%d request%s)'
                                     % (name, timeout, attempts, 's' if attempts > 1 else ''))

    def trigger(self, name, timeout=30.0):
        """Call a std_srvs/Trigger service; return (success, message)."""
        from std_srvs.srv import Trigger
        response = self.call(Trigger, name, timeout=timeout)
        return response.success, response.message

    def lifecycle_state(self, node='/drive_bridge'):
        """Return the label of a lifecycle node's state (its get_state service)."""
        from lifecycle_msgs.srv import GetState
        return self.call(GetState, node + '/get_state', retry_after=5.0).current_state.label

    def parameter(self, node, name):
        """Return a parameter's value (get_parameters service of ``node``)."""
        from rcl_interfaces.msg import ParameterType
        from rcl_interfaces.srv import GetParameters
        value = self.call(GetParameters, node + '/get_parameters',
                          GetParameters.Request(names=[name]), retry_after=5.0).values[0]
        if value.type == ParameterType.PARAMETER_DOUBLE:
            return value.double_value
        raise AssertionError('parameter %s of %s has type %d' % (name, node, value.type))

    def set_parameter(self, node, name, value):
        """Set a double parameter (set_parameters service of ``node``); return the result."""
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters
        parameter = Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=float(value)))
        return self.call(SetParameters, node + '/set_parameters',
                         SetParameters.Request(parameters=[parameter])).results[0]

    def change_state(self, transition, node='/drive_bridge', timeout=60.0):
        """Request a lifecycle transition by label (change_state service); return success."""
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState
        ids = {'configure': Transition.TRANSITION_CONFIGURE,
               'activate': Transition.TRANSITION_ACTIVATE,
               'deactivate': Transition.TRANSITION_DEACTIVATE,
               'cleanup': Transition.TRANSITION_CLEANUP}
        request = ChangeState.Request(transition=Transition(id=ids[transition]))
        return self.call(ChangeState, node + '/change_state', request, timeout=timeout).success

    def send_goal(self, goal_id, pose, duration, subscribers=1, timeout=30.0):
        """Publish a PoseGoal once ``subscribers`` subscriptions matched; return the time."""
        from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
        self.wait_for(lambda: self.goal_pub.get_subscription_count() >= subscribers, timeout,
                      '%d subscriptions of /cdpr/pose_goal' % subscribers)
        since = time.monotonic()
        x, y, z, psi, theta = (float(v) for v in pose)
        msg = PoseGoal(goal_id=goal_id, duration=float(duration),
                       pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta))
        msg.header.frame_id = 'cdpr_base'
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.goal_pub.publish(msg)
        return since

    def close(self):
        if self._closed:
            return
        self._closed = True
        self._thread.join(5.0)
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self.context.try_shutdown()


def distance(a, b):
    """Euclidean distance of the positions (x, y, z) of two poses."""
    return math.sqrt(sum((a[k] - b[k]) ** 2 for k in range(3)))


# ----------------------------------------------------------- CLI helpers
#: GoalStatus codes (cdpr_msgs/msg/GoalStatus.msg).
ACCEPTED, REJECTED, EXECUTING, SUCCEEDED, ABORTED, CANCELED = range(6)
STATUS_NAMES = ('ACCEPTED', 'REJECTED', 'EXECUTING', 'SUCCEEDED', 'ABORTED', 'CANCELED')
REASON_NONE, REASON_NOT_FINITE, REASON_OUT_OF_RANGE, REASON_OUTSIDE_WORKSPACE = range(4)
REASON_CABLE_LIMITS, REASON_TENSION_LIMITS, REASON_BUSY, REASON_FAULT = range(4, 8)

HOME = (0.0, 0.0, 0.0, 0.0, 1.5707963267948966)


def yaml_number(value):
    """Return ``value`` as a YAML float (``.nan``, ``.inf`` for the special values)."""
    value = float(value)
    if math.isnan(value):
        return '.nan'
    if math.isinf(value):
        return '.inf' if value > 0 else '-.inf'
    return repr(value)


def pose_yaml(pose):
    return '{x: %s, y: %s, z: %s, psi: %s, theta: %s}' % tuple(yaml_number(v) for v in pose)


def publish_goal(stack, goal_id, pose, duration, wait_matching=1):
    """``ros2 topic pub --once -w N /cdpr/pose_goal cdpr_msgs/msg/PoseGoal "{...}"``."""
    since = time.monotonic()
    values = '{goal_id: %s, pose: %s, duration: %s}' % (
        goal_id, pose_yaml(pose), yaml_number(duration))
    result = stack.ros2('topic', 'pub', '--once', '-w', str(wait_matching), '/cdpr/pose_goal',
                        'cdpr_msgs/msg/PoseGoal', values, timeout=60.0)
    assert result.returncode == 0, 'ros2 topic pub failed:\n' + result.describe()
    return since


_TRIGGER = re.compile(r"success=(True|False), message=(['\"])(.*)\2\)")


def call_trigger(stack, service, timeout=60.0):
    """``ros2 service call <service> std_srvs/srv/Trigger``; return (success, message, result)."""
    result = stack.ros2('service', 'call', service, 'std_srvs/srv/Trigger', timeout=timeout)
    match = _TRIGGER.search(result.stdout)
    assert result.returncode == 0 and match, ('no Trigger response from %s:\n%s'
                                              % (service, result.describe()))
    return match.group(1) == 'True', match.group(3), result


def wait_steady_loop(stack, quiet=2.0, timeout=30.0):
    """
    Wait until the loop's overrun counter stays put for ``quiet`` s (bounded).

    The first seconds after a launch, the other processes still load their kernels
    and the machine has no core to spare; a measurement of every 1 kHz cycle starts
    after that. Returns the overruns seen (or None without loop statistics).
    """
    observer = stack.observer
    deadline = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        overruns = observer.controller_values().get('overruns')
        if overruns != last:
            last, since = overruns, time.monotonic()
        elif time.monotonic() - since >= quiet:
            break
        time.sleep(0.1)
    return last


def make_ready_for_goal(stack, timeout=30.0):
    """Bring the controller to HOLDING without a stop latch (reset / resume if needed)."""
    observer = stack.observer
    values = observer.wait_for(observer.controller_values, timeout, 'controller diagnostics')
    if values.get('state') in ('QUICK_STOP', 'FAULT', 'IDLE'):
        ok, message = observer.trigger('/cdpr/reset')
        assert ok, '/cdpr/reset refused: %s' % message
    observer.wait_state('HOLDING', timeout)
    if observer.controller_values().get('stop_latched') == 'True':
        ok, message = observer.trigger('/cdpr/resume')
        assert ok, '/cdpr/resume refused: %s' % message
    observer.wait_for(lambda: (observer.controller_values() or {}).get('stop_latched')
                      == 'False' and observer.controller_state() == 'HOLDING',
                      timeout, 'HOLDING without stop latch (last: %s)'
                      % observer.controller_values())


def wait_settled(stack, tolerance=3e-5, window=0.5, timeout=20.0):
    """Wait until /cdpr/pose stays within ``tolerance`` [m] for ``window`` s; return it."""
    observer = stack.observer
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        t0 = time.monotonic()
        first = observer.latest_pose()
        time.sleep(window)
        poses = observer.poses_since(t0)
        if first is not None and poses and \
                max(distance(p, first) for p in poses) <= tolerance:
            return poses[-1]
    raise AssertionError('/cdpr/pose did not settle within %g m for %g s in %g s'
                         % (tolerance, window, timeout))


def describe_status(row):
    if row is None:
        return 'no status'
    _, goal_id, status, reason, message = row
    name = STATUS_NAMES[status] if status < len(STATUS_NAMES) else str(status)
    return 'goal %s: %s (reason %d) %r' % (goal_id, name, reason, message)


def assert_converged(stack, goal, tolerance=0.002, angle_tolerance=0.01, timeout=10.0):
    """Assert that /cdpr/pose settles within ``tolerance`` [m] of ``goal`` (angles: rad)."""
    observer = stack.observer
    last = [None]

    def near():
        pose = observer.latest_pose()
        last[0] = pose
        return pose is not None and distance(pose, goal) <= tolerance and all(
            abs(pose[k] - goal[k]) <= angle_tolerance for k in (3, 4))
    try:
        observer.wait_for(near, timeout, 'the pose within %g m of the goal' % tolerance)
    except AssertionError:
        raise AssertionError(
            '/cdpr/pose %s is %.4f m from the goal %s (tolerance %g m, angles %g rad)'
            % (last[0], distance(last[0], goal), goal, tolerance, angle_tolerance)) from None
    return last[0]


#: How long the shutdown tests wait for ``ros2 launch`` to exit after SIGINT [s]:
#: below its sigterm_timeout (5 s), after which it would escalate to SIGTERM (a
#: problem :func:`clean_shutdown_problems` reports). On the shared 2-core VM a clean
#: exit took 0.5 to 4.6 s, so the wait is no tighter than the escalation.
SIGINT_WAIT = 4.5


def clean_shutdown_problems(stopped, processes):
    """Return what is wrong with how a stack stopped on SIGINT (empty list: clean)."""
    problems = []
    if stopped.returncode is None:
        problems.append('ros2 launch still running %.1f s after SIGINT' % stopped.seconds)
    elif stopped.returncode != 0:
        problems.append('ros2 launch exited with %s' % stopped.returncode)
    if stopped.leftovers:
        problems.append('processes of the group left after the launch exited: %s'
                        % stopped.leftovers)
    output = stopped.output
    for process in processes:
        if not re.search(r'\[INFO\] \[%s-\d+\]: process has finished cleanly' % re.escape(process),
                         output):
            problems.append('no "process has finished cleanly" for %s' % process)
    for bad in ('Traceback', 'process has died', "sending signal 'SIGTERM'",
                "sending signal 'SIGKILL'"):
        if bad in output:
            problems.append('%r in the launch output' % bad)
    return problems


def goal_timeline(stack, goal_id, since):
    """Return the goal's statuses and the controller's states after ``since`` as one text."""
    observer = stack.observer
    events = [(t, 'status ' + describe_status((t, g, s, r, m)))
              for t, g, s, r, m in observer.statuses_of(goal_id, since=since)]
    with observer._lock:
        diagnostics = [(t, v) for t, n, v in observer.diagnostics
                       if t >= since and n == CONTROLLER_DIAGNOSTIC]
    state = None
    for t, values in diagnostics:
        if values.get('state') != state:
            state = values.get('state')
            events.append((t, 'controller %s' % state))
    events.sort()
    return '; '.join('+%.2f s %s' % (t - since, text) for t, text in events)


def assert_goal_succeeded(stack, goal_id, goal, since, timeout=60.0, tolerance=0.002):
    """
    Wait for the goal's final status and for the pose; assert SUCCEEDED and convergence.

    The failure message says both (a goal reported ABORTED whose platform still reached
    the goal is a different bug from one that never got there) and the timeline.
    """
    final = stack.observer.wait_final_status(goal_id, timeout, since=since)
    try:
        pose = assert_converged(stack, goal, tolerance=tolerance)
        converged = 'the pose converged to %.5f m of the goal' % distance(pose, goal)
        ok = True
    except AssertionError as error:
        converged, ok = str(error), False
    if final[2] != SUCCEEDED or not ok:
        # The loop's own account (a loop that misses its deadlines explains a fault).
        values = stack.observer.controller_values() or {}
        loop = {key: values[key] for key in ('cycles', 'overruns', 'overrun_ratio',
                                             'compute_p50', 'compute_p99', 'sched_fifo')
                if key in values}
        raise AssertionError('%s; %s. Timeline: %s. Loop: %s' % (
            describe_status(final), converged, goal_timeline(stack, goal_id, since), loop))
    return final
