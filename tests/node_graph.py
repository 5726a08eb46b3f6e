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
Helpers of the node tests: the shipped parameter files and node start-up.

The parameter files are the ones the launch file hands to the nodes: the
robot YAML of cdpr_kinematics, controller.yaml of cdpr_control, imu.yaml of
cdpr_hw_can and cdpr_bringup/config/nodes.yaml (with the launch file's
simulation override of the IMU topic); the test overrides only
what the single-threaded harness needs (``loop: timer`` instead of the
RealtimeLoop thread, no SCHED_FIFO).

:func:`start_stack` starts the nodes as ``cdpr.launch.py`` does: the
controller with its hardware's node in one "process", and the drive bridge's
life cycle driven from outside, by the transitions of the launch argument
``autostart`` (:func:`cdpr_bringup.lifecycle_start.start_transitions`,
requested through the node's ``change_state`` service, each one only after
the previous one succeeded), or later by :func:`lifecycle_set` as a user's
``ros2 lifecycle set``.
"""

import importlib
import pathlib

from cdpr_bringup import lifecycle_start

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
ROBOT_YAML = SRC / 'cdpr_kinematics' / 'cdpr_kinematics' / 'config' / 'robot.yaml'
CONTROLLER_YAML = SRC / 'cdpr_control' / 'cdpr_control' / 'config' / 'controller.yaml'
SIMULATION_YAML = SRC / 'cdpr_simulation' / 'cdpr_simulation' / 'config' / 'simulation.yaml'
CAN_YAML = SRC / 'cdpr_hw_can' / 'cdpr_hw_can' / 'config' / 'can.yaml'
IMU_YAML = SRC / 'cdpr_hw_can' / 'cdpr_hw_can' / 'config' / 'imu.yaml'
NODES_YAML = SRC / 'cdpr_bringup' / 'config' / 'nodes.yaml'

#: initial_pose of the simulated drive in nodes.yaml (x, y, z, psi, theta).
START_POSE = (0.0, 0.0, 0.0, 0.0, 1.5707963267948966)
#: What the harness needs instead of the real-time threads.
HARNESS_OVERRIDES = {'/**': {'ros__parameters': {'loop': 'timer', 'realtime': False}}}
#: What the launch file sets in simulation: the IMU listener reads the simulated IMU.
SIM_IMU = {'imu_listener': {'ros__parameters': {'source': 'ros', 'ros_topic': 'cdpr/imu'}}}

#: (module, class) of every node shell. The controller creates its hardware's node
#: (sim_drive or drive_bridge, parameter ``hardware``) in its own process.
NODE_CLASSES = {
    'planner': ('cdpr_planning.planner_node', 'PlannerNode'),
    'controller': ('cdpr_control.controller_node', 'ControllerNode'),
    'sim_drive': ('cdpr_simulation.sim_drive_node', 'SimDriveNode'),
    'drive_bridge': ('cdpr_hw_can.drive_bridge_node', 'DriveBridgeNode'),
    'imu_listener': ('cdpr_hw_can.imu_listener_node', 'ImuListenerNode'),
}


def shipped_parameters(*extra):
    """Return the params files of the launch file plus the harness overrides."""
    return [ROBOT_YAML, CONTROLLER_YAML, IMU_YAML, NODES_YAML, SIM_IMU,
            HARNESS_OVERRIDES] + list(extra)


def node_class(name):
    """Import (under the installed harness) and return the node class ``name``."""
    module_name, class_name = NODE_CLASSES[name]
    return getattr(importlib.import_module(module_name), class_name)


def start_stack(graph, names=('controller', 'planner', 'imu_listener'), autostart='false'):
    """
    Create the nodes of the stack on ``graph`` as the launch does; return them by name.

    The controller process's hardware node comes with the controller
    (``nodes['sim_drive']``, or ``nodes['drive_bridge']`` with ``hardware: can``).
    A drive bridge starts unconfigured; ``autostart`` (``'false'``, ``'configure'``,
    ``'true'``, the launch argument) requests the launch's transitions in its order,
    each after the previous one succeeded (a refused activate leaves it inactive).
    """
    transitions = lifecycle_start.start_transitions(autostart)
    nodes = {name: node_class(name)() for name in names}
    controller = nodes.get('controller')
    if controller is not None:
        nodes[controller.hardware_node.get_name()] = controller.hardware_node
    if lifecycle_start.BRIDGE_NODE in nodes:
        for transition in transitions:
            if not lifecycle_set(graph, lifecycle_start.BRIDGE_NODE, transition):
                break
    return nodes


def lifecycle_state(graph, node_name):
    """Return the lifecycle state label of ``node_name`` (``ros2 lifecycle get``)."""
    from lifecycle_msgs.srv import GetState
    return graph.call_service('/%s/get_state' % node_name, GetState.Request()).current_state.label


def lifecycle_set(graph, node_name, transition):
    """Request a lifecycle transition by name (``ros2 lifecycle set``); return success."""
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState
    request = ChangeState.Request()
    request.transition.id = getattr(Transition, 'TRANSITION_' + transition.upper())
    return graph.call_service('/%s/change_state' % node_name, request).success
