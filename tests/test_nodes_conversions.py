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
"""Message conversions of the node shells: round trips through the typed messages."""

import math

from cdpr_common import names
from cdpr_kinematics import inverse_kinematics, params
from cdpr_planning import planning_conversions, point_to_point
from cdpr_planning.cable_trajectory import sample_cable_trajectory
import numpy as np
import pytest

PARAMS = params.load_robot_params()


def _trajectory():
    start = np.array([0.0, 0.0, 0.0, 0.0, 0.5 * math.pi])
    goal = np.array([0.02, 0.01, -0.01, 0.05, 0.5 * math.pi - 0.05])
    return sample_cable_trajectory(point_to_point.point_to_point(start, goal, duration=0.3),
                                   PARAMS)


def test_cable_trajectory_round_trip(rosless):
    from cdpr_control import control_conversions
    from cdpr_kinematics import forward_kinematics
    from rosless import check_message
    trajectory = _trajectory()
    msg = planning_conversions.cable_trajectory_msg(trajectory,
                                                    rosless.test_node().get_clock()
                                                    .now().to_msg())
    check_message(msg)   # every field typed as rclpy with ROS_PYTHON_CHECK_FIELDS=1 wants
    # The controller side reads back exactly what the planner sent (joints by name).
    msg.joint_names = list(reversed(msg.joint_names))
    for point in msg.points:
        for key in ('positions', 'velocities', 'accelerations', 'effort'):
            setattr(point, key, list(reversed(getattr(point, key))))
    received = control_conversions.trajectory_from_msg(msg)
    # Waypoints every 10 ms (and the end), back at 1 kHz by quintic Hermite
    # interpolation: the waypoints exactly, the samples between far below the encoder
    # resolution (1.4 um), the feedforward tensions within 0.1 N.
    assert len(msg.points) == len(trajectory.t[::10]) + (1 if (len(trajectory.t) - 1) % 10
                                                         else 0)
    np.testing.assert_allclose(received.t, trajectory.t, atol=1e-12)
    np.testing.assert_array_equal(received.lengths[::10], trajectory.lengths[::10])
    np.testing.assert_array_equal(received.tensions[-1], trajectory.tensions[-1])
    assert np.abs(received.lengths - trajectory.lengths).max() < 1e-8
    assert np.abs(received.velocities - trajectory.velocities).max() < 1e-5
    assert np.abs(received.tensions - trajectory.tensions).max() < 0.1
    # The pose along the motion comes back by FK of every 10th sample, interpolated.

    def pose_of(lengths):
        return forward_kinematics.forward_kinematics(lengths, PARAMS).pose

    rebuilt = control_conversions.cable_trajectory_from_received(received, pose_of, 10)
    # Linear interpolation over h = 10 ms errs by at most h^2 / 8 max|q_ddot|.
    h = 10 * trajectory.period
    bound = h * h / 8.0 * np.abs(trajectory.qdd).max(axis=0) + 1e-8
    assert np.all(np.abs(rebuilt.q - trajectory.q) <= bound)
    np.testing.assert_allclose(rebuilt.q[::10], trajectory.q[::10], atol=1e-8)


def test_trajectory_without_all_arrays_or_names_is_refused(rosless):
    from cdpr_control import control_conversions
    from cdpr_common import kinematics_conversions
    msg = planning_conversions.cable_trajectory_msg(_trajectory(), _stamp(rosless))
    msg.points[3].effort = []
    with pytest.raises(kinematics_conversions.MessageConversionError, match='effort'):
        control_conversions.trajectory_from_msg(msg)
    msg = planning_conversions.cable_trajectory_msg(_trajectory(), _stamp(rosless))
    msg.joint_names = ['cable_%d' % k for k in range(8)]
    with pytest.raises(kinematics_conversions.MessageConversionError, match='lacks joints'):
        control_conversions.trajectory_from_msg(msg)
    msg = planning_conversions.cable_trajectory_msg(_trajectory(), _stamp(rosless))
    msg.points[5].time_from_start = kinematics_conversions.duration_msg(0.5)
    with pytest.raises(kinematics_conversions.MessageConversionError, match='increase'):
        control_conversions.trajectory_from_msg(msg)
    msg = planning_conversions.cable_trajectory_msg(_trajectory(), _stamp(rosless))
    msg.points[5].time_from_start = kinematics_conversions.duration_msg(0.0505)
    with pytest.raises(kinematics_conversions.MessageConversionError, match='grid'):
        control_conversions.trajectory_from_msg(msg)


def _stamp(graph):
    return graph.test_node().get_clock().now().to_msg()


