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
Launch the Schoenflies CDPR stack.

    ros2 launch cdpr_bringup cdpr.launch.py [sim:=auto|true|false] [record:=true]
        [rviz:=true] [config:=/path/robot.yaml] [can_config:=/path/can.yaml]
        [can_interface:=virtual] [autostart:=false|configure|true]
        [nodes_config:=/path/nodes.yaml] [bag_dir:=/recordings]

Processes: the planner; the controller process, whose real-time thread closes
the 1 kHz loop with the drives in the same process (``/controller`` plus the
hardware's node: ``/sim_drive``, the simulated robot, or ``/drive_bridge``, the
CiA 402 drives on SocketCAN); the IMU listener; with ``record:=true`` a
``ros2 bag record`` (MCAP) into ``<bag_dir>/cdpr_<UTC time>``.

``sim:=auto`` loads the drive bridge when every CAN interface of ``can_config``
exists and is up, else the simulated robot (:mod:`cdpr_bringup.hardware_detect`).
``can_interface:=virtual`` runs the drive bridge on python-can's in-process
``virtual`` buses against simulated CiA 402 drives (the CAN path without
hardware).

With the drive bridge, the controller process is a ``launch_ros`` lifecycle
node action (:class:`ComposedLifecycleNode`: the process hosts ``/controller``
too) for ``/drive_bridge``, which starts *unconfigured*. ``autostart:=configure``
makes the launch request configure (buses open, drives booted and parked),
``autostart:=true`` configure and then, once ``inactive``, activate (torque on;
refused by the bridge without a valid homing), with ``ChangeState`` events and
an ``OnStateTransition`` handler (:mod:`cdpr_bringup.lifecycle_start`).
Without it (``autostart:=false``, the default) the user drives the transitions:
``ros2 lifecycle set /drive_bridge configure``, ``/cdpr/home`` once,
``ros2 lifecycle set /drive_bridge activate``.

