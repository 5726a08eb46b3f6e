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
Strict ROS-less test harness: start the node shells without ROS 2 installed.

Usage (the ``rosless`` fixture of tests/conftest.py does this)::

    import rosless

    with rosless.install(parameters={'/**': {'ros__parameters': {'rate': 1000.0}}}) as graph:
        import rclpy
        from sensor_msgs.msg import JointState
        rclpy.init()
        node = MyNode()                     # the real node class
        graph.advance(0.010)                # timers fire, callbacks run
        msg = graph.last('/cdpr/joint_states')

``install()`` puts fake ``rclpy``, ``tf2_ros`` and generated interface modules
(``sensor_msgs.msg``, ``cdpr_msgs.msg``, ``std_srvs.srv`` ...) into
``sys.modules`` and removes them on exit. It checks structure and types
(message fields as ``ROS_PYTHON_CHECK_FIELDS=1``, typed parameters, QoS
matching, topic types, names), not DDS timing or concurrency: see README.md.
"""

import contextlib
import sys

from cdpr_recording.ros_interfaces import InterfaceLibrary

from . import runtime
from .graph import Graph
from .graph import LogRecord
from .graph import QoSIncompatibility
from .graph import TopicTypeError
from .graph import WaitTimeout
from .messages import check_message
from .messages import FieldCheckError
from .messages import MessageFactory
from .modules import build_interface_packages
from .modules import build_rclpy
from .modules import build_tf2_ros
from .runtime import HarnessLimitation

__all__ = [
    'FieldCheckError', 'Graph', 'HarnessLimitation', 'LogRecord', 'QoSIncompatibility',
    'TopicTypeError', 'WaitTimeout', 'check_message', 'install',
]

_MISSING = object()
_CACHE = {}


def _modules_for(library, strict_numpy_scalars):
    """
    Return the (factory, fake modules) pair, built once per option set.

    Node modules imported during one test keep references to the classes they
    imported; reusing the same classes in later installs keeps topic types
    consistent across tests.
    """
    key = (id(library) if library is not None else None, bool(strict_numpy_scalars))
    if key not in _CACHE:
        factory = MessageFactory(library or InterfaceLibrary(ament_prefixes=()),
                                 strict_numpy_scalars=strict_numpy_scalars)
        modules = {}
        modules.update(build_rclpy())
        modules.update(build_tf2_ros())
        modules.update(build_interface_packages(factory))
        _CACHE[key] = (factory, modules, library)
    factory, modules, _ = _CACHE[key]
    return factory, modules


@contextlib.contextmanager
def install(parameters=None, *, init=False, start_time=1000.0, history_depth=1000,
            strict_numpy_scalars=True, library=None):
    """
    Install the fake ROS modules for the duration of a ``with`` block.

    Parameters
    ----------
    parameters : dict, path-like, list of those, or None
        Params-file documents or paths (``/**: ros__parameters: ...``) whose
        matching entries become parameter overrides of every node.
    init : bool
        Call ``rclpy.init()`` on entry (and ``try_shutdown`` on exit).
    start_time : float
        Simulated clock at start [s].
    history_depth : int
        Messages kept per topic for ``graph.messages()``.
    strict_numpy_scalars : bool
        Refuse numpy scalars in scalar fields (stricter than rclpy).
    library : cdpr_recording.ros_interfaces.InterfaceLibrary or None
        Definition source (default: bundled standard + cdpr_msgs source tree,
        ignoring AMENT_PREFIX_PATH so that runs are reproducible).

    Yields
    ------
    Graph
        The simulated graph.

    """
    factory, modules = _modules_for(library, strict_numpy_scalars)
    graph = Graph(factory, start_time=start_time, history_depth=history_depth,
                  parameters=parameters)
    saved = {name: sys.modules.get(name, _MISSING) for name in modules}
    runtime.activate(graph)
    sys.modules.update(modules)
    try:
        if init:
            modules['rclpy'].init()
        yield graph
    finally:
        try:
            graph.shutdown()
        finally:
            for name, module in saved.items():
                if module is _MISSING:
                    sys.modules.pop(name, None)
                else:
                    sys.modules[name] = module
            runtime.deactivate(graph)
