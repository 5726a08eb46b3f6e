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
The offline recording's message dicts against the nodes' messages, field for field.

``cdpr_recording._message_dicts`` builds plain dicts for the MCAP writer (no ROS);
the ``*_conversions`` modules build the nodes' messages. A recorded run must
look like a recorded robot, so every pair is pinned here on the same inputs
(messages of the strict ROS-less harness, turned into dicts). Two pairs agree
only in part, and only that part is pinned: ``sensor_msgs/Imu`` (today the
offline IMU records a yaw rate with zero covariances, the node marks the
angular velocity unavailable and gives roll and pitch a variance of 1e-6) and
the trajectory (the offline run records every sample, the planner sends every
``stride``-th: they agree at stride 1).
"""

import array
import math
import types

from cdpr_planning import planning_conversions
import numpy as np
import pytest

STAMP_NS = 12_000_000_005


def as_dict(value):
    """Return a message (or field value) as the plain data the dict builders give."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: as_dict(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if isinstance(value, bytes) and len(value) == 1:
        return value[0]                                      # uint8 / byte field
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        return [as_dict(v) for v in value]
    return value


@pytest.fixture
def stamp(rosless):
    from builtin_interfaces.msg import Time
    return Time(sec=12, nanosec=5)


def test_joint_state(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_common import kinematics_conversions as kc
    rng = np.random.default_rng(1)
    lengths, rates, torques = rng.uniform(0.1, 1.0, (3, 8))
    assert as_dict(kc.joint_state_msg(stamp, lengths, rates, torques)) == \
        md.joint_state_dict(STAMP_NS, lengths, rates, torques)


def test_pose_stamped_and_goal_status(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_common import kinematics_conversions as kc
    q = np.array([0.01, -0.02, 0.03, 0.2, 1.4])
    assert as_dict(kc.pose_stamped_msg(q, 0.7, stamp, 1e-5)) == \
        md.pose_stamped_dict(STAMP_NS, q, 0.7, 1e-5)
    assert as_dict(kc.goal_status_msg(stamp, 'g1', 3, 2, 'why')) == \
        md.goal_status_dict(STAMP_NS, 'g1', 3, 2, 'why')


def test_control_samples(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_control import control_conversions as cc
    rng = np.random.default_rng(2)
    n = 5
    t = 3.0 + 1e-3 * np.arange(n)
    batch = types.SimpleNamespace(
        first_cycle=41, dropped=0, time=t, lateness=rng.uniform(0, 1e-4, n),
        position=rng.uniform(0, 1, (n, 8)), velocity=rng.uniform(-1, 1, (n, 8)),
        effort=rng.uniform(-1, 1, (n, 8)), command=rng.uniform(-1, 1, (n, 8)),
        reference=rng.uniform(0, 1, (n, 8)), mode=np.zeros(n, np.uint8),
        state=np.full(n, 2, np.uint8))
    expected = md.control_samples_dict(
        STAMP_NS, 41, 1e-3, t - t[0], batch.lateness, batch.position, batch.velocity,
        batch.effort, batch.command, batch.reference, batch.mode, batch.state)
    assert as_dict(cc.control_samples_msg(stamp, batch, 1e-3)) == expected


def test_cable_tensions(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_hw_can import hw_conversions as hw
    physical = np.random.default_rng(3).uniform(5.0, 50.0, 12)
    assert as_dict(hw.cable_tensions_msg(stamp, physical, estimated=True)) == \
        md.cable_tensions_dict(STAMP_NS, hw.actuated_tensions(physical), physical, True)


def test_diagnostics_text_values_alike(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_common import diagnostics_conversions
    statuses = [(0, 'loop', 'ok', 'cdpr', {'rate': 999.87654321, 'overruns': 3,
                                           'mode': 'thread', 'late': math.inf}),
                (2, 'drives', 'fault', 'can0', {})]
    assert as_dict(diagnostics_conversions.diagnostic_array_msg(stamp, statuses)) == \
        md.diagnostic_array_dict(STAMP_NS, statuses)


def test_trajectory_every_sample(stamp):
    from cdpr_recording import _message_dicts as md
    n = 7
    rng = np.random.default_rng(4)
    trajectory = types.SimpleNamespace(
        t=np.arange(n) * 1e-3, lengths=rng.uniform(0, 1, (n, 8)),
        velocities=rng.uniform(-1, 1, (n, 8)), accelerations=rng.uniform(-1, 1, (n, 8)),
        tensions=rng.uniform(5, 50, (n, 8)))
    # The planner sends every stride-th sample; with stride 1 the two agree.
    assert as_dict(planning_conversions.cable_trajectory_msg(trajectory, stamp, stride=1)) == \
        md.joint_trajectory_dict(STAMP_NS, trajectory)


def test_imu_header_orientation_and_yaw_variance(stamp):
    from cdpr_recording import _message_dicts as md
    from cdpr_simulation.sim_imu import quaternion_from_yaw
    from cdpr_hw_can import hw_conversions as hw
    yaw, variance = 2.5, 1e-4
    node = as_dict(hw.imu_msg(stamp, yaw, yaw_variance=variance))
    record = md.imu_dict(STAMP_NS, quaternion_from_yaw(yaw), 0.0, variance)
    assert node['header'] == record['header']
    np.testing.assert_allclose([node['orientation'][k] for k in 'xyzw'],
                               [record['orientation'][k] for k in 'xyzw'], atol=1e-15)
    assert node['orientation_covariance'][8] == record['orientation_covariance'][8]
    assert node['linear_acceleration_covariance'][0] == -1.0 == \
        record['linear_acceleration_covariance'][0]


def test_durations_round_alike(rosless):
    """One rounding rule: message and dict agree to the nanosecond, carry included."""
    from cdpr_common import kinematics_conversions as kc
    from cdpr_recording import _message_dicts as md
    rng = np.random.default_rng(7)
    values = np.concatenate([rng.uniform(0.0, 300.0, 2000), np.arange(0, 2000) * 1e-3,
                             [0.0, 1.0 - 1e-10, 2.9999999999, 59.0000000005]])
    for seconds in values.tolist():
        msg, record = as_dict(kc.duration_msg(seconds)), md.duration_dict(seconds)
        assert msg == record, seconds
        assert 0 <= record['nanosec'] < 1_000_000_000
        assert record['sec'] * 1_000_000_000 + record['nanosec'] == round(seconds * 1e9)
    for bad in (-1e-3, math.inf, math.nan):
        with pytest.raises(kc.MessageConversionError, match='finite and >= 0'):
            md.duration_dict(bad)
