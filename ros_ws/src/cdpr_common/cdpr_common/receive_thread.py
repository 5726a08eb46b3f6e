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
High-rate subscriptions served by one dedicated thread, beside the executor.

Why: every wake-up of rclpy's (Jazzy) executor rebuilds its wait set from all
entities of all nodes in Python. Measured on the 2-core development machine,
that costs about 1 ms of CPU per message or timer: a 100 Hz subscription takes
10-15 % of a core before its callback does anything. A thread that keeps one
wait set over a few subscriptions and takes their messages directly (the
pattern of ``rclpy.wait_for_message``) costs about a quarter of that.

:class:`ReceiveThread` creates normal subscriptions on the node (same topic
names, QoS, graph entries, ``ros2 topic info``) in a callback group that the
executor never runs (``ThreadOwnedGroup``), and takes their messages on
its own thread, calling the callbacks there. The callbacks must therefore be
safe against the executor's callbacks: hand data over by swapping whole
objects, and publish (rclpy publishers are thread-safe).

Where rclpy's wait-set API is not available (the ROS-less test harness), the
subscriptions are plain executor subscriptions and no thread is started: the
callbacks are the same, only the thread differs.
"""

import contextlib
import threading


def _wait_set_api():
    """Return rclpy's C binding (what ``rclpy.wait_for_message`` uses), or None."""
    try:
        from rclpy.impl.implementation_singleton import rclpy_implementation
    except ImportError:          # the ROS-less harness: no wait sets
        return None
    return rclpy_implementation


class ReceiveThread:
    """
    A thread taking the messages of some subscriptions of ``node`` (module docstring).

    Parameters
    ----------
    node : rclpy.node.Node
        Owner of the subscriptions.
    name : str
        Thread name.
    on_error : callable, optional
        ``on_error(exception)`` when a callback raises (default: the node's logger).
        The thread keeps running; :attr:`errors` counts.

    """

    def __init__(self, node, name='cdpr_receive', on_error=None):
        """Prepare the callback group; nothing runs until :meth:`start`."""
        self._node = node
        self._name = name
        self._on_error = on_error
        self._subscriptions = []
        self._thread = None
        self._running = False
        self._guard = None
        self.errors = 0
        self.messages = 0
        self._rclpy = _wait_set_api()
        self.threaded = self._rclpy is not None
        self._group = _thread_owned_group() if self.threaded else None

    def create_subscription(self, msg_type, topic, callback, qos_profile):
        """Create a subscription whose callback runs on this thread; return it."""
        if not self.threaded:
            return self._node.create_subscription(msg_type, topic, callback, qos_profile)
        subscription = self._node.create_subscription(msg_type, topic, callback, qos_profile,
                                                      callback_group=self._group)
        self._subscriptions.append(subscription)
        return subscription

    def start(self):
        """Start taking messages (once; after the subscriptions are created)."""
        if not self.threaded or self._thread is not None:
            return
        self._guard = self._node.create_guard_condition(lambda: None,
                                                        callback_group=self._group)
        self._running = True
        self._thread = threading.Thread(target=self._run, name=self._name, daemon=True)
        self._thread.start()

    def stop(self, timeout=2.0):
        """Stop the thread (before the node is destroyed) and join it."""
        thread, self._thread = self._thread, None
        if thread is None:
            return
        self._running = False
        self._guard.trigger()
        thread.join(timeout)

    def _report(self, error):
        self.errors += 1
        if self._on_error is not None:
            self._on_error(error)
        else:
            self._node.get_logger().error('%s: callback failed: %r' % (self._name, error),
                                          throttle_duration_sec=5.0)

    def _run(self):
        subscriptions = list(self._subscriptions)
        context = self._node.context
        with contextlib.ExitStack() as stack:
            for subscription in subscriptions:
                stack.enter_context(subscription.handle)
            stack.enter_context(self._guard.handle)
            stack.enter_context(context.handle)
            wait_set = self._rclpy.WaitSet(len(subscriptions), 1, 0, 0, 0, 0, context.handle)
            handles = [(s.handle, s.handle.pointer, s.msg_type, s.raw, s.callback)
                       for s in subscriptions]
            while self._running and context.ok():
                wait_set.clear_entities()
                for handle, _, _, _, _ in handles:
                    wait_set.add_subscription(handle)
                wait_set.add_guard_condition(self._guard.handle)
                wait_set.wait(-1)
                if not self._running:
                    break
                ready = wait_set.get_ready_entities('subscription')
                for handle, pointer, msg_type, raw, callback in handles:
                    if pointer not in ready:
                        continue
                    taken = handle.take_message(msg_type, raw)
                    if taken is None:
                        continue
                    self.messages += 1
                    try:
                        callback(taken[0])
                    except Exception as error:    # noqa: B902 - counted, reported, go on
                        self._report(error)


def _thread_owned_group():
    from rclpy.callback_groups import CallbackGroup

    class ThreadOwnedGroup(CallbackGroup):
        """A callback group the executor never runs: :class:`ReceiveThread` takes it."""

        def can_execute(self, entity):
            return False

        def beginning_execution(self, entity):
            return False

        def ending_execution(self, entity):
            pass

    return ThreadOwnedGroup()
