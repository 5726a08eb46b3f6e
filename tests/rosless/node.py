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
``rclpy.node.Node`` of the harness and the handles it creates.

Names resolve like rcl: relative names get the node namespace, ``~/x`` the
node's fully qualified name, remaps from ``--ros-args -r from:=to`` apply;
invalid names raise ``InvalidTopicNameException``/``InvalidNodeNameException``.
"""

import collections
import math
import re

from . import parameters as params
from . import qos as qos_module
from . import runtime
from .clock import Clock
from .clock import ClockType
from .clock import Duration
from .clock import ROSClock
from .clock import S_TO_NS
from .graph import type_name_of
from .messages import check_message
from .messages import FieldCheckError
from .task import Future

_NODE_NAME = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
_TOKEN = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')


class InvalidNodeNameException(ValueError):
    """Node name breaks the rcl rules."""


class InvalidNamespaceException(ValueError):
    """Namespace breaks the rcl rules."""


class InvalidTopicNameException(ValueError):
    """Topic or service name breaks the rcl rules."""


class NotInitializedException(RuntimeError):
    """rclpy.init() was not called (or rclpy was shut down)."""


class CallbackGroup:
    """Base callback group (structure only: the harness runs one thread)."""

    def __init__(self):
        self.entities = []

    def add_entity(self, entity):
        """Remember an entity of this group."""
        self.entities.append(entity)


class MutuallyExclusiveCallbackGroup(CallbackGroup):
    """Callbacks of the group never run concurrently."""


class ReentrantCallbackGroup(CallbackGroup):
    """Callbacks of the group may run concurrently (not in the harness)."""


class SubscriptionEventCallbacks:
    """Event callbacks of a subscription (``incompatible_qos`` is honoured)."""

    def __init__(self, *, deadline=None, incompatible_qos=None, liveliness=None,
                 message_lost=None, incompatible_type=None, matched=None,
                 use_default_callbacks=True):
        self.deadline = deadline
        self.incompatible_qos = incompatible_qos
        self.liveliness = liveliness
        self.message_lost = message_lost
        self.incompatible_type = incompatible_type
        self.matched = matched
        self.use_default_callbacks = use_default_callbacks


class PublisherEventCallbacks:
    """Event callbacks of a publisher (``incompatible_qos`` is honoured)."""

    def __init__(self, *, deadline=None, incompatible_qos=None, liveliness=None,
                 incompatible_type=None, matched=None, use_default_callbacks=True):
        self.deadline = deadline
        self.incompatible_qos = incompatible_qos
        self.liveliness = liveliness
        self.incompatible_type = incompatible_type
        self.matched = matched
        self.use_default_callbacks = use_default_callbacks


def validate_node_name(name):
    """Raise InvalidNodeNameException unless ``name`` is a valid node name."""
    if not isinstance(name, str) or not _NODE_NAME.match(name):
        raise InvalidNodeNameException(
            'node name %r must be non-empty, alphanumeric or _, not start with a digit'
            % (name,))


def validate_namespace(namespace):
    """Raise InvalidNamespaceException unless ``namespace`` is absolute and valid."""
    if namespace == '/':
        return
    tokens = namespace.split('/')
    if not namespace.startswith('/') or namespace.endswith('/') or not all(
            _TOKEN.match(t) for t in tokens[1:]):
        raise InvalidNamespaceException('namespace %r is invalid' % (namespace,))


def resolve_name(name, namespace, node_name, remaps=None, kind='topic'):
    """
    Expand a topic/service name to its absolute form (rcl rules).

    Raises
    ------
    InvalidTopicNameException
        For empty names, '//' , trailing '/', bad characters or tokens starting
        with a digit.

    """
    if not isinstance(name, str) or not name:
        raise InvalidTopicNameException('%s name must be a non-empty string, got %r'
                                        % (kind, name))
    if name.startswith('~'):
        if name not in ('~',) and not name.startswith('~/'):
            raise InvalidTopicNameException("%s name %r: '~' must be followed by '/'"
                                            % (kind, name))
        base = namespace.rstrip('/') + '/' + node_name
        full = base + name[1:]
    elif name.startswith('/'):
        full = name
    else:
        full = namespace.rstrip('/') + '/' + name
    tokens = full.split('/')[1:]
    if full.endswith('/') or '//' in full or not all(_TOKEN.match(t) for t in tokens):
        raise InvalidTopicNameException(
            '%s name %r (resolved %r) is invalid: tokens must be alphanumeric or _, '
            "not start with a digit, no '//' and no trailing '/'" % (kind, name, full))
    if remaps:
        for source, target in remaps.items():
            if source.startswith('__'):
                continue
            if resolve_name(source, namespace, node_name) == full:
                return resolve_name(target, namespace, node_name)
    return full


class Logger:
    """``rclpy.impl.rcutils_logger.RcutilsLogger`` writing into ``graph.log``."""

    def __init__(self, name):
        self.name = name
        self._once = set()
        self._throttle = {}
        self._skipped = set()

    def get_child(self, name):
        """Return a child logger ``parent.name``."""
        return Logger('%s.%s' % (self.name, name) if self.name else name)

    def _log(self, level, message, once=False, throttle_duration_sec=None,
             skip_first=False, throttle_time_source_type=None):
        key = (level, str(message)) if once else None
        if once:
            if key in self._once:
                return False
            self._once.add(key)
        graph = runtime.graph()
        call_site = (level, id(message) if not isinstance(message, str) else message)
        if skip_first and call_site not in self._skipped:
            self._skipped.add(call_site)
            return False
        if throttle_duration_sec is not None:
            last = self._throttle.get(call_site)
            if last is not None and graph.now_ns - last < throttle_duration_sec * S_TO_NS:
                return False
            self._throttle[call_site] = graph.now_ns
        graph.record_log(level, self.name, message)
        return True

    def debug(self, message, **kwargs):
        """Log at DEBUG."""
        return self._log('DEBUG', message, **kwargs)

    def info(self, message, **kwargs):
        """Log at INFO."""
        return self._log('INFO', message, **kwargs)

    def warning(self, message, **kwargs):
        """Log at WARN."""
        return self._log('WARN', message, **kwargs)

    warn = warning

    def error(self, message, **kwargs):
        """Log at ERROR."""
        return self._log('ERROR', message, **kwargs)

    def fatal(self, message, **kwargs):
        """Log at FATAL."""
        return self._log('FATAL', message, **kwargs)

    def set_level(self, level):
        """Accept a level (all records are kept regardless)."""
        self.level = level


class _Endpoint:
    """Common part of publishers and subscriptions."""

    def __init__(self, node, msg_type, topic, qos_profile, event_callbacks):
        if not hasattr(msg_type, '_spec') or hasattr(msg_type, '_kind'):
            raise TypeError('%r is not a generated message class' % (msg_type,))
        self.node = node
        self.node_name = node.get_fully_qualified_name()
        self.msg_type = msg_type
        self.topic_name = node.resolve_topic_name(topic)
        self.qos_profile = qos_module.as_profile(qos_profile)
        self.event_callbacks = event_callbacks
        self.sequence = runtime.graph().next_sequence()

    @property
    def topic(self):
        """Return the resolved topic name."""
        return self.topic_name


class Publisher(_Endpoint):
    """``rclpy.publisher.Publisher``: publish checks type and every field."""

    def __init__(self, node, msg_type, topic, qos_profile, event_callbacks=None):
        super().__init__(node, msg_type, topic, qos_profile, event_callbacks)
        self.incompatible_subscriptions = set()
        depth = self.qos_profile.depth if self.qos_profile.depth > 0 else None
        self.latched = collections.deque(maxlen=depth)
        self.published = 0
        self.destroyed = False
        runtime.graph().add_publisher(self)

    def publish(self, msg):
        """
        Publish ``msg`` (an instance of this publisher's type).

        Raises
        ------
        TypeError
            If ``msg`` is of another type (rclpy's message).
        FieldCheckError
            If a field holds a value of the wrong type (checked again here).

        """
        if self.destroyed:
            raise RuntimeError('publisher on %s was destroyed' % self.topic_name)
        if not isinstance(msg, self.msg_type):
            raise TypeError('Expected %s, got %s' % (
                type_name_of(self.msg_type), type(msg).__module__ + '.' + type(msg).__name__))
        check_message(msg)
        if self.qos_profile.durability == qos_module.DurabilityPolicy.TRANSIENT_LOCAL:
            self.latched.append(msg.copy())
        self.published += 1
        runtime.graph().publish(self, msg)

    def get_subscription_count(self):
        """Return the number of subscriptions on the topic (matched or not)."""
        return len(runtime.graph().topics[self.topic_name].subscriptions)

    def destroy(self):
        """Unregister the publisher."""
        self.destroyed = True
        runtime.graph().remove_endpoint(self)


class Subscription(_Endpoint):
    """``rclpy.subscription.Subscription``; a bounded queue per QoS history depth."""

    def __init__(self, node, msg_type, topic, callback, qos_profile, event_callbacks=None,
                 raw=False):
        if not callable(callback):
            raise TypeError('subscription callback must be callable')
        if raw:
            raise runtime.HarnessLimitation('raw (serialized) subscriptions are not modelled')
        super().__init__(node, msg_type, topic, qos_profile, event_callbacks)
        self.callback = callback
        keep_all = self.qos_profile.history == qos_module.HistoryPolicy.KEEP_ALL
        depth = self.qos_profile.depth if self.qos_profile.depth > 0 else 10
        self.queue = collections.deque(maxlen=None if keep_all else depth)
        self.incompatible_publishers = set()
        self.dropped = 0
        self.received = 0
        runtime.graph().add_subscription(self)

    def enqueue(self, message):
        """Queue a delivered copy (oldest dropped when the history depth is full)."""
        if self.queue.maxlen is not None and len(self.queue) == self.queue.maxlen:
            self.dropped += 1
        self.queue.append(message)
        self.received += 1

    def destroy(self):
        """Unregister the subscription."""
        self.queue.clear()
        runtime.graph().remove_endpoint(self)


class Timer:
    """``rclpy.timer.Timer`` firing at simulated due times."""

    def __init__(self, callback, period_sec, clock, autostart=True):
        if isinstance(period_sec, bool) or not isinstance(period_sec, (int, float)):
            raise TypeError('timer period must be a number [s], got %r' % (period_sec,))
        if not math.isfinite(period_sec) or period_sec <= 0.0:
            raise ValueError('timer period must be finite and > 0 s, got %r' % (period_sec,))
        graph = runtime.graph()
        self.callback = callback
        self.timer_period_ns = int(round(period_sec * S_TO_NS))
        self.clock = clock
        self.sequence = graph.next_sequence()
        self._canceled = not autostart
        self._destroyed = False
        self.next_call_ns = graph.now_ns + self.timer_period_ns
        self.calls = 0
        graph.timers.append(self)

    def is_active(self):
        """Whether the timer will fire."""
        return not self._canceled and not self._destroyed

    def is_canceled(self):
        """Whether the timer was canceled."""
        return self._canceled

    def is_ready(self):
        """Whether the timer is due."""
        return self.is_active() and runtime.graph().now_ns >= self.next_call_ns

    def cancel(self):
        """Stop firing."""
        self._canceled = True

    def reset(self):
        """Restart the period from now."""
        self._canceled = False
        self.next_call_ns = runtime.graph().now_ns + self.timer_period_ns

    def time_until_next_call(self):
        """Return [ns] until the next call (None if canceled)."""
        if not self.is_active():
            return None
        return self.next_call_ns - runtime.graph().now_ns

    def time_since_last_call(self):
        """Return [ns] since the last call (or since creation)."""
        return runtime.graph().now_ns - (self.next_call_ns - self.timer_period_ns)

    def fire(self):
        """Run the callback once and schedule the next period (called by the graph)."""
        self.next_call_ns += self.timer_period_ns
        self.calls += 1
        self.callback()

    def destroy(self):
        """Remove the timer."""
        self._destroyed = True
        graph = runtime.graph()
        if self in graph.timers:
            graph.timers.remove(self)


class Rate:
    """``node.create_rate``: its ``sleep`` would block the only thread."""

    def __init__(self, frequency):
        self.frequency = frequency

    def sleep(self):
        """Refuse, with the reason."""
        raise runtime.HarnessLimitation(
            'Rate.sleep() blocks a thread; in the ROS-less harness (one thread driven by '
            'graph.advance) use a timer callback instead')

    def destroy(self):
        """Nothing to release."""


class GuardCondition:
    """``node.create_guard_condition``: trigger() runs the callback at the next spin."""

    def __init__(self, callback):
        self.callback = callback

    def trigger(self):
        """Schedule the callback."""
        runtime.graph().schedule(self.callback)

    def destroy(self):
        """Nothing to release."""


class Service:
    """``rclpy.service.Service``: callback(request, response) -> response."""

    def __init__(self, node, srv_type, name, callback, qos_profile):
        if getattr(srv_type, '_kind', None) != 'srv':
            raise TypeError('%r is not a generated service class' % (srv_type,))
        self.node = node
        self.node_name = node.get_fully_qualified_name()
        self.srv_type = srv_type
        self.name = node.resolve_service_name(name)
        self.callback = callback
        self.qos_profile = qos_module.as_profile(qos_profile)
        self.calls = 0
        runtime.graph().register_named(runtime.graph().services, 'service', self)

    @property
    def service_name(self):
        """Return the resolved service name."""
        return self.name

    def handle(self, request, future):
        """Run the callback on a copy of the request; complete the client's future."""
        self.calls += 1
        response = self.callback(request.copy(), self.srv_type.Response())
        if not isinstance(response, self.srv_type.Response):
            raise TypeError('service %s callback must return %s, returned %s' % (
                self.name, type_name_of(self.srv_type) + '_Response',
                type(response).__name__))
        check_message(response)
        future.set_result(response.copy())

    def destroy(self):
        """Unregister the service."""
        graph = runtime.graph()
        if graph.services.get(self.name) is self:
            del graph.services[self.name]


class Client:
    """``rclpy.client.Client``; requests are served at the next spin."""

    def __init__(self, node, srv_type, name, qos_profile):
        if getattr(srv_type, '_kind', None) != 'srv':
            raise TypeError('%r is not a generated service class' % (srv_type,))
        self.node = node
        self.srv_type = srv_type
        self.name = node.resolve_service_name(name)
        self.qos_profile = qos_module.as_profile(qos_profile)

    @property
    def srv_name(self):
        """Return the resolved service name."""
        return self.name

    def _service(self):
        service = runtime.graph().services.get(self.name)
        if service is not None and service.srv_type is not self.srv_type:
            raise FieldCheckError('service %s has type %s, the client %s' % (
                self.name, type_name_of(service.srv_type), type_name_of(self.srv_type)))
        return service

    def service_is_ready(self):
        """Whether a server of this name exists."""
        return self._service() is not None

    def wait_for_service(self, timeout_sec=None):
        """Return whether the service exists (never blocks)."""
        return self.service_is_ready()

    def call_async(self, request):
        """Send ``request``; return a Future completed at the next spin."""
        if not isinstance(request, self.srv_type.Request):
            raise TypeError('Request must be of type %s, got %s' % (
                type_name_of(self.srv_type) + '_Request', type(request).__name__))
        check_message(request)
        future = Future()
        runtime.graph().schedule(self.serve, request.copy(), future)
        return future

    def serve(self, request, future):
        """Hand ``request`` to the service, or park it until one appears."""
        service = self._service()
        if service is None:
            runtime.graph().unserved.setdefault(self.name, []).append((self, request, future))
            return
        service.handle(request, future)

    def call(self, request, timeout_sec=None):
        """Call synchronously by driving the graph (needs an existing service)."""
        if not self.service_is_ready():
            raise runtime.HarnessLimitation(
                'Client.call on %s would block forever: no such service' % self.name)
        future = self.call_async(request)
        runtime.graph().run_until(future.done, timeout_sec)
        return future.result()

    def destroy(self):
        """Nothing to release."""


class Node:
    """
    ``rclpy.node.Node`` of the harness.

    Parameters follow rclpy (``namespace``, ``parameter_overrides``,
    ``allow_undeclared_parameters``,
    ``automatically_declare_parameters_from_overrides``, ``cli_args``). The
    overrides a node sees: params documents given to the graph, then
    ``--params-file`` and ``-p`` of ``rclpy.init(args=...)`` and ``cli_args``,
    then ``parameter_overrides``.
    """

    def __init__(self, node_name, *, context=None, cli_args=None, namespace=None,
                 use_global_arguments=True, enable_rosout=True, start_parameter_services=True,
                 parameter_overrides=None, allow_undeclared_parameters=False,
                 automatically_declare_parameters_from_overrides=False,
                 enable_logger_service=False):
        graph = runtime.graph()
        if not graph.initialized:
            raise NotInitializedException('rclpy.init() has not been called')
        ros_args = params.parse_ros_args(
            (list(graph.global_args) if use_global_arguments else []) + list(cli_args or []))
        node_name = ros_args['remaps'].get('__node', ros_args['remaps'].get('__name', node_name))
        validate_node_name(node_name)
        namespace = ros_args['remaps'].get('__ns', namespace) or '/'
        if not namespace.startswith('/'):
            namespace = '/' + namespace
        validate_namespace(namespace)
        self._name = node_name
        self._namespace = namespace
        self._remaps = ros_args['remaps']
        self.destroyed = False
        self.publishers = []
        self.subscriptions = []
        self.timers = []
        self.services = []
        self.clients = []
        self.action_servers = []
        self.action_clients = []
        self.test_publishers = {}
        self._logger = Logger(node_name if namespace == '/' else
                              namespace.strip('/').replace('/', '.') + '.' + node_name)
        self._clock = ROSClock()
        self._parameters = {}
        self._descriptors = {}
        self._on_set_callbacks = []
        self._pre_set_callbacks = []
        self._post_set_callbacks = []
        self._allow_undeclared = allow_undeclared_parameters
        fqn = self.get_fully_qualified_name()
        if any(n.get_fully_qualified_name() == fqn for n in graph.nodes):
            graph.record_log('WARN', 'rosless', 'two nodes named %s in the graph' % fqn)
        overrides = {}
        for document in graph.params_documents:
            overrides.update(params.overrides_from_params(document, fqn))
        for path in ros_args['params_files']:
            overrides.update(params.overrides_from_params(params.load_params_file(path), fqn))
        overrides.update(ros_args['params'])
        for parameter in parameter_overrides or []:
            overrides[parameter.name] = parameter.value
        self._overrides = overrides
        graph.nodes.append(self)
        if automatically_declare_parameters_from_overrides:
            for name, value in overrides.items():
                self.declare_parameter(name, value)

    # ----------------------------------------------------------------- names
    def get_name(self):
        """Node name."""
        return self._name

    def get_namespace(self):
        """Node namespace."""
        return self._namespace

    def get_fully_qualified_name(self):
        """``/namespace/name``."""
        return self._namespace.rstrip('/') + '/' + self._name

    def resolve_topic_name(self, topic, *, only_expand=False):
        """Expand and remap a topic name."""
        return resolve_name(topic, self._namespace, self._name,
                            None if only_expand else self._remaps)

    def resolve_service_name(self, service, *, only_expand=False):
        """Expand and remap a service name."""
        return resolve_name(service, self._namespace, self._name,
                            None if only_expand else self._remaps, kind='service')

    def get_logger(self):
        """Logger of the node (records into ``graph.log``)."""
        return self._logger

    def get_clock(self):
        """ROS clock (the graph's simulated time)."""
        return self._clock

    @property
    def context(self):
        """Return the (single) context: the graph."""
        return runtime.graph()

    @property
    def executor(self):
        """Executor the node was added to, if any."""
        return getattr(self, '_executor', None)

    @executor.setter
    def executor(self, executor):
        self._executor = executor

    # ------------------------------------------------------------ parameters
    def declare_parameter(self, name, value=None, descriptor=None, ignore_override=False):
        """
        Declare a parameter; its type is fixed by ``value`` (or a Parameter.Type).

        Raises
        ------
        ParameterAlreadyDeclaredException, InvalidParameterTypeException,
        InvalidParameterValueException, NoParameterOverrideProvidedException
            As rclpy does.

        """
        return self.declare_parameters('', [(name, value, descriptor)], ignore_override)[0]

    def declare_parameters(self, namespace, parameters, ignore_override=False):
        """Declare several parameters ``[(name, value, descriptor), ...]``."""
        descriptor_cls = runtime.message_class('rcl_interfaces/msg/ParameterDescriptor')
        declared = []
        for entry in parameters:
            entry = tuple(entry) + (None,) * (3 - len(entry))
            name, value, descriptor = entry[:3]
            name = '%s.%s' % (namespace, name) if namespace else name
            if not isinstance(name, str) or not name:
                raise params.InvalidParameterException(name)
            if name in self._parameters:
                raise params.ParameterAlreadyDeclaredException([name])
            descriptor = descriptor_cls() if descriptor is None else descriptor.copy()
            if not isinstance(descriptor, descriptor_cls):
                raise TypeError('descriptor must be rcl_interfaces/ParameterDescriptor')
            descriptor.name = name
            if isinstance(value, params.ParameterType):
                descriptor.type = int(value)
                value = None
            elif value is None:
                descriptor.dynamic_typing = True
            else:
                descriptor.type = int(params.ParameterType.from_parameter_value(value))
            if not ignore_override and name in self._overrides:
                value = self._overrides[name]
            parameter = params.Parameter(name, value=value)
            ok, reason = params.check_against_descriptor(parameter, descriptor, False)
            if ok:
                ok, reason = self._run_set_callbacks([parameter])
            if not ok:
                if reason.startswith('Wrong parameter type'):
                    raise params.InvalidParameterTypeException(
                        parameter, params.ParameterType(descriptor.type).name)
                raise params.InvalidParameterValueException(name, value, reason)
            self._parameters[name] = parameter
            self._descriptors[name] = descriptor
            self._run_post_callbacks([parameter])
            declared.append(parameter)
        return declared

    def _run_set_callbacks(self, parameter_list):
        for callback in self._on_set_callbacks:
            result = callback(list(parameter_list))
            result_cls = runtime.message_class('rcl_interfaces/msg/SetParametersResult')
            if not isinstance(result, result_cls):
                raise TypeError('on-set parameters callback must return '
                                'rcl_interfaces/SetParametersResult, returned %r' % (result,))
            if not result.successful:
                return False, result.reason
        return True, ''

    def _run_post_callbacks(self, parameter_list):
        for callback in self._post_set_callbacks:
            callback(list(parameter_list))

    def undeclare_parameter(self, name):
        """Remove a declared parameter (refused for read-only ones)."""
        if name not in self._parameters:
            raise params.ParameterNotDeclaredException([name])
        if self._descriptors[name].read_only:
            raise params.ParameterImmutableException(name)
        del self._parameters[name]
        del self._descriptors[name]

    def has_parameter(self, name):
        """Whether ``name`` is declared."""
        return name in self._parameters

    def get_parameter(self, name):
        """
        Return the declared Parameter ``name``.

        Raises
        ------
        ParameterNotDeclaredException, ParameterUninitializedException

        """
        if name not in self._parameters:
            if self._allow_undeclared:
                return params.Parameter(name, params.ParameterType.NOT_SET, None)
            raise params.ParameterNotDeclaredException([name])
        parameter = self._parameters[name]
        descriptor = self._descriptors[name]
        if parameter.type_ == params.ParameterType.NOT_SET and not descriptor.dynamic_typing:
            raise params.ParameterUninitializedException(name)
        return parameter

    def get_parameter_or(self, name, alternative_value=None):
        """Return the parameter, or ``alternative_value`` if undeclared."""
        if name not in self._parameters:
            return alternative_value
        return self._parameters[name]

    def get_parameters(self, names):
        """Return a list of Parameters."""
        return [self.get_parameter(name) for name in names]

    def get_parameters_by_prefix(self, prefix):
        """Return ``{suffix: Parameter}`` for names ``prefix.suffix``."""
        prefix = prefix + '.' if prefix else ''
        return {name[len(prefix):]: p for name, p in self._parameters.items()
                if name.startswith(prefix)}

    def describe_parameter(self, name):
        """Return the ParameterDescriptor of ``name``."""
        if name not in self._descriptors:
            raise params.ParameterNotDeclaredException([name])
        return self._descriptors[name]

    def describe_parameters(self, names):
        """Return the descriptors of ``names``."""
        return [self.describe_parameter(name) for name in names]

    def set_parameters(self, parameter_list):
        """
        Set parameters one by one; return a SetParametersResult per parameter.

        Raises
        ------
        ParameterNotDeclaredException
            For an undeclared name (unless undeclared parameters are allowed).

        """
        return [self._set_one([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list):
        """Set all parameters or none; return one SetParametersResult."""
        return self._set_one(list(parameter_list))

    def _set_one(self, parameter_list):
        result_cls = runtime.message_class('rcl_interfaces/msg/SetParametersResult')
        descriptor_cls = runtime.message_class('rcl_interfaces/msg/ParameterDescriptor')
        for callback in self._pre_set_callbacks:
            parameter_list = callback(list(parameter_list))
        for parameter in parameter_list:
            if not isinstance(parameter, params.Parameter):
                raise TypeError('set_parameters takes Parameter objects, got %r' % (parameter,))
            if parameter.name not in self._parameters and not self._allow_undeclared:
                raise params.ParameterNotDeclaredException([parameter.name])
            descriptor = self._descriptors.get(parameter.name) or descriptor_cls(
                name=parameter.name, dynamic_typing=True)
            ok, reason = params.check_against_descriptor(parameter, descriptor, True)
            if not ok:
                return result_cls(successful=False, reason=reason)
        ok, reason = self._run_set_callbacks(parameter_list)
        if not ok:
            return result_cls(successful=False, reason=reason)
        for parameter in parameter_list:
            if parameter.name not in self._descriptors:
                self._descriptors[parameter.name] = descriptor_cls(
                    name=parameter.name, dynamic_typing=True, type=int(parameter.type_))
            self._parameters[parameter.name] = parameter
        self._run_post_callbacks(parameter_list)
        return result_cls(successful=True)

    def add_on_set_parameters_callback(self, callback):
        """Register ``callback(parameters) -> SetParametersResult`` (runs first)."""
        self._on_set_callbacks.insert(0, callback)
        return callback

    def remove_on_set_parameters_callback(self, callback):
        """Unregister an on-set callback."""
        self._on_set_callbacks.remove(callback)

    def add_pre_set_parameters_callback(self, callback):
        """Register ``callback(parameters) -> parameters``."""
        self._pre_set_callbacks.append(callback)
        return callback

    def add_post_set_parameters_callback(self, callback):
        """Register ``callback(parameters) -> None``."""
        self._post_set_callbacks.append(callback)
        return callback

    # ------------------------------------------------------------- entities
    def _alive(self):
        if self.destroyed:
            raise RuntimeError('node %s was destroyed' % self.get_fully_qualified_name())

    def create_publisher(self, msg_type, topic, qos_profile, *, callback_group=None,
                         event_callbacks=None, qos_overriding_options=None,
                         publisher_class=None):
        """Create a Publisher (``qos_profile``: QoSProfile or int depth)."""
        self._alive()
        publisher = Publisher(self, msg_type, topic, qos_profile, event_callbacks)
        self.publishers.append(publisher)
        return publisher

    def create_subscription(self, msg_type, topic, callback, qos_profile, *,
                            callback_group=None, event_callbacks=None,
                            qos_overriding_options=None, raw=False):
        """Create a Subscription (``qos_profile``: QoSProfile or int depth)."""
        self._alive()
        subscription = Subscription(self, msg_type, topic, callback, qos_profile,
                                    event_callbacks, raw)
        self.subscriptions.append(subscription)
        return subscription

    def create_timer(self, timer_period_sec, callback, callback_group=None, clock=None,
                     autostart=True):
        """Create a Timer firing every ``timer_period_sec`` seconds of simulated time."""
        self._alive()
        timer = Timer(callback, timer_period_sec, clock or self._clock, autostart)
        self.timers.append(timer)
        return timer

    def create_wall_timer(self, timer_period_sec, callback, callback_group=None,
                          autostart=True):
        """Create a steady-clock Timer (same simulated time)."""
        return self.create_timer(timer_period_sec, callback, callback_group,
                                 Clock(clock_type=ClockType.STEADY_TIME), autostart)

    def create_rate(self, frequency, clock=None):
        """Create a Rate (its sleep is refused, see Rate)."""
        return Rate(frequency)

    def create_guard_condition(self, callback, callback_group=None):
        """Create a GuardCondition."""
        return GuardCondition(callback)

    def create_service(self, srv_type, srv_name, callback, *,
                       qos_profile=qos_module.qos_profile_services_default,
                       callback_group=None):
        """Create a Service."""
        self._alive()
        service = Service(self, srv_type, srv_name, callback, qos_profile)
        self.services.append(service)
        return service

    def create_client(self, srv_type, srv_name, *,
                      qos_profile=qos_module.qos_profile_services_default,
                      callback_group=None):
        """Create a Client."""
        self._alive()
        client = Client(self, srv_type, srv_name, qos_profile)
        self.clients.append(client)
        return client

    def destroy_publisher(self, publisher):
        """Destroy a publisher of this node."""
        publisher.destroy()
        if publisher in self.publishers:
            self.publishers.remove(publisher)
        return True

    def destroy_subscription(self, subscription):
        """Destroy a subscription of this node."""
        subscription.destroy()
        if subscription in self.subscriptions:
            self.subscriptions.remove(subscription)
        return True

    def destroy_timer(self, timer):
        """Destroy a timer of this node."""
        timer.destroy()
        if timer in self.timers:
            self.timers.remove(timer)
        return True

    def destroy_service(self, service):
        """Destroy a service of this node."""
        service.destroy()
        if service in self.services:
            self.services.remove(service)
        return True

    def destroy_client(self, client):
        """Destroy a client of this node."""
        client.destroy()
        if client in self.clients:
            self.clients.remove(client)
        return True

    def destroy_rate(self, rate):
        """Destroy a rate."""
        return True

    def count_publishers(self, topic_name):
        """Return the number of publishers on a topic."""
        topic = runtime.graph().topics.get(self.resolve_topic_name(topic_name))
        return len(topic.publishers) if topic else 0

    def count_subscribers(self, topic_name):
        """Return the number of subscriptions on a topic."""
        topic = runtime.graph().topics.get(self.resolve_topic_name(topic_name))
        return len(topic.subscriptions) if topic else 0

    def get_topic_names_and_types(self, no_demangle=False):
        """Return ``[(topic, [type])]`` of the graph."""
        return sorted((name, [t.type_name]) for name, t in runtime.graph().topics.items())

    def get_service_names_and_types(self):
        """Return ``[(service, [type])]`` of the graph."""
        return sorted((name, [type_name_of(s.srv_type)])
                      for name, s in runtime.graph().services.items())

    def get_node_names(self):
        """Names of the nodes of the graph."""
        return [n.get_name() for n in runtime.graph().nodes]

    def destroy_node(self):
        """Destroy every handle and remove the node from the graph."""
        if self.destroyed:
            return
        for entity in (self.publishers + self.subscriptions + self.timers + self.services
                       + self.clients + self.action_servers + self.action_clients):
            entity.destroy()
        self.destroyed = True
        graph = runtime.graph()
        if self in graph.nodes:
            graph.nodes.remove(self)


def duration_from_seconds(seconds):
    """Return a Duration of ``seconds``."""
    return Duration(seconds=seconds)
