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
        [can_interface:=virtual] [nodes_config:=/path/nodes.yaml] [bag_dir:=/recordings]

Processes: the planner; the controller process, whose real-time thread closes
the 1 kHz loop with the drives in the same process (``/controller`` plus the
hardware's node: ``/sim_drive``, the simulated robot, or ``/drive_bridge``, the
CiA 402 drives on SocketCAN); the IMU listener; with ``record:=true`` a
``ros2 bag record`` (MCAP) into ``<bag_dir>/cdpr_<UTC time>``.

``sim:=auto`` loads the drive bridge when every CAN interface of ``can_config``
exists and is up, else the simulated robot (:mod:`cdpr_bringup.hardware_detect`).
``can_interface:=virtual`` runs the drive bridge on python-can's in-process
``virtual`` buses against simulated CiA 402 drives (the CAN path without
hardware). The robot YAML (Table 1) is the single source of the model
parameters: every node gets the same file, by default the one installed with
cdpr_kinematics. The config files of cdpr_kinematics, cdpr_control and cdpr_hw_can
are installed once, as package data beside their modules (the files their libraries
and the ``cdpr`` tool read); cdpr_bringup's own (nodes.yaml, RViz) are in its share/.
"""

import datetime
import importlib.util
import os

from ament_index_python.packages import get_package_share_directory
from cdpr_bringup.hardware_detect import decide_drive
from cdpr_bringup.recording import bag_record_command
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, LogInfo, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

#: sensor_msgs/Imu topic of the simulated drive's IMU (cdpr_kinematics.names.TOPIC_IMU).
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


def _launch_setup(context):
    sim = LaunchConfiguration('sim').perform(context)
    robot_yaml = LaunchConfiguration('config').perform(context)
    can_yaml = LaunchConfiguration('can_config').perform(context)
    nodes_yaml = LaunchConfiguration('nodes_config').perform(context)
    controller_yaml = _config('cdpr_control', 'controller.yaml')
    simulation_yaml = _config('cdpr_control', 'simulation.yaml')
    imu_yaml = _config('cdpr_hw_can', 'imu.yaml')
    can_interface = LaunchConfiguration('can_interface').perform(context)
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
    actions += [
        _node('cdpr_kinematics', 'planner_node', [robot_yaml, nodes_yaml], name='planner'),
        _node('cdpr_control', 'controller_node',
              [robot_yaml, controller_yaml, nodes_yaml, process]),
        # imu.yaml reads the vendor driver; in simulation the simulated IMU instead.
        _node('cdpr_hw_can', 'imu_listener_node', [robot_yaml, imu_yaml, nodes_yaml]
              + ([{'source': 'ros', 'ros_topic': SIM_IMU_TOPIC}] if decision.use_sim else []),
              name='imu_listener'),
    ]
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
