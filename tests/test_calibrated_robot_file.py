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
"""A calibrated robot file (``cdpr calibrate``'s output) is a normal params file for the nodes."""

from cdpr_common.ros_parameters import NodeParameterError
from cdpr_kinematics import params
import node_graph
import numpy as np
import pytest


def _calibrated(seed=3, size=3e-3):
    rng = np.random.default_rng(seed)
    return params.load_robot_params().replace(
        base_anchor_offsets=rng.uniform(-size, size, (8, 3)),
        platform_anchor_offsets=rng.uniform(-size, size, (8, 3)),
        length_offsets=rng.uniform(-size, size, 8))


def test_stack_starts_with_a_calibrated_robot_file(rosless_graph_factory, tmp_path):
    calibrated = _calibrated()
    path = tmp_path / 'robot_calibrated.yaml'
    params.write_robot_params(calibrated, path, comment='test calibration')
    # As the launch file's config:=robot_calibrated.yaml: the file replaces robot.yaml.
    files = node_graph.shipped_parameters(str(path))
    with rosless_graph_factory(parameters=files, init=True) as graph:
        nodes = node_graph.start_stack(graph, names=('controller', 'planner'))
        graph.advance(0.1)
        for name, node in nodes.items():
            assert node.params.calibrated, name
            for field in params.CALIBRATION_FIELDS:
                np.testing.assert_array_equal(getattr(node.params, field),
                                              getattr(calibrated, field))
            declared = node.get_parameter('robot.calibration.base_anchor_offsets').value
            np.testing.assert_array_equal(np.reshape(list(declared), (8, 3)),
                                          calibrated.base_anchor_offsets)
        assert nodes['controller'].controller.state.name == 'HOLDING'


def test_nodes_declare_the_nominal_calibration_as_zero_double_arrays(rosless):
    from rcl_interfaces.msg import ParameterType
    node = node_graph.node_class('planner')()
    assert not node.params.calibrated
    for name, n in (('robot.calibration.base_anchor_offsets', 24),
                    ('robot.calibration.platform_anchor_offsets', 24),
                    ('robot.calibration.length_offsets', 8)):
        assert list(node.get_parameter(name).value) == [0.0] * n
        descriptor = node.describe_parameter(name)
        assert descriptor.type == ParameterType.PARAMETER_DOUBLE_ARRAY and descriptor.read_only
    node.destroy_node()


@pytest.mark.parametrize('values, match', [
    ([0.0] * 7 + [0.1], r'length_offsets\[7\] = 0\.1 is out of range'),
    ([0.0] * 7, r'length_offsets must be a list of 8 numbers'),
])
def test_bad_calibration_stops_the_node_naming_the_key(rosless_graph_factory, values, match):
    overrides = {'planner': {'ros__parameters': {
        'robot': {'calibration': {'length_offsets': values}}}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True):
        with pytest.raises(NodeParameterError, match=match):
            node_graph.node_class('planner')()
