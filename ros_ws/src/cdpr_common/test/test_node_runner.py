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
The node runner: stop signals, bad parameters and node errors.

Stop signals reach the runner's watcher, whichever thread the kernel picks.

A process started in the background of a non-interactive shell (and every node
``ros2 launch`` starts from there) inherits SIGINT as SIG_IGN, which the kernel
discards; and a process-directed signal goes to any thread, also one started
before the runner (DDS, imports). The watcher gives both stop signals a handler
and CPython's wake-up fd, and reads the fd on its own thread, which triggers the
guard condition that ends the spin. Run in a child process with minimal
stand-ins for the rclpy names the runner imports (no ROS here), a thread
started before the watcher, and the main thread busy in a C call (a sleep), as
it is inside ``rcl_wait``.

A ``ValueError`` of the node's constructor is a bad parameter (one line, exit 1);
an exception while it spins is a node error (traceback logged, exit 2).
"""

import json
import signal
import subprocess
import sys
import textwrap

import pytest

#: A stand-in rclpy (the modules node_runner imports) for the child interpreters; the
#: child adds what it needs to ``rclpy`` afterwards.
STAND_IN_RCLPY = textwrap.dedent("""
    import sys, types
    rclpy = types.ModuleType('rclpy')
    executors = types.ModuleType('rclpy.executors')
    executors.ExternalShutdownException = type('ExternalShutdownException', (Exception,), {})
    executors.SingleThreadedExecutor = object
    signals = types.ModuleType('rclpy.signals')
    signals.SignalHandlerOptions = types.SimpleNamespace(NO=0)
    rclpy.executors, rclpy.signals = executors, signals
    sys.modules.update({'rclpy': rclpy, 'rclpy.executors': executors,
                        'rclpy.signals': signals})
""")

CHILD = STAND_IN_RCLPY + textwrap.dedent("""
    import signal, threading
    import time
    from cdpr_common import node_runner

    early = threading.Thread(target=time.sleep, args=(30.0,), daemon=True)
    early.start()                      # a thread from before the runner (DDS, imports)
    triggered = threading.Event()

    class Guard:
        def trigger(self):
            triggered.set()

    class Node:
        def create_guard_condition(self, callback):
            self.callback = callback
            return Guard()

    watcher = node_runner._SignalWatcher()
    watcher.start()
    node = Node()
    watcher.watch(node)
    print('ready', flush=True)
    assert triggered.wait(10.0), 'no signal seen'   # the main thread waits in C
    try:
        node.callback()
    except node_runner.StopRequested as stop:
        print('stopped', watcher.signal, flush=True)
    watcher.finish()
""")


@pytest.mark.parametrize('number', [signal.SIGINT, signal.SIGTERM])
def test_a_stop_signal_ends_the_spin_even_if_the_shell_ignored_sigint(number):
    child = subprocess.Popen(
        [sys.executable, '-c', CHILD], stdout=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        assert child.stdout.readline().strip() == 'ready'
        child.send_signal(number)
        out, _ = child.communicate(timeout=10.0)
    finally:
        child.kill()
    assert out.strip() == 'stopped %d' % number
    assert child.returncode == 0


RUNNER_CHILD = STAND_IN_RCLPY + textwrap.dedent("""
    import json
    events = []
    rclpy.init = lambda args=None, signal_handler_options=None: events.append('init')
    rclpy.try_shutdown = lambda: events.append('try_shutdown')
    from cdpr_common import node_runner

    class Logger:
        def error(self, message):
            events.append('logged: ' + message)

    class Node:
        def __init__(self):
            if sys.argv[1] == 'bad_parameter':
                raise ValueError('max_speed must be > 0, got -1.0')

        def create_guard_condition(self, callback):
            return object()

        def get_logger(self):
            return Logger()

        def on_timer(self):
            raise ValueError('singular matrix in the timer callback')

        def destroy_node(self):
            events.append('destroy_node')

    class Executor:
        def add_node(self, node):
            self.node = node

        def spin(self):
            self.node.on_timer()

        def shutdown(self):
            events.append('executor_shutdown')

    status = node_runner.run_node(Node, 'test_node', [], executor_class=Executor)
    print(json.dumps({'status': status, 'events': events}))
""")


def _run_runner(case):
    done = subprocess.run([sys.executable, '-c', RUNNER_CHILD, case], capture_output=True,
                          text=True, timeout=30.0)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout), done.stderr


def test_a_value_error_of_the_constructor_is_a_bad_parameter():
    result, stderr = _run_runner('bad_parameter')
    assert result['status'] == 1
    # One clear line, no traceback; nothing was created, rclpy is shut down.
    assert stderr == 'test_node: max_speed must be > 0, got -1.0\n'
    assert result['events'] == ['init', 'try_shutdown']


def test_a_value_error_while_spinning_is_a_node_error_with_its_traceback():
    result, stderr = _run_runner('spin_error')
    assert result['status'] == 2
    assert stderr == ''                     # it goes to the node's logger
    logged = [e for e in result['events'] if e.startswith('logged: ')]
    assert len(logged) == 1
    message = logged[0]
    assert message.startswith('logged: test_node: node error while spinning, the node stops:')
    # The traceback names the callback that raised, and the error itself.
    assert 'Traceback (most recent call last)' in message and 'in on_timer' in message
    assert 'ValueError: singular matrix in the timer callback' in message
    # The same orderly shutdown as after a stop signal.
    assert result['events'][-3:] == ['executor_shutdown', 'destroy_node', 'try_shutdown']
