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
Build the fake module tree that :func:`rosless.install` puts in ``sys.modules``.

Modules: ``rclpy`` and the submodules the nodes use (node, qos, parameter,
exceptions, executors, action, callback_groups, time, duration, clock,
clock_type, task, logging, event_handler, qos_event, utilities, publisher,
subscription, timer, signals), ``tf2_ros``, and one lazy module per interface
package (``sensor_msgs.msg``, ``std_srvs.srv``, ``cdpr_msgs.action`` ...), whose
classes are generated on first access from the definition files.
"""

import enum
import types

from . import action as action_module
from . import clock as clock_module
from . import lifecycle as lifecycle_module
from . import node as node_module
from . import parameters as params
from . import qos as qos_module
from . import runtime
from . import task as task_module
from .graph import WaitTimeout


class ExternalShutdownException(Exception):
    """Raised by executors when the context is shut down from outside."""


class ROSInterruptException(Exception):
    """rclpy's interrupt exception."""


class LoggingSeverity(enum.IntEnum):
    """rcutils log levels."""

    UNSET = 0
    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


class SignalHandlerOptions(enum.Enum):
    """Signal handler options of rclpy.init."""

    NO = 0
    SIGINT = 1
    SIGTERM = 2
    ALL = 3


class _InterfaceModule(types.ModuleType):
    """A ``pkg.msg``/``pkg.srv``/``pkg.action`` module generating classes on access."""

    def __init__(self, name, package, kind, factory):
        super().__init__(name, 'Generated %s interfaces of %s (ROS-less harness).'
                         % (kind, package))
        self._package = package
        self._kind = kind
        self._factory = factory

    def __getattr__(self, name):
        if name.startswith('__'):
            raise AttributeError(name)
        full_name = '%s/%s/%s' % (self._package, self._kind, name)
        try:
            self._factory.library.find_file(full_name)
        except LookupError:
            raise AttributeError("module '%s' has no interface %r (no file %s)"
                                 % (self.__name__, name, full_name)) from None
        builder = {'msg': self._factory.message_class, 'srv': self._factory.service_class,
                   'action': self._factory.action_class}[self._kind]
        cls = builder(full_name)
        setattr(self, name, cls)
        return cls


def _module(name, doc, **members):
    module = types.ModuleType(name, doc)
    for key, value in members.items():
        setattr(module, key, value)
    return module


class Executor:
    """Executor of the harness: spins the whole graph (one thread, no real waiting)."""

    def __init__(self, *, context=None, num_threads=None):
        self._nodes = []

    def add_node(self, node):
        """Add a node (all nodes of the graph run anyway)."""
        if node not in self._nodes:
            self._nodes.append(node)
            node.executor = self
        return True

    def remove_node(self, node):
        """Remove a node."""
        if node in self._nodes:
            self._nodes.remove(node)

    def get_nodes(self):
        """Nodes added."""
        return list(self._nodes)

    def spin(self):
        """Run ``graph.spin_budget`` seconds, then raise ``graph.spin_interrupt``."""
        runtime.graph().spin_forever()

    def spin_once(self, timeout_sec=None):
        """Run ready callbacks; if none, advance to the next timer within the timeout."""
        _spin_once(timeout_sec)

    def spin_until_future_complete(self, future, timeout_sec=None):
        """Advance until ``future`` is done (returns at the timeout, like rclpy)."""
        _spin_until_future_complete(future, timeout_sec)

    def shutdown(self, timeout_sec=None):
        """Stop (nothing runs in the background)."""
        return True

    def wake(self):
        """Nothing to wake."""


class SingleThreadedExecutor(Executor):
    """``rclpy.executors.SingleThreadedExecutor``."""


class MultiThreadedExecutor(Executor):
    """``rclpy.executors.MultiThreadedExecutor`` (runs on the test's thread)."""


def _spin_once(timeout_sec=None):
    graph = runtime.graph()
    if graph.spin_once():
        return
    pending = [t.next_call_ns for t in graph.timers if t.is_active()]
    if not pending:
        return
    target = min(pending)
    if timeout_sec is not None:
        target = min(target, graph.now_ns + int(round(timeout_sec * 1e9)))
    graph.advance_to_ns(target, stop=lambda: True)
    timer = graph._next_timer(graph.now_ns)
    if timer is not None:
        timer.fire()
        graph.spin_once()


