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
"""Every node shell starts under the ROS-less harness with the shipped configuration."""

from cdpr_common import names
from cdpr_kinematics import params
import node_graph
import numpy as np
import pytest


def _declared(node, name):
    return node.get_parameter(name).value


def test_simulated_stack_starts_and_publishes(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        nodes = node_graph.start_stack(graph)
        graph.advance(0.15)  # s: 150 control cycles, one marker period
        # Every node took the robot parameters from the one robot YAML.
        reference = params.load_robot_params(node_graph.ROBOT_YAML)
        assert set(nodes) == {'controller', 'sim_drive', 'planner', 'imu_listener'}
        for node in nodes.values():
            assert _declared(node, 'robot.base.L_A1') == reference.L_A1
            np.testing.assert_allclose(node.params.f_max, reference.f_max)
        # The loop ran 150 cycles inside the controller's process; every one of them
        # reached the control samples (10 per batch at 100 Hz), the newest measurement
        # the joint states at 50 Hz.
        batches = graph.messages('/' + names.TOPIC_CONTROL_SAMPLES)
        cycles = [(m.first_cycle, len(m.time)) for m in batches]
        assert cycles[0][0] == 0
        assert all(a + n == b for (a, n), (b, _) in zip(cycles, cycles[1:]))
        assert 148 <= sum(n for _, n in cycles) <= 151
        assert all(len(m.position) == 8 * len(m.time) for m in batches)
        joint_states = graph.messages('/' + names.TOPIC_JOINT_STATES)
        assert 7 <= len(joint_states) <= 9
        assert list(joint_states[-1].name) == list(names.JOINT_NAMES)
        # The controller engaged at the measured lengths and holds the platform.
        assert nodes['controller'].controller.state.name == 'HOLDING'
        # The planner runs FK on the joint states and publishes the pose near the start.
        pose = graph.last('/' + names.TOPIC_POSE)
        start = nodes['sim_drive'].options['initial_pose']
        assert abs(pose.pose.x - start[0]) < 1e-3 and abs(pose.pose.z - start[2]) < 1e-3
        assert pose.header.frame_id == names.FRAME_BASE
        # TF, markers, IMU and the EE angle are on the graph too.
        assert graph.messages('/tf')
        assert graph.messages('/' + names.TOPIC_MARKERS)
        assert graph.messages('/' + names.TOPIC_IMU)
        assert graph.messages('/' + names.TOPIC_EE_ANGLE)
        assert not graph.qos_events


def test_drive_bridge_node_starts_unconfigured_and_refuses_torque(rosless_graph_factory):
    # The node runs no transition of its own: unconfigured until the launch or the user
    # asks (cdpr_bringup.lifecycle_start), whatever the shipped configuration says.
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True) as graph:
        node = node_graph.node_class('drive_bridge')()
        graph.advance(1.5)
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'
        assert node.hardware.bridge is None and not node.hardware.buses
        # Activate is not a transition of 'unconfigured': refused, no torque, no bus.
        assert not node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
        assert node.hardware.bridge is None and not node.hardware.active
        node.destroy_node()


@pytest.mark.parametrize('name', ['auto_configure', 'auto_activate'])
def test_drive_bridge_deprecated_auto_parameter_warns_and_does_nothing(
        rosless_graph_factory, name):
    overrides = {'drive_bridge': {'ros__parameters': {name: True}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True) as graph:
        node = node_graph.node_class('drive_bridge')()
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'
        warnings = [r.message for r in graph.log if name in r.message]
        assert warnings and 'deprecated' in warnings[0] and 'autostart:=' in warnings[0]
        assert node.hardware.bridge is None
        node.destroy_node()


def test_drive_bridge_without_can_hardware_stays_unconfigured(rosless_graph_factory):
    # `ros2 lifecycle set /drive_bridge configure` with the shipped can.yaml and no
    # can0..can3: the transition fails cleanly and says why.
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(),
                               init=True) as graph:
        node = node_graph.node_class('drive_bridge')()
        assert not node_graph.lifecycle_set(graph, 'drive_bridge', 'configure')
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'
        assert any(record.message.startswith('configure failed')
                   for record in graph.log)
        graph.advance(1.5)   # the diagnostics timer has nothing to report, no crash
        assert '/' + names.TOPIC_JOINT_STATES not in graph.topics   # nothing published
        node.destroy_node()


@pytest.mark.parametrize('name', ['planner', 'controller', 'sim_drive', 'imu_listener'])
def test_each_node_starts_alone(rosless_graph_factory, name):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        node = node_graph.node_class(name)()
        graph.advance(0.01)
        assert node.get_name() == name
        node.destroy_node()