def test_joint_state_round_trip_by_name(rosless):
    from cdpr_common import kinematics_conversions
    rng = np.random.default_rng(3)
    lengths, rates, torques = rng.uniform(0.5, 1.5, 8), rng.normal(size=8), rng.normal(size=8)
    msg = kinematics_conversions.joint_state_msg(_stamp(rosless), lengths, rates, torques)
    assert list(msg.name) == list(names.JOINT_NAMES)
    order = rng.permutation(8)
    msg.name = [msg.name[k] for k in order]
    msg.position = [msg.position[k] for k in order]
    msg.velocity = [msg.velocity[k] for k in order]
    back, back_rates = kinematics_conversions.joint_state_arrays(msg)
    np.testing.assert_array_equal(back, lengths)
    np.testing.assert_array_equal(back_rates, rates)
    msg.position = msg.position[:7]
    with pytest.raises(kinematics_conversions.MessageConversionError, match='positions'):
        kinematics_conversions.joint_state_arrays(msg)


def test_tensions_pairs_are_summed(rosless):
    from cdpr_hw_can import hw_conversions
    physical = np.arange(1.0, 13.0)
    msg = hw_conversions.cable_tensions_msg(_stamp(rosless), physical)
    actuated = np.asarray(msg.actuated)
    f = physical.reshape(4, 3)
    np.testing.assert_array_equal(actuated[:4], f[:, 0] + f[:, 1])
    np.testing.assert_array_equal(actuated[4:], f[:, 2])
    assert actuated.sum() == pytest.approx(physical.sum())   # force balance of the split
    assert msg.estimated is False


def test_imu_yaw_round_trip_across_pi(rosless):
    from cdpr_hw_can import hw_conversions
    from cdpr_kinematics.geometry import yaw_from_quaternion
    for yaw in (-math.pi + 1e-6, -2.0, 0.0, 1.0, math.pi - 1e-6):
        q = hw_conversions.imu_msg(_stamp(rosless), yaw).orientation
        assert q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2 == pytest.approx(1.0)
        assert yaw_from_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(yaw)


def test_numpy_values_leave_as_python_floats(rosless):
    from cdpr_common import kinematics_conversions
    from rosless import check_message
    state = kinematics_conversions.joint_state_msg(
        _stamp(rosless), np.float64(0.25) * np.ones(8), np.zeros(8, dtype=np.float32),
        np.arange(8))
    check_message(state)
    assert all(type(v) is float for v in state.effort)
    pose = kinematics_conversions.pose_stamped_msg(
        inverse_kinematics.cable_lengths(np.zeros(5), PARAMS)[:5], np.float64(0.1),
        _stamp(rosless), np.float64(1e-6))
    check_message(pose)
    assert type(pose.pose.x) is float and type(pose.residual_rms) is float


def test_control_samples_carry_every_cycle_row_major(rosless):
    from cdpr_control import control_conversions
    from cdpr_control.sample_ring import SampleRing
    from rosless import check_message
    ring = SampleRing(capacity=16)
    rng = np.random.default_rng(5)
    rows = []
    for k in range(12):
        row = {key: rng.normal(size=8) for key in
               ('position', 'velocity', 'effort', 'command', 'reference')}
        valid = k != 4                               # cycle 4: no valid measurement
        ring.record(100.0 + 1e-3 * k, 1e-6 * k, row['position'], row['velocity'],
                    row['effort'], row['command'], row['reference'], k % 4, 1, valid)
        rows.append((row, valid))
    batch = ring.take(limit=10)
    msg = control_conversions.control_samples_msg(_stamp(rosless), batch, 1e-3)
    check_message(msg)
    assert (msg.first_cycle, msg.dropped, len(msg.time)) == (0, 0, 10)
    assert list(msg.joint_names) == list(names.JOINT_NAMES)
    np.testing.assert_allclose(msg.time, 1e-3 * np.arange(10), atol=1e-12)
    position = np.asarray(msg.position).reshape(10, 8)
    for k in range(10):
        row, valid = rows[k]
        if valid:
            np.testing.assert_array_equal(position[k], row['position'])
        else:
            assert np.all(np.isnan(position[k]))
        np.testing.assert_array_equal(np.asarray(msg.command).reshape(10, 8)[k],
                                      row['command'])
    assert list(msg.mode) == [k % 4 for k in range(10)]
    # The rest comes with the next batch; a reader that falls behind is told what it lost.
    assert ring.take().first_cycle == 10
    for k in range(40):
        ring.record(0.0, 0.0, *(np.zeros(8),) * 5, 0, 1, True)
    late = ring.take()
    assert late.dropped == 52 - 15 - 12 and late.first_cycle + len(late) == 52