def _spin_until_future_complete(future, timeout_sec=None):
    graph = runtime.graph()
    try:
        graph.run_until(future.done, timeout_sec)
    except WaitTimeout:
        if timeout_sec is None:
            raise


def _check_node(node):
    if getattr(node, 'destroyed', False):
        raise RuntimeError('cannot spin a destroyed node')


def build_rclpy():
    """Return ``{module name: module}`` of the fake rclpy."""
    graph_of = runtime.graph

    def init(*, args=None, context=None, domain_id=None, signal_handler_options=None):
        graph = graph_of()
        if graph.initialized:
            raise RuntimeError('Context.init() must only be called once')
        graph.initialized = True
        graph.global_args = list(args or [])

    def shutdown(*, context=None, uninstall_handlers=None):
        graph = graph_of()
        if not graph.initialized:
            raise RuntimeError('failed to shutdown: rcl_shutdown already called on the '
                               'given context')
        graph.initialized = False
        graph.shutdown_count += 1

    def try_shutdown(*, context=None, uninstall_handlers=None):
        if graph_of().initialized:
            shutdown()

    def ok(*, context=None):
        return graph_of().initialized

    def spin(node, executor=None):
        _check_node(node)
        graph_of().spin_forever()

    def spin_once(node, *, executor=None, timeout_sec=None):
        _check_node(node)
        _spin_once(timeout_sec)

    def spin_until_future_complete(node, future, executor=None, timeout_sec=None):
        _check_node(node)
        _spin_until_future_complete(future, timeout_sec)

    def create_node(node_name, **kwargs):
        return node_module.Node(node_name, **kwargs)

    def remove_ros_args(args=None):
        result, skipping = [], False
        for token in list(args or []):
            if token == '--ros-args':
                skipping = True
            elif token == '--' and skipping:
                skipping = False
            elif not skipping:
                result.append(token)
        return result

    global_executor = SingleThreadedExecutor()

    exceptions = _module(
        'rclpy.exceptions', 'rclpy exceptions (harness).',
        ParameterException=params.ParameterException,
        ParameterNotDeclaredException=params.ParameterNotDeclaredException,
        ParameterAlreadyDeclaredException=params.ParameterAlreadyDeclaredException,
        InvalidParameterException=params.InvalidParameterException,
        InvalidParameterValueException=params.InvalidParameterValueException,
        InvalidParameterTypeException=params.InvalidParameterTypeException,
        ParameterImmutableException=params.ParameterImmutableException,
        ParameterUninitializedException=params.ParameterUninitializedException,
        NoParameterOverrideProvidedException=params.NoParameterOverrideProvidedException,
        InvalidTopicNameException=node_module.InvalidTopicNameException,
        InvalidServiceNameException=node_module.InvalidTopicNameException,
        InvalidNodeNameException=node_module.InvalidNodeNameException,
        InvalidNamespaceException=node_module.InvalidNamespaceException,
        NotInitializedException=node_module.NotInitializedException,
        ROSInterruptException=ROSInterruptException,
        InvalidHandle=RuntimeError)
    event_handler = _module(
        'rclpy.event_handler', 'QoS event callbacks (harness).',
        SubscriptionEventCallbacks=node_module.SubscriptionEventCallbacks,
        PublisherEventCallbacks=node_module.PublisherEventCallbacks)
    qos = _module('rclpy.qos', 'QoS (harness).', **{
        name: getattr(qos_module, name) for name in dir(qos_module)
        if not name.startswith('_') and name not in ('enum',)})
    logging = _module(
        'rclpy.logging', 'Logging (harness).', LoggingSeverity=LoggingSeverity,
        get_logger=node_module.Logger,
        set_logger_level=lambda name, level, detailed_error=False: None)
    action_server = _module(
        'rclpy.action.server', 'Action server (harness).',
        ActionServer=action_module.ActionServer, GoalResponse=action_module.GoalResponse,
        CancelResponse=action_module.CancelResponse,
        ServerGoalHandle=action_module.ServerGoalHandle)
    action_client = _module(
        'rclpy.action.client', 'Action client (harness).',
        ActionClient=action_module.ActionClient,
        ClientGoalHandle=action_module.ClientGoalHandle)
    action = _module(
        'rclpy.action', 'Actions (harness).', ActionServer=action_module.ActionServer,
        ActionClient=action_module.ActionClient, GoalResponse=action_module.GoalResponse,
        CancelResponse=action_module.CancelResponse, server=action_server,
        client=action_client)
    clock_type = _module('rclpy.clock_type', 'Clock types (harness).',
                         ClockType=clock_module.ClockType)
    modules = {
        'rclpy.exceptions': exceptions,
        'rclpy.event_handler': event_handler,
        'rclpy.qos_event': event_handler,
        'rclpy.qos': qos,
        'rclpy.logging': logging,
        'rclpy.action': action,
        'rclpy.action.server': action_server,
        'rclpy.action.client': action_client,
        'rclpy.clock_type': clock_type,
        'rclpy.node': _module('rclpy.node', 'Node (harness).', Node=node_module.Node),
        'rclpy.lifecycle': _module(
            'rclpy.lifecycle', 'Managed nodes (harness).',
            Node=lifecycle_module.LifecycleNode, LifecycleNode=lifecycle_module.LifecycleNode,
            LifecycleState=lifecycle_module.LifecycleState, State=lifecycle_module.LifecycleState,
            TransitionCallbackReturn=lifecycle_module.TransitionCallbackReturn,
            Publisher=lifecycle_module.LifecyclePublisher,
            LifecyclePublisher=lifecycle_module.LifecyclePublisher),
        'rclpy.parameter': _module(
            'rclpy.parameter', 'Parameters (harness).', Parameter=params.Parameter,
            parameter_value_to_python=_parameter_value_to_python),
        'rclpy.executors': _module(
            'rclpy.executors', 'Executors (harness).', Executor=Executor,
            SingleThreadedExecutor=SingleThreadedExecutor,
            MultiThreadedExecutor=MultiThreadedExecutor,
            ExternalShutdownException=ExternalShutdownException),
        'rclpy.callback_groups': _module(
            'rclpy.callback_groups', 'Callback groups (harness).',
            CallbackGroup=node_module.CallbackGroup,
            MutuallyExclusiveCallbackGroup=node_module.MutuallyExclusiveCallbackGroup,
            ReentrantCallbackGroup=node_module.ReentrantCallbackGroup),
        'rclpy.time': _module('rclpy.time', 'Time (harness).', Time=clock_module.Time),
        'rclpy.duration': _module('rclpy.duration', 'Duration (harness).',
                                  Duration=clock_module.Duration),
        'rclpy.clock': _module('rclpy.clock', 'Clocks (harness).', Clock=clock_module.Clock,
                               ROSClock=clock_module.ROSClock,
                               ClockType=clock_module.ClockType),
        'rclpy.task': _module('rclpy.task', 'Futures (harness).', Future=task_module.Future),
        'rclpy.publisher': _module('rclpy.publisher', 'Publisher (harness).',
                                   Publisher=node_module.Publisher),
        'rclpy.subscription': _module('rclpy.subscription', 'Subscription (harness).',
                                      Subscription=node_module.Subscription),
        'rclpy.timer': _module('rclpy.timer', 'Timer (harness).', Timer=node_module.Timer,
                               Rate=node_module.Rate),
        'rclpy.service': _module('rclpy.service', 'Service (harness).',
                                 Service=node_module.Service),
        'rclpy.client': _module('rclpy.client', 'Client (harness).',
                                Client=node_module.Client),
        'rclpy.signals': _module('rclpy.signals', 'Signals (harness).',
                                 SignalHandlerOptions=SignalHandlerOptions),
        'rclpy.utilities': _module('rclpy.utilities', 'Utilities (harness).',
                                   remove_ros_args=remove_ros_args, ok=ok,
                                   try_shutdown=try_shutdown),
    }
    rclpy = _module(
        'rclpy', 'ROS-less stand-in for rclpy (tests/rosless): structure and types, '
        'not DDS.', init=init, shutdown=shutdown, try_shutdown=try_shutdown, ok=ok,
        spin=spin, spin_once=spin_once, spin_until_future_complete=spin_until_future_complete,
        create_node=create_node, get_global_executor=lambda: global_executor,
        __path__=[])
    for name, module in modules.items():
        if name.count('.') == 1:
            setattr(rclpy, name.split('.')[1], module)
    modules['rclpy'] = rclpy
    return modules


