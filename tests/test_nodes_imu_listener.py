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
"""The IMU listener node: measured end-effector angle against Eq. (6)."""

import math

from cdpr_common import names
from cdpr_kinematics import geometry
import node_graph
import numpy as np
import pytest


def test_simulated_imu_error_is_the_simulated_bias(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        nodes = node_graph.start_stack(graph)
        graph.advance(1.0)
        angle = graph.last('/' + names.TOPIC_EE_ANGLE)
        plant = nodes['sim_drive'].robot
        # The model angle is Eq. (6) at the FK pose; the simulated IMU adds bias and noise.
        pose = graph.last('/' + names.TOPIC_POSE).pose
        phi = geometry.end_effector_angle(pose.psi, pose.theta, nodes['planner'].params)
        assert angle.desired == pytest.approx(phi, abs=1e-9)
        bias = plant.config.imu_bias
        noise = plant.config.imu_noise_std
        assert angle.samples >= 90                       # 100 Hz IMU for ~1 s
        assert abs(angle.error_mean - bias) < 4.0 * noise + 2e-3
        assert angle.error_min <= angle.error_mean <= angle.error_max
        assert angle.error_max - angle.error_min < 10.0 * noise + 4e-3


def test_yaw_unwraps_across_pi_and_matches_the_model_turn(rosless_graph_factory):
    overrides = {'imu_listener': {'ros__parameters': {'ros_topic': '/openzen/data'}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True) as graph:
        from cdpr_msgs.msg import SchoenfliesPoseStamped
        from sensor_msgs.msg import Imu
        listener = node_graph.node_class('imu_listener')()
        params = listener.params
        # A configuration whose phi (Eq. 6) is just above pi, so the sweep crosses +-pi.
        psi, target = 0.4, math.pi + 0.02
        theta = ((target - psi - (params.phi0 - params.theta10)
                  + params.eta * (params.theta20 - params.theta10)) / (params.eta - 0.5))
        desired = SchoenfliesPoseStamped()
        desired.pose.psi, desired.pose.theta = psi, theta
        phi = geometry.end_effector_angle(psi, theta, params)
        errors = []
        for k, true_phi in enumerate(phi + np.linspace(-0.05, 0.05, 21)):
            graph.publish_message('/' + names.TOPIC_DESIRED_POSE, desired)
            msg = Imu()
            msg.orientation.z = math.sin(0.5 * true_phi)   # the yaw wraps into [-pi, pi)
            msg.orientation.w = math.cos(0.5 * true_phi)
            graph.publish_message('/openzen/data', msg, qos=10)
            errors.append(listener.last_sample.error)
        # phi of Eq. (6) is beyond pi and the IMU's yaw wrapped to -pi: the measured
        # angle stays continuous and on the model's turn.
        assert phi == pytest.approx(target)
        np.testing.assert_allclose(errors, np.linspace(-0.05, 0.05, 21), atol=1e-9)
        # The angle goes out with a sample, at most at publish_rate: the first sample's
        # now, the next one's when it is due again.
        assert graph.last('/' + names.TOPIC_EE_ANGLE).measured == pytest.approx(phi - 0.05)
        graph.advance(0.05)
        graph.publish_message('/openzen/data', msg, qos=10)
        angle = graph.last('/' + names.TOPIC_EE_ANGLE)
        assert angle.measured == pytest.approx(phi + 0.05, abs=1e-9)
        assert angle.error_min == pytest.approx(-0.05) and angle.error_max == pytest.approx(0.05)
        assert angle.samples == 22


def test_lpbus_source_without_port_fails_clearly(rosless_graph_factory):
    overrides = {'imu_listener': {'ros__parameters': {
        'source': 'lpbus', 'serial_port': '/dev/cdpr-no-such-port'}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True):
        with pytest.raises(ValueError, match="IMU source 'lpbus' cannot be opened"):
            node_graph.node_class('imu_listener')()
