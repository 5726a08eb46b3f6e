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
The ``main()`` of every node executable of the stack, written once.

Jazzy's shape (rclpy examples): init, spin inside ``try``, return quietly on
``KeyboardInterrupt``/``ExternalShutdownException``, and in ``finally``
destroy the node and ``rclpy.try_shutdown()``. A ``ValueError`` from the
constructor is a bad parameter: one clear line on stderr and exit status 1,
before anything moves. An exception while the node spins (a ``ValueError`` too) is
a node error, not a parameter's: it is logged with its traceback by the node's
logger and the process exits with status 2, after the same orderly shutdown.

Shutdown in order, never from inside a callback. rclpy's own signal handlers
shut the context down from the signal, while timers, loop threads and
coroutines still publish ("publisher's context is invalid"). So ``rclpy.init``
gets ``SignalHandlerOptions.NO``, and SIGINT and SIGTERM get a handler of ours
plus CPython's wake-up file descriptor (``signal.set_wakeup_fd``, what asyncio
uses): whichever thread the kernel hands the signal to, CPython's C handler
writes its number into a socket, and a watcher thread that reads it triggers a
guard condition. The executor runs that guard's callback between two other
callbacks; it ends the spin. (Python-level handlers alone would wait until the
main thread leaves ``rcl_wait``; a blocked signal with ``sigwait`` misses the
signals that the kernel hands to threads started before the mask.) Then the
nodes are destroyed (each stops its threads first: the controller its
real-time loop and brings the drives to their safe state, the drive bridge
closes its buses) and only then the context is shut down. Ctrl-C,
``ros2 launch``'s SIGINT and its SIGTERM escalation all take that path; further
signals during the shutdown are ignored.

A signal whose disposition is SIG_IGN is discarded by the kernel: a process
started in the background of a non-interactive shell (and every node that
``ros2 launch`` starts from there) inherits SIGINT ignored. Installing our
handler replaces that, as rclpy's own handlers do.
"""

import signal
import socket
import sys
import threading
import traceback

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

#: Signals that stop a node process cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _noted(number, frame):
    """Python-level handler of the stop signals: the watcher thread does the work."""


class StopRequested(KeyboardInterrupt):
    """Raised by the stop guard's callback: a stop signal arrived."""


class _SignalWatcher:
    """Route the stop signals to a guard condition through CPython's wake-up fd."""

    def __init__(self):
        self.signal = None
        self._guards = []
        self._lock = threading.Lock()
        self._thread = None
        self._done = False
        self._previous = {}
        self._previous_fd = None
        self._sockets = None

    def start(self):
        if threading.current_thread() is not threading.main_thread():
            return      # signal handlers can only be set from the main thread
        reader, writer = socket.socketpair()
        writer.setblocking(False)
        reader.settimeout(0.5)
        self._sockets = (reader, writer)
        self._previous = {number: signal.signal(number, _noted) for number in STOP_SIGNALS}
        self._previous_fd = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._wait, name='cdpr_signals', daemon=True)
        self._thread.start()

    def _wait(self):
        reader = self._sockets[0]
        while not self._done:
            try:
                data = reader.recv(64)
            except socket.timeout:
                continue
            except OSError:        # closed by finish()
                return
            numbers = [number for number in data if number in STOP_SIGNALS]
            if numbers:
                break
        else:
            return
        with self._lock:
            self.signal = numbers[0]
            guards = list(self._guards)
        for guard in guards:
            guard.trigger()

    def watch(self, node):
        """Give ``node`` a guard condition that ends the spin when a signal arrived."""
        def stop():
            raise StopRequested('signal %d' % self.signal)
        guard = node.create_guard_condition(stop)
        with self._lock:
            self._guards.append(guard)
            arrived = self.signal is not None
        if arrived:
            guard.trigger()

    def finish(self):
        """
        Hand the signals back: to a handler somebody had installed, else ignore them.

        A process on its way out gets Ctrl-C's SIGINT twice (the terminal's, to the
        whole process group, and the one ros2 launch forwards): the default
        handler would turn a late second one into a traceback or exit status -2.
        """
        if self._sockets is None:
            return
        self._done = True
        if self._thread is not None:
            self._thread.join(1.0)
        signal.set_wakeup_fd(self._previous_fd if self._previous_fd is not None else -1)
        for number, handler in self._previous.items():
            default = handler in (signal.SIG_DFL, signal.default_int_handler, None)
            signal.signal(number, signal.SIG_IGN if default else handler)
        for sock in self._sockets:
            sock.close()
        self._sockets = None


def run_node(node_class, executable, args=None, executor_class=None):
    """
    Create ``node_class()``, spin it (and its composed nodes) until a stop signal.

    Parameters
    ----------
    node_class : type
        The rclpy ``Node`` subclass; constructed without arguments. Nodes it
        lists in an attribute ``composed_nodes`` (the hardware node of the
        controller process) are spun by the same executor and destroyed by it.
    executable : str
        Name of the executable, the prefix of the error line.
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (None: ``sys.argv``).
    executor_class : type, optional
        Executor, created after ``rclpy.init`` (default SingleThreadedExecutor).

    Returns
    -------
    int
        0 after a normal shutdown (signal or external shutdown), 1 for bad parameters
        (a ``ValueError`` of the constructor), 2 for an error while spinning (logged
        with its traceback).

    """
    watcher = _SignalWatcher()
    watcher.start()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    status = 0
    try:
        try:
            node = node_class()
        except ValueError as error:  # bad parameters: one clear line, no motion, exit 1
            print('%s: %s' % (executable, error), file=sys.stderr)
            status = 1
        if node is not None:
            watcher.watch(node)
            executor = (executor_class or SingleThreadedExecutor)()
            executor.add_node(node)
            for other in getattr(node, 'composed_nodes', ()):
                executor.add_node(other)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:   # noqa: B902 - a node error: logged with its traceback, exit 2
        message = '%s: node error %s, the node stops:\n%s' % (
            executable, 'while starting' if node is None else 'while spinning',
            traceback.format_exc())
        if node is not None:
            node.get_logger().error(message)
        else:
            print(message, file=sys.stderr)
        status = 2
    finally:
        try:
            if executor is not None:
                executor.shutdown()      # its guard conditions go before the context
            if node is not None:
                node.destroy_node()
        finally:
            rclpy.try_shutdown()
            watcher.finish()
    return status
