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
The ROS-less graph: simulated time, endpoints, queues and the test's controls.

One :class:`Graph` exists per :func:`rosless.install`. It owns the simulated
clock, every node, publisher, subscription, timer, service and action server,
and runs callbacks only when the test asks:

- ``graph.spin_once()``: run every ready callback (queued messages, service
  requests and responses, action steps, guard conditions, resumable
  coroutines) until nothing is ready; time does not move;
- ``graph.advance(dt)``: move the simulated time by ``dt`` seconds, firing each
  timer at each of its due times in time order (ties in creation order) and
  running the ready callbacks after each firing;
- ``graph.run_until(predicate, timeout)``: advance timer by timer until the
  predicate holds, raising :class:`WaitTimeout` after ``timeout`` seconds.

Exceptions raised in callbacks propagate to the test (rclpy's executor would
print them and stop spinning).
"""

import collections
import itertools

from . import qos as qos_module
from .messages import check_message
from .parameters import load_params_file

LogRecord = collections.namedtuple('LogRecord', 'time_ns level logger message')
QoSIncompatibility = collections.namedtuple(
    'QoSIncompatibility', 'topic publisher_node subscription_node policies')
PublishedMessage = collections.namedtuple('PublishedMessage', 'time_ns publisher_node message')


class TopicTypeError(TypeError):
    """Endpoints of one topic (or service/action name) disagree on the type."""


class WaitTimeout(TimeoutError):
    """``run_until`` reached its simulated-time budget."""


class Topic:
    """Endpoints and bounded publish history of one topic."""

    def __init__(self, name, msg_type, history_depth):
        self.name = name
        self.msg_type = msg_type
        self.publishers = []
        self.subscriptions = []
        self.history = collections.deque(maxlen=history_depth)

    @property
    def type_name(self):
        """``'pkg/msg/Type'`` of the topic."""
        return type_name_of(self.msg_type)

    def messages(self):
        """Return the recorded messages, oldest first."""
        return [record.message for record in self.history]


def type_name_of(cls):
    """Return ``'pkg/kind/Type'`` of a generated message/service/action class."""
    if hasattr(cls, '_kind'):
        return cls._type_name
    if hasattr(cls, '_spec'):
        return cls._spec.full_name
    raise TypeError('%r is not a generated ROS interface class' % (cls,))


class Graph:
    """
    Simulated ROS graph driven by the test.

    Parameters
    ----------
    factory : rosless.messages.MessageFactory
        Source of the message classes.
    start_time : float
        Simulated clock at start [s] (non-zero, so stamps are never 'unset').
    history_depth : int
        Messages kept per topic for inspection.
    parameters : dict, path-like, list of those, or None
        Params-file documents (``{'/**': {'ros__parameters': {...}}}``) or
        paths of params files applied to every node created.

    """

    def __init__(self, factory, start_time=1000.0, history_depth=1000, parameters=None):
        self.factory = factory
        self.now_ns = int(round(start_time * 1e9))
        self.history_depth = history_depth
        self.nodes = []
        self.topics = {}
        self.services = {}
        self.action_servers = {}
        self.timers = []
        self.qos_events = []
        self.callback_errors = []
        self.log = []
        self.spin_budget = 0.0
        self.spin_interrupt = KeyboardInterrupt
        self.max_wait = 60.0
        self.initialized = False
        self.shutdown_count = 0
        self.global_args = []
        self.unserved = {}
        self._ready = collections.deque()
        self._sequence = itertools.count()
        self._params_documents = []
        self._test_node = None
        for item in _as_list(parameters):
            self.add_parameters(item)

    # ----------------------------------------------------------------- set-up
    def add_parameters(self, document):
        """Add a params-file document (dict) or the path of a params file."""
        if not isinstance(document, dict):
            document = load_params_file(document)
        self._params_documents.append(document)

    @property
    def params_documents(self):
        """Params-file documents applied to new nodes, in order."""
        return list(self._params_documents)

    def next_sequence(self):
        """Return a new creation sequence number (orders timers and endpoints)."""
        return next(self._sequence)

    # -------------------------------------------------------------- endpoints
    def _topic(self, name, msg_type, endpoint):
        topic = self.topics.get(name)
        if topic is None:
            topic = self.topics[name] = Topic(name, msg_type, self.history_depth)
        elif topic.msg_type is not msg_type:
            raise TopicTypeError(
                "topic '%s' has type %s; %s asks for %s" % (
                    name, topic.type_name, endpoint, type_name_of(msg_type)))
        return topic

    def add_publisher(self, publisher):
        """Register a publisher; check its type against the topic's."""
        topic = self._topic(publisher.topic_name, publisher.msg_type,
                            'a publisher of node %s' % publisher.node_name)
        topic.publishers.append(publisher)
        for subscription in topic.subscriptions:
            self._match(publisher, subscription)

    def add_subscription(self, subscription):
        """Register a subscription; check its type; replay transient-local data."""
        topic = self._topic(subscription.topic_name, subscription.msg_type,
                            'a subscription of node %s' % subscription.node_name)
        topic.subscriptions.append(subscription)
        for publisher in topic.publishers:
            if self._match(publisher, subscription) and (
                    publisher.qos_profile.durability
                    == qos_module.DurabilityPolicy.TRANSIENT_LOCAL
                    and subscription.qos_profile.durability
                    == qos_module.DurabilityPolicy.TRANSIENT_LOCAL):
                for message in publisher.latched:
                    subscription.enqueue(message.copy())

    def _match(self, publisher, subscription):
        problems = qos_module.incompatibilities(publisher.qos_profile, subscription.qos_profile)
        if problems:
            self.qos_events.append(QoSIncompatibility(
                publisher.topic_name, publisher.node_name, subscription.node_name,
                tuple(problems)))
            self.record_log('WARN', 'rosless', (
                "New subscription on '%s' of node %s has QoS incompatible with a publisher "
                'of node %s (%s): no messages will be delivered' % (
                    publisher.topic_name, subscription.node_name, publisher.node_name,
                    ', '.join(problems))))
            subscription.incompatible_publishers.add(id(publisher))
            publisher.incompatible_subscriptions.add(id(subscription))
            for owner, attribute in ((subscription, 'incompatible_qos'),
                                     (publisher, 'incompatible_qos')):
                callback = getattr(owner.event_callbacks, attribute, None)
                if callback is not None:
                    self.schedule(callback, QoSIncompatibility(
                        publisher.topic_name, publisher.node_name, subscription.node_name,
                        tuple(problems)))
            return False
        return True

    def remove_endpoint(self, endpoint):
        """Unregister a publisher or subscription."""
        topic = self.topics.get(endpoint.topic_name)
        if topic is None:
            return
        for group in (topic.publishers, topic.subscriptions):
            if endpoint in group:
                group.remove(endpoint)

    def publish(self, publisher, message):
        """Check ``message`` and deliver a copy to each matched subscription."""
        check_message(message)
        topic = self.topics[publisher.topic_name]
        topic.history.append(PublishedMessage(self.now_ns, publisher.node_name, message.copy()))
        for subscription in topic.subscriptions:
            if id(publisher) in subscription.incompatible_publishers:
                continue
            subscription.enqueue(message.copy())

    # ------------------------------------------------------- services/actions
    def register_named(self, table, kind, entity):
        """Register a service or action server under its unique name."""
        existing = table.get(entity.name)
        if existing is not None:
            if existing.srv_type is not entity.srv_type:
                raise TopicTypeError('%s %s has type %s; a new one asks for %s' % (
                    kind, entity.name, type_name_of(existing.srv_type),
                    type_name_of(entity.srv_type)))
            raise TopicTypeError('%s %s is already offered by node %s' % (
                kind, entity.name, existing.node_name))
        table[entity.name] = entity
        for client, request, future in self.unserved.pop(entity.name, []):
            self.schedule(client.serve, request, future)

    # -------------------------------------------------------------- execution
    def schedule(self, callback, *args):
        """Queue ``callback(*args)`` to run at the next spin."""
        self._ready.append((callback, args))

    def record_log(self, level, logger, message):
        """Store one log line (tests read ``graph.log``)."""
        self.log.append(LogRecord(self.now_ns, level, logger, str(message)))

    def _subscriptions(self):
        for topic in list(self.topics.values()):
            for subscription in list(topic.subscriptions):
                yield subscription

    def spin_once(self, max_rounds=100000):
        """
        Run ready callbacks until none is left (time does not move).

        Returns
        -------
        int
            Number of callbacks run.

        """
        count = 0
        for _ in range(max_rounds):
            progressed = False
            for subscription in self._subscriptions():
                while subscription.queue:
                    message = subscription.queue.popleft()
                    subscription.callback(message)
                    count += 1
                    progressed = True
            while self._ready:
                callback, args = self._ready.popleft()
                callback(*args)
                count += 1
                progressed = True
            if not progressed:
                return count
        raise RuntimeError('callbacks keep scheduling each other: more than %d rounds '
                           'in one spin_once' % max_rounds)

    def _next_timer(self, limit_ns):
        due = [(t.next_call_ns, t.sequence, t) for t in self.timers
               if t.is_active() and t.next_call_ns <= limit_ns]
        return min(due, key=lambda item: item[:2])[2] if due else None

    def advance(self, dt):
        """
        Advance the simulated time by ``dt`` seconds, firing due timers in order.

        Raises
        ------
        ValueError
            If ``dt`` is negative or not finite.

        """
        dt = float(dt)
        if not dt >= 0.0 or dt == float('inf'):
            raise ValueError('graph.advance(dt) needs a finite dt >= 0 s, got %r' % dt)
        self.advance_to_ns(self.now_ns + int(round(dt * 1e9)))

    def advance_to_ns(self, target_ns, stop=None):
        """Advance to ``target_ns``; return early when ``stop()`` becomes true."""
        self.spin_once()
        if stop is not None and stop():
            return True
        while True:
            timer = self._next_timer(target_ns)
            if timer is None:
                break
            self.now_ns = max(self.now_ns, timer.next_call_ns)
            timer.fire()
            self.spin_once()
            if stop is not None and stop():
                return True
        self.now_ns = max(self.now_ns, target_ns)
        self.spin_once()
        return stop() if stop is not None else False

    def run_until(self, predicate, timeout=None):
        """
        Advance time until ``predicate()`` is true.

        Parameters
        ----------
        predicate : callable
            Checked after every callback batch.
        timeout : float or None
            Simulated-time budget [s] (None: ``graph.max_wait``).

        Raises
        ------
        WaitTimeout
            If the budget runs out first.

        """
        timeout = self.max_wait if timeout is None else float(timeout)
        if self.advance_to_ns(self.now_ns + int(round(timeout * 1e9)), stop=predicate):
            return
        raise WaitTimeout('condition not met within %.3f s of simulated time' % timeout)

    def spin_forever(self):
        """Stand-in for a blocking spin: run ``spin_budget`` seconds, then interrupt."""
        self.advance(self.spin_budget)
        raise self.spin_interrupt()

    # ----------------------------------------------------------- test helpers
    def topic(self, name):
        """Return the Topic ``name`` (absolute, e.g. '/cdpr/joint_states')."""
        if name not in self.topics:
            raise KeyError("no topic '%s'; topics: %s" % (name, ', '.join(sorted(self.topics))))
        return self.topics[name]

    def messages(self, name):
        """Return the messages published on topic ``name`` (oldest first)."""
        return self.topic(name).messages()

    def last(self, name):
        """Return the last message published on ``name``."""
        messages = self.messages(name)
        if not messages:
            raise LookupError("nothing published on '%s' yet" % name)
        return messages[-1]

    def test_node(self):
        """Return the harness's own node used by the helpers below."""
        if self._test_node is None or self._test_node.destroyed:
            from .node import Node
            self._test_node = Node('rosless_test')
        return self._test_node

    def publish_message(self, topic, message, qos=10):
        """Publish ``message`` on ``topic`` from the test node and spin."""
        node = self.test_node()
        publisher = node.test_publishers.get(topic)
        if publisher is None:
            publisher = node.create_publisher(type(message), topic, qos)
            node.test_publishers[topic] = publisher
        publisher.publish(message)
        self.spin_once()

    def call_service(self, name, request, timeout=None):
        """Call service ``name`` from the test node; return the response."""
        node = self.test_node()
        service = self.services.get(name)
        if service is None:
            raise LookupError("no service '%s'; services: %s"
                              % (name, ', '.join(sorted(self.services))))
        client = node.create_client(service.srv_type, name)
        try:
            future = client.call_async(request)
            self.run_until(future.done, timeout)
            return future.result()
        finally:
            node.destroy_client(client)

    def send_goal(self, name, goal, feedback_callback=None, timeout=None):
        """Send an action goal from the test node; return the client goal handle."""
        from .action import ActionClient
        server = self.action_servers.get(name)
        if server is None:
            raise LookupError("no action server '%s'; servers: %s"
                              % (name, ', '.join(sorted(self.action_servers))))
        client = ActionClient(self.test_node(), server.srv_type, name)
        future = client.send_goal_async(goal, feedback_callback=feedback_callback)
        self.run_until(future.done, timeout)
        return future.result()

    def shutdown(self):
        """Destroy every node (called when the harness is uninstalled)."""
        for node in list(self.nodes):
            node.destroy_node()


def _as_list(value):
    if value is None:
        return []
    if isinstance(value, (list, tuple)):
        return list(value)
    return [value]
