# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Stop signals reach the node runner's watcher, even when the shell made SIGINT ignored.

A process started in the background of a non-interactive shell (and every node
``ros2 launch`` starts from there) inherits SIGINT as SIG_IGN; a blocked but
ignored signal is discarded by the kernel. The watcher gives both stop signals
a handler, blocks them, and takes them with sigtimedwait on its own thread,
which triggers the guard condition that ends the spin. Run in a child process
with minimal stand-ins for the rclpy names the runner imports (no ROS here).
"""

import signal
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent('''
    import signal, sys, threading, types
    rclpy = types.ModuleType('rclpy')
    executors = types.ModuleType('rclpy.executors')
    executors.ExternalShutdownException = type('ExternalShutdownException', (Exception,), {})
    executors.SingleThreadedExecutor = object
    signals = types.ModuleType('rclpy.signals')
    signals.SignalHandlerOptions = types.SimpleNamespace(NO=0)
    rclpy.executors, rclpy.signals = executors, signals
    sys.modules.update({'rclpy': rclpy, 'rclpy.executors': executors,
                        'rclpy.signals': signals})
    from cdpr_kinematics import node_runner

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
    assert triggered.wait(10.0), 'no signal seen'
    try:
        node.callback()
    except node_runner.StopRequested as stop:
        print('stopped', watcher.signal, flush=True)
    watcher.finish()
''')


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
