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
"""The RViz scene builder: cables, tension colours, slack, bodies, frame."""

import functools

from cdpr_common import names, visualization
from cdpr_kinematics import geometry, inverse_kinematics, params, testing
import numpy as np
import pytest

PARAMS = params.load_robot_params()


#: The pose box of these tests (narrower than the default of testing.random_poses).
_random_poses = functools.partial(testing.random_poses, low=(-0.3, -0.3, -0.2, -0.5, 1.2),
                                  high=(0.3, 0.3, 0.1, 0.5, 1.9))


def test_cable_segments_have_the_inverse_kinematics_lengths():
    rng = np.random.default_rng(7)
    for q in _random_poses(rng, 20):
        cables = visualization.cable_segments(q, PARAMS)
        lengths = np.linalg.norm(cables.end - cables.start, axis=1)
        expected = np.asarray(inverse_kinematics.physical_cable_lengths(q, PARAMS)).ravel()
        np.testing.assert_allclose(lengths, expected, atol=1e-12)
        np.testing.assert_allclose(cables.start.reshape(4, 3, 3),
                                   geometry.base_attachment_points(PARAMS), atol=0.0)
        assert cables.names == names.PHYSICAL_CABLE_NAMES


def test_pair_cables_stay_parallel_and_equal():
    # The parallelograms A_i1 A_i2 B_i2 B_i1 of Section 2.1 survive the scene building.
    rng = np.random.default_rng(11)
    for q in _random_poses(rng, 10):
        cables = visualization.cable_segments(q, PARAMS)
        vectors = (cables.end - cables.start).reshape(4, 3, 3)
        np.testing.assert_allclose(vectors[:, 0], vectors[:, 1], atol=1e-12)


def test_tension_colours_run_blue_to_red_and_mark_slack_and_overload():
    f_min, f_max = 5.0, 45.0
    tensions = np.array([0.5, f_min, 25.0, f_max, 60.0, np.nan])
    colours, slack = visualization.tension_colours(tensions, f_min, f_max, slack_tension=1.0)
    assert slack.tolist() == [True, False, False, False, False, False]
    np.testing.assert_allclose(colours[0], visualization.SLACK_COLOUR)
    np.testing.assert_allclose(colours[1], (0.0, 0.0, 1.0, 1.0))   # blue at f_min
    np.testing.assert_allclose(colours[2], (0.0, 1.0, 0.0, 1.0))   # green midway
    np.testing.assert_allclose(colours[3], (1.0, 0.0, 0.0, 1.0))   # red at f_max
    np.testing.assert_allclose(colours[4], visualization.OVERLOAD_COLOUR)
    assert np.all((colours >= 0.0) & (colours <= 1.0))
    # The colour moves monotonically from blue to red with the tension.
    ramp, _ = visualization.tension_colours(np.linspace(f_min, f_max, 50), f_min, f_max)
    assert np.all(np.diff(ramp[:, 0]) >= 0.0) and np.all(np.diff(ramp[:, 2]) <= 0.0)


def test_actuated_tensions_are_split_over_the_pairs():
    actuated = np.array([20.0, 22.0, 24.0, 26.0, 5.0, 6.0, 7.0, 0.2])
    cables = visualization.cable_segments((0.0, 0.0, 0.0, 0.0, np.pi / 2), PARAMS, actuated)
    physical = cables.tensions.reshape(4, 3)
    np.testing.assert_allclose(physical[:, 0] + physical[:, 1], actuated[:4])
    np.testing.assert_allclose(physical[:, 2], actuated[4:])
    # Only the last single cable (0.2 N) is slack, drawn thin.
    assert cables.slack.tolist() == [False] * 11 + [True]
    assert cables.widths[-1] < cables.widths[0]


def test_bodies_follow_the_platform_angles():
    q = np.array([0.05, 0.1, -0.1, 0.3, 1.4])
    scene = visualization.robot_scene(q, PARAMS)
    theta1, theta2 = geometry.subplatform_angles(q[3], q[4])
    yaws = {body.name: body.yaw for body in scene.bodies}
    assert yaws['subplatform_1'] == pytest.approx(theta1)
    assert yaws['subplatform_2'] == pytest.approx(theta2)
    phi = geometry.end_effector_angle(q[3], q[4], PARAMS)
    assert yaws['end_effector'] == pytest.approx(phi)
    assert scene.phi == pytest.approx(yaws['end_effector'])
    for body in scene.bodies:
        assert np.all(body.size > 0.0)
        assert np.hypot(*(body.position[:2] - q[:2])) < 1e-12  # on the vertical through P


def test_frame_edges_are_the_base_cuboid():
    edges = visualization.base_frame_edges(PARAMS)
    assert edges.shape == (12, 2, 3)
    lengths = np.sort(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1))
    expected = np.sort([PARAMS.L_A1] * 4 + [PARAMS.L_A2] * 4 + [PARAMS.L_A3] * 4)
    np.testing.assert_allclose(lengths, expected)
    # Every base attachment point lies on the cuboid's surface or inside it.
    half = 0.5 * np.array([PARAMS.L_A1, PARAMS.L_A2, PARAMS.L_A3])
    anchors = np.asarray(geometry.base_attachment_points(PARAMS)).reshape(-1, 3)
    assert np.all(np.abs(anchors) <= half + 1e-12)


def test_yaw_quaternion_is_a_unit_rotation_about_z():
    for yaw in (-3.0, -0.4, 0.0, 1.0, 3.1):
        x, y, z, w = visualization.yaw_quaternion(yaw)
        assert (x, y) == (0.0, 0.0)
        assert x * x + y * y + z * z + w * w == pytest.approx(1.0)
        assert 2.0 * np.arctan2(z, w) == pytest.approx(yaw)


def test_bad_input_is_refused():
    with pytest.raises(visualization.VisualizationError, match='shape'):
        visualization.robot_scene(np.zeros(4), PARAMS)
    with pytest.raises(visualization.VisualizationError, match='finite'):
        visualization.robot_scene((0.0, 0.0, np.nan, 0.0, 1.5), PARAMS)
    with pytest.raises(visualization.VisualizationError, match=r'\(12,\)'):
        visualization.cable_segments((0.0, 0.0, 0.0, 0.0, 1.5), PARAMS, np.ones(5))
    with pytest.raises(visualization.VisualizationError, match='f_min < f_max'):
        visualization.tension_colours([1.0], 10.0, 5.0)
    assert issubclass(visualization.VisualizationError, ValueError)