def _parameter_value_to_python(parameter_value):
    kind = params.ParameterType(parameter_value.type)
    field = {
        params.ParameterType.BOOL: 'bool_value', params.ParameterType.INTEGER: 'integer_value',
        params.ParameterType.DOUBLE: 'double_value', params.ParameterType.STRING: 'string_value',
        params.ParameterType.BYTE_ARRAY: 'byte_array_value',
        params.ParameterType.BOOL_ARRAY: 'bool_array_value',
        params.ParameterType.INTEGER_ARRAY: 'integer_array_value',
        params.ParameterType.DOUBLE_ARRAY: 'double_array_value',
        params.ParameterType.STRING_ARRAY: 'string_array_value',
    }.get(kind)
    if field is None:
        return None
    return getattr(parameter_value, field)


class TransformBroadcaster:
    """``tf2_ros.TransformBroadcaster``: publishes tf2_msgs/TFMessage on /tf."""

    def __init__(self, node, qos=None):
        cls = runtime.message_class('tf2_msgs/msg/TFMessage')
        self._cls = cls
        self.publisher = node.create_publisher(cls, '/tf', qos if qos is not None else 100)

    def sendTransform(self, transform):  # noqa: N802 (tf2_ros's name)
        """Publish one TransformStamped or a list of them."""
        transforms = list(transform) if isinstance(transform, (list, tuple)) else [transform]
        self.publisher.publish(self._cls(transforms=transforms))


