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
"""Wrong-typed and out-of-range parameters stop a node at start with a clear message."""

import importlib

from cdpr_common.ros_parameters import NodeParameterError
from cdpr_kinematics import params
import node_graph
import pytest


def _override(node, values):
    return {node: {'ros__parameters': values}}


@pytest.mark.parametrize('name, values, match', [
    # YAML `L_A1: 1` against a double: rclpy's static typing refuses it at declaration.
    ('planner', {'robot': {'base': {'L_A1': 1}}}, r'robot\.base\.L_A1 has the wrong type'),
    ('controller', {'robot': {'cables': {'f_max': [50] * 8}}}, r'robot\.cables\.f_max'),
    ('controller', {'controller': {'pid': {'kp': 100}}}, r'controller\.pid\.kp'),
    ('sim_drive', {'seed': 1.5}, r'seed has the wrong type'),
    ('imu_listener', {'publish_rate': 50}, r'publish_rate has the wrong type'),
])
def test_wrong_type_fails_loudly(rosless_graph_factory, name, values, match):
    overrides = _override(name, values)
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True):
        with pytest.raises(NodeParameterError, match=match):
            node_graph.node_class(name)()


@pytest.mark.parametrize('name, values, match', [
    ('planner', {'robot': {'base': {'L_A1': -1.2}}}, r'robot\.base\.L_A1 is out of range'),
    ('planner', {'fk_rate': 0.0}, r'fk_rate is out of range'),
    ('controller', {'controller': {'limits': {'torque_max': 5000.0}}},
     r'controller\.limits\.torque_max is out of range'),
    ('sim_drive', {'mismatch': 'enormous'}, r"mismatch = 'enormous' is not a preset"),
    ('sim_drive', {'initial_pose': [0.0, 0.0, 0.0]}, r'initial_pose must be 5'),
    ('imu_listener', {'source': 'usb'}, r"source = 'usb' is not one of ros, lpbus, can"),
    ('controller', {'loop': 'fiber'}, r"loop = 'fiber' is not one of thread, timer"),
])
def test_out_of_range_fails_loudly(rosless_graph_factory, name, values, match):
    overrides = _override(name, values)
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True):
        with pytest.raises(NodeParameterError, match=match):
            node_graph.node_class(name)()


def test_array_element_out_of_range_is_caught_by_the_core(rosless_graph_factory):
    # Arrays carry no descriptor range in ROS 2: the core's validation catches them.
    overrides = _override('planner', {'robot': {'drive': {'winch_radius': [-0.03] * 8}}})
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True):
        with pytest.raises(NodeParameterError, match=r'winch_radius.*out of range'):
            node_graph.node_class('planner')()


def test_descriptors_carry_type_range_and_description(rosless):
    from rcl_interfaces.msg import ParameterType
    node = node_graph.node_class('planner')()
    spec = {s.name: s for s in params.PARAMETER_SCHEMA}['robot.base.L_A1']
    descriptor = node.describe_parameter('robot.base.L_A1')
    assert descriptor.type == ParameterType.PARAMETER_DOUBLE
    assert descriptor.read_only
    assert spec.description in descriptor.description
    (limits,) = descriptor.floating_point_range
    assert (limits.from_value, limits.to_value) == (spec.low, spec.high)
    rate = node.describe_parameter('fk_rate')
    assert rate.floating_point_range[0].to_value == 1000.0
    node.destroy_node()


@pytest.mark.parametrize('module_name, hardware', [
    ('cdpr_planning.planner_node', None),
    ('cdpr_control.controller_node', 'sim'),     # the controller process with sim_drive
    ('cdpr_control.controller_node', 'can'),     # ... and with drive_bridge
    ('cdpr_hw_can.imu_listener_node', None)])
def test_main_exits_with_one_clear_line(rosless_graph_factory, capsys, module_name, hardware):
    values = {'robot': {'base': {'L_A2': 2}}}
    if hardware is not None:
        values['hardware'] = hardware
    overrides = {'/**': {'ros__parameters': values}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=False):
        module = importlib.import_module(module_name)
        assert module.main(args=[]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert 'robot.base.L_A2' in err[0] and 'wrong type' in err[0]


def test_unknown_hardware_backend_names_the_installed_ones(rosless_graph_factory, capsys):
    overrides = {'controller': {'ros__parameters': {'hardware': 'ethercat'}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=False):
        module = importlib.import_module('cdpr_control.controller_node')
        assert module.main(args=[]) == 1
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "no hardware backend 'ethercat'" in line and 'can, sim' in line
