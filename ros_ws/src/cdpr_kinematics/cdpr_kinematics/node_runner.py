# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
The ``main()`` of every node executable of the stack, written once.

Jazzy's shape (rclpy examples): init, spin inside ``try``, return quietly on
``KeyboardInterrupt``/``ExternalShutdownException``, and in ``finally``
destroy the node and ``rclpy.try_shutdown()``. A ``ValueError`` from the
constructor is a bad parameter: one clear line on stderr and exit status 1,
before anything moves.

Shutdown in order, never from inside a callback. rclpy's own signal handlers
shut the context down from the signal, while timers, loop threads and
coroutines still publish ("publisher's context is invalid"). So ``rclpy.init``
gets ``SignalHandlerOptions.NO``; SIGINT and SIGTERM are blocked in every
thread (the mask is inherited by the threads rclpy and DDS start) and taken
synchronously by one watcher thread (``signal.sigwait``), which triggers a guard
condition. The executor runs that guard's callback between two other
callbacks; it ends the spin. Then the nodes are destroyed (each stops its
threads first: the controller its real-time loop and brings the drives to
their safe state, the drive bridge closes its buses) and only then the context
is shut down. Ctrl-C, ``ros2 launch``'s SIGINT and its SIGTERM escalation all
take that path; further signals during the shutdown are ignored.
"""

import signal
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

#: Signals that stop a node process cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _never_called(number, frame):
    """Handler of the blocked stop signals (sigtimedwait takes them first)."""


class StopRequested(KeyboardInterrupt):
    """Raised by the stop guard's callback: a stop signal arrived."""


class _SignalWatcher:
    """Block the stop signals and wait for them on a thread of their own."""

    def __init__(self):
        self.signal = None
        self._guards = []
        self._lock = threading.Lock()
        self._blocked = False
        self._thread = None
        self._done = threading.Event()
        self._previous = {}

    def start(self):
        if not hasattr(signal, 'pthread_sigmask') or \
                threading.current_thread() is not threading.main_thread():
            return
        # A signal whose disposition is SIG_IGN is discarded even while blocked: a
        # process started in the background of a non-interactive shell (and what it
        # starts, ros2 launch's nodes) inherits SIGINT ignored. Give both signals a
        # handler (it never runs: they are blocked and taken by sigtimedwait).
        self._previous = {number: signal.signal(number, _never_called)
                          for number in STOP_SIGNALS}
        signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        self._blocked = True
        self._thread = threading.Thread(target=self._wait, name='cdpr_signals', daemon=True)
        self._thread.start()

    def _wait(self):
        number = None
        while number is None and not self._done.is_set():
            info = signal.sigtimedwait(STOP_SIGNALS, 0.5)
            number = None if info is None else info.si_signo
        if number is None:
            return
        with self._lock:
            self.signal = number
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
        """Unblock the signals again (a test runs ``main`` in its own process)."""
        self._done.set()
        if self._thread is not None:
            self._thread.join(1.0)
        if self._blocked:
            # A signal that arrives from now on (or is pending) is ignored, not fatal.
            for number in STOP_SIGNALS:
                signal.signal(number, signal.SIG_IGN)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
            for number, handler in self._previous.items():
                signal.signal(number, handler)
            self._blocked = False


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
        0 after a normal shutdown (signal or external shutdown), 1 for bad parameters.

    """
    watcher = _SignalWatcher()
    watcher.start()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    status = 0
    try:
        node = node_class()
        watcher.watch(node)
        executor = (executor_class or SingleThreadedExecutor)()
        executor.add_node(node)
        for other in getattr(node, 'composed_nodes', ()):
            executor.add_node(other)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:  # bad parameters: one clear line, no motion, exit 1
        print('%s: %s' % (executable, error), file=sys.stderr)
        status = 1
    finally:
        try:
            if node is not None:
                node.destroy_node()
        finally:
            rclpy.try_shutdown()
            watcher.finish()
    return status