class StaticTransformBroadcaster:
    """``tf2_ros.StaticTransformBroadcaster``: latched /tf_static, transforms accumulate."""

    def __init__(self, node, qos=None):
        cls = runtime.message_class('tf2_msgs/msg/TFMessage')
        self._cls = cls
        self._net = {}
        profile = qos if qos is not None else qos_module.QoSProfile(
            depth=1, durability=qos_module.DurabilityPolicy.TRANSIENT_LOCAL)
        self.publisher = node.create_publisher(cls, '/tf_static', profile)

    def sendTransform(self, transform):  # noqa: N802 (tf2_ros's name)
        """Add/replace transforms by child frame and publish the whole set."""
        transforms = list(transform) if isinstance(transform, (list, tuple)) else [transform]
        for item in transforms:
            self._net[item.child_frame_id] = item
        self.publisher.publish(self._cls(transforms=list(self._net.values())))


def build_tf2_ros():
    """Return ``{module name: module}`` of the fake tf2_ros."""
    members = {'TransformBroadcaster': TransformBroadcaster,
               'StaticTransformBroadcaster': StaticTransformBroadcaster}
    tf2_ros = _module('tf2_ros', 'ROS-less tf2_ros (broadcasters only).', __path__=[],
                      **members)
    return {
        'tf2_ros': tf2_ros,
        'tf2_ros.transform_broadcaster': _module(
            'tf2_ros.transform_broadcaster', 'Broadcaster.',
            TransformBroadcaster=TransformBroadcaster),
        'tf2_ros.static_transform_broadcaster': _module(
            'tf2_ros.static_transform_broadcaster', 'Static broadcaster.',
            StaticTransformBroadcaster=StaticTransformBroadcaster),
    }


def build_interface_packages(factory):
    """Return ``{module name: module}`` for every interface package found."""
    kinds = {}
    for full_name in factory.library.available():
        package, kind, _ = full_name.split('/')
        kinds.setdefault(package, set()).add(kind)
    modules = {}
    for package, package_kinds in sorted(kinds.items()):
        top = _module(package, 'Interfaces of %s (ROS-less harness).' % package, __path__=[])
        modules[package] = top
        for kind in sorted(package_kinds):
            sub = _InterfaceModule('%s.%s' % (package, kind), package, kind, factory)
            setattr(top, kind, sub)
            modules[sub.__name__] = sub
    return modules