The robot YAML (Table 1) is the single source of the model parameters: every
node gets the same file, by default the one installed with cdpr_kinematics.
The config files of cdpr_kinematics, cdpr_control and cdpr_hw_can
are installed once, as package data beside their modules (the files their libraries
and the ``cdpr`` tool read); cdpr_bringup's own (nodes.yaml, RViz) are in its share/.
"""

import datetime
import importlib.util
import os
import tempfile

from ament_index_python.packages import get_package_share_directory
from cdpr_bringup import lifecycle_start
from cdpr_bringup.hardware_detect import decide_drive
from cdpr_bringup.recording import bag_record_command
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, ExecuteProcess, LogInfo,
                            OpaqueFunction, RegisterEventHandler)
from launch.conditions import IfCondition
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition
import yaml

#: sensor_msgs/Imu topic of the simulated drive's IMU (cdpr_common.names.TOPIC_IMU).
SIM_IMU_TOPIC = 'cdpr/imu'


def _share(package, *parts):
    return os.path.join(get_package_share_directory(package), *parts)


def _config(package, name):
    """Return the shipped config file ``name`` of ``package`` (its package data)."""
    spec = importlib.util.find_spec(package)     # locates the package, does not import it
    return os.path.join(spec.submodule_search_locations[0], 'config', name)


def _node(package, executable, parameter_files, name=None):
    # A process of several nodes (the controller's) gets no name: a name remaps every
    # node of the process.
    return Node(package=package, executable=executable, name=name, output='screen',
                emulate_tty=True, parameters=parameter_files)


class ComposedLifecycleNode(LifecycleNode):
    """
    ``launch_ros`` LifecycleNode action of a process that hosts a lifecycle node among others.

    launch_ros's LifecycleNode gives the process ``-r __node:=<name>``, a remapping
    of *every* node in it: the controller process would have two nodes named
    ``/drive_bridge``. This action passes no name to the process and tells the
    lifecycle machinery (the ``ChangeState`` client, the ``transition_event``
    subscription, the ``StateTransition`` events) the name the node gives itself.
    Parameters must be files: launch_ros would scope a dict to that one node.
    """

    def __init__(self, *, lifecycle_node, **kwargs):
        """``lifecycle_node``: the name of the lifecycle node inside the process."""
        parameters = kwargs.get('parameters') or []
        if any(isinstance(item, dict) for item in parameters):
            raise ValueError('ComposedLifecycleNode: parameters must be files, not dicts')
        super().__init__(name=None, namespace=None, **kwargs)
        self.__lifecycle_node = '/' + lifecycle_node.lstrip('/')

    @property
    def node_name(self):
        """Return the fully qualified name of the lifecycle node in the process."""
        return self.__lifecycle_node


def _parameter_file(values):
    """Write ``values`` for every node of a process (``/**``); return the file's path."""
    # As launch_ros does with a dict of parameters: a temporary file, left for the process.
    with tempfile.NamedTemporaryFile('w', prefix='cdpr_launch_params_', suffix='.yaml',
                                     delete=False) as handle:
        yaml.safe_dump({'/**': {'ros__parameters': values}}, handle)
        return handle.name


#: Lifecycle transition label -> (lifecycle_msgs/Transition id, state while it runs).
_TRANSITIONS = {
    lifecycle_start.CONFIGURE: (Transition.TRANSITION_CONFIGURE, 'configuring'),
    lifecycle_start.ACTIVATE: (Transition.TRANSITION_ACTIVATE, 'activating'),
}


def _lifecycle_start_actions(bridge, transitions):
    """
    Return the actions that request ``transitions`` of ``bridge``, each after the previous.

    The first is emitted at once (launch_ros waits for the node's change_state service).
    Each next one is emitted by a one-shot handler of the previous transition's outcome,
    only if it reached its goal state: a configure that failed is never followed by an
    activate (nor by one at a later, manual, configure).
    """
    def request(label):
        return [LogInfo(msg='[cdpr] requesting %s of %s' % (label, bridge.node_name)),
                EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(bridge),
                                            transition_id=_TRANSITIONS[label][0]))]

    def then(label, context):
        event = context.locals.event
        if event.goal_state in ('inactive', 'active'):
            return request(label)
        return [LogInfo(msg='[cdpr] %s of %s ended %s: %s not requested (ros2 lifecycle set '
                            '%s %s when ready)' % (event.transition, bridge.node_name,
                                                   event.goal_state, label, bridge.node_name,
                                                   label))]

    actions = []
    for previous, label in zip(transitions, transitions[1:]):
        follow = OpaqueFunction(function=lambda context, label=label: then(label, context))
        actions.append(RegisterEventHandler(OnStateTransition(
            target_lifecycle_node=bridge, start_state=_TRANSITIONS[previous][1],
            entities=[follow], handle_once=True)))
    if transitions:
        actions += request(transitions[0])
    return actions


def _launch_setup(context):
    sim = LaunchConfiguration('sim').perform(context)
    robot_yaml = LaunchConfiguration('config').perform(context)
    can_yaml = LaunchConfiguration('can_config').perform(context)
    nodes_yaml = LaunchConfiguration('nodes_config').perform(context)
    controller_yaml = _config('cdpr_control', 'controller.yaml')
    simulation_yaml = _config('cdpr_simulation', 'simulation.yaml')
    imu_yaml = _config('cdpr_hw_can', 'imu.yaml')
    can_interface = LaunchConfiguration('can_interface').perform(context)
    autostart = lifecycle_start.parse_autostart(LaunchConfiguration('autostart').perform(context))
    decision = decide_drive(sim, can_yaml)
    actions = [LogInfo(msg='[cdpr] ' + decision.reason)]
    if decision.warning:
        actions.append(LogInfo(msg='[cdpr] WARNING: ' + decision.warning))
    # The hardware nodes read simulation.yaml / can.yaml through their cores (paths
    # as parameters); only the robot YAML and the node options are parameter files.
    process = {'hardware': decision.hardware, 'simulation_config': simulation_yaml,
               'can_config': can_yaml}
    if not decision.use_sim and can_interface:
        process.update(interface=can_interface, simulate_drives=can_interface == 'virtual')
    controller_files = [robot_yaml, controller_yaml, nodes_yaml]
    if decision.use_sim:
        # /sim_drive is no lifecycle node: the simulated robot runs from the start.
        controller = _node('cdpr_control', 'controller_node', controller_files + [process])
        lifecycle = []
        if autostart is not lifecycle_start.Autostart.FALSE:
            actions.append(LogInfo(msg='[cdpr] autostart:=%s concerns the drive bridge; the '
                                       'simulated drive runs from the start' % autostart.value))
    else:
        # The process hosts the lifecycle node /drive_bridge: launched as one; its
        # transitions come from autostart:= or from the user (ros2 lifecycle set).
        controller = ComposedLifecycleNode(
            lifecycle_node=lifecycle_start.BRIDGE_NODE, package='cdpr_control',
            executable='controller_node', output='screen', emulate_tty=True,
            parameters=controller_files + [_parameter_file(process)])
        lifecycle = _lifecycle_start_actions(controller,
                                             lifecycle_start.start_transitions(autostart))
        if not lifecycle:
            actions.append(LogInfo(msg='[cdpr] /drive_bridge starts unconfigured: ros2 '
                                       'lifecycle set /drive_bridge configure (or '
                                       'autostart:=configure|true)'))
    actions += [
        _node('cdpr_planning', 'planner_node', [robot_yaml, nodes_yaml], name='planner'),
        controller,
        # imu.yaml reads the vendor driver; in simulation the simulated IMU instead.
        _node('cdpr_hw_can', 'imu_listener_node', [robot_yaml, imu_yaml, nodes_yaml]
              + ([{'source': 'ros', 'ros_topic': SIM_IMU_TOPIC}] if decision.use_sim else []),
              name='imu_listener'),
    ] + lifecycle
    if LaunchConfiguration('record').perform(context).lower() == 'true':
        stamp = datetime.datetime.now(datetime.timezone.utc).strftime('%Y%m%d_%H%M%S')
        bag = os.path.join(LaunchConfiguration('bag_dir').perform(context), 'cdpr_' + stamp)
        actions.append(LogInfo(msg='[cdpr] recording to ' + bag))
        actions.append(ExecuteProcess(
            cmd=bag_record_command(bag), output='screen'))
    return actions


def generate_launch_description():
    """Return the launch description of the whole stack."""
    return LaunchDescription([
        DeclareLaunchArgument(
            'sim', default_value='auto',
            description='auto: real drive bridge if the CAN interfaces of can_config are up, '
                        'else the simulated drive; true: simulated drive; false: drive bridge'),
        DeclareLaunchArgument(
            'record', default_value='false',
            description='true: record the experiment topics with rosbag2 (MCAP) into bag_dir'),
        DeclareLaunchArgument(
            'rviz', default_value='false',
            description='true: open RViz with the shipped configuration'),
        DeclareLaunchArgument(
            'config', default_value=_config('cdpr_kinematics', 'robot.yaml'),
            description='robot parameter file (Table 1), the single source for every node'),
        DeclareLaunchArgument(
            'can_config', default_value=_config('cdpr_hw_can', 'can.yaml'),
            description='CAN parameter file of the drive bridge (buses, node ids, limits)'),
        DeclareLaunchArgument(
            'can_interface', default_value='',
            description="python-can interface of the drive bridge instead of can_config's; "
                        'virtual: simulated CiA 402 drives on in-process buses (no hardware)'),
        DeclareLaunchArgument(
            'autostart', default_value='false',
            description='life cycle of the drive bridge at start: false = unconfigured until '
                        'ros2 lifecycle set; configure = open the buses and boot (parked); '
                        'true = configure, then activate (torque on; refused without a '
                        'homing)'),
        DeclareLaunchArgument(
            'nodes_config', default_value=_share('cdpr_bringup', 'config', 'nodes.yaml'),
            description='rates, limits and options of the node shells'),
        DeclareLaunchArgument(
            'bag_dir', default_value=os.environ.get('CDPR_RECORDINGS', 'recordings'),
            description='folder that receives the timestamped rosbag2 recordings'),
        OpaqueFunction(function=_launch_setup),
        Node(package='rviz2', executable='rviz2', name='rviz2', output='screen',
             arguments=['-d', _share('cdpr_bringup', 'rviz', 'cdpr.rviz')],
             condition=IfCondition(LaunchConfiguration('rviz'))),
    ])
