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
Message dicts of the stack's topics, field for field as the .msg files declare them.

The offline run records with ``mcap_ros2`` from plain dicts; these builders give
exactly the fields of each type (checked by :class:`McapRecorder` against the
parsed definitions), Python floats for float64, ints for integers. Stamps are
integer nanoseconds of simulated time.
"""

import math

from cdpr_common import names
from cdpr_common.diagnostics_conversions import diagnostic_text
from cdpr_common.kinematics_conversions import duration_parts
import numpy as np

#: Message type of every recorded topic (the ROS graph uses the same).
TOPIC_TYPES = {
    names.TOPIC_JOINT_STATES: 'sensor_msgs/msg/JointState',
    names.TOPIC_CONTROL_SAMPLES: 'cdpr_msgs/msg/ControlSamples',
    names.TOPIC_POSE: 'cdpr_msgs/msg/SchoenfliesPoseStamped',
    names.TOPIC_DESIRED_POSE: 'cdpr_msgs/msg/SchoenfliesPoseStamped',
    names.TOPIC_CABLE_TENSIONS: 'cdpr_msgs/msg/CableTensions',
    names.TOPIC_IMU: 'sensor_msgs/msg/Imu',
    names.TOPIC_EE_ANGLE: 'cdpr_msgs/msg/EndEffectorAngle',
    names.TOPIC_DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    names.TOPIC_CABLE_TRAJECTORY: 'trajectory_msgs/msg/JointTrajectory',
    names.TOPIC_GOAL_STATUS: 'cdpr_msgs/msg/GoalStatus',
    names.TOPIC_CONTROLLER_STATUS: 'cdpr_msgs/msg/ControllerStatus',
}

#: Simulation-only topic of an offline recording: the TRUE platform pose of the
#: plant (ground truth, at the publish rate), which no robot publishes.
TOPIC_SIM_TRUE_POSE = 'cdpr/sim/true_pose'

#: Topics an offline recording has beyond the ROS graph's.
SIMULATION_TOPIC_TYPES = {TOPIC_SIM_TRUE_POSE: 'cdpr_msgs/msg/SchoenfliesPoseStamped'}


def time_dict(stamp_ns):
    """Return a builtin_interfaces/Time dict of integer nanoseconds."""
    stamp_ns = int(stamp_ns)
    return {'sec': stamp_ns // 1_000_000_000, 'nanosec': stamp_ns % 1_000_000_000}


def duration_dict(seconds):
    """Return a builtin_interfaces/Duration dict of a time [s] >= 0 (duration_parts)."""
    sec, nanosec = duration_parts(seconds)
    return {'sec': sec, 'nanosec': nanosec}


def header_dict(stamp_ns, frame_id=names.FRAME_BASE):
    """Return a std_msgs/Header dict."""
    return {'stamp': time_dict(stamp_ns), 'frame_id': str(frame_id)}


def _floats(values):
    return [float(v) for v in values]


def joint_state_dict(stamp_ns, lengths, velocities, torques):
    """sensor_msgs/JointState: cable lengths [m], rates [m/s], motor torques [N m]."""
    return {'header': header_dict(stamp_ns, ''), 'name': list(names.JOINT_NAMES),
            'position': _floats(lengths), 'velocity': _floats(velocities),
            'effort': _floats(torques)}


def control_samples_dict(stamp_ns, first_cycle, period, time, lateness, position, velocity,
                         effort, command, reference, mode, state):
    """
    cdpr_msgs/ControlSamples: n consecutive loop cycles.

    ``time`` (n,) is seconds after ``stamp_ns``; ``position``, ``velocity``,
    ``effort``, ``command``, ``reference`` are (n, 8) arrays (m, m/s, N m, N m, m),
    flattened row-major as the message declares; ``mode``, ``state`` (n,) integers.
    """
    return {'header': header_dict(stamp_ns, ''), 'joint_names': list(names.JOINT_NAMES),
            'first_cycle': int(first_cycle), 'dropped': 0, 'period': float(period),
            'time': _floats(time), 'lateness': _floats(lateness),
            'position': np.asarray(position, dtype=float).ravel().tolist(),
            'velocity': np.asarray(velocity, dtype=float).ravel().tolist(),
            'effort': np.asarray(effort, dtype=float).ravel().tolist(),
            'command': np.asarray(command, dtype=float).ravel().tolist(),
            'reference': np.asarray(reference, dtype=float).ravel().tolist(),
            'mode': [int(v) for v in mode], 'state': [int(v) for v in state]}


def pose_dict(q, phi):
    """cdpr_msgs/SchoenfliesPose of q = (x, y, z, psi, theta) and phi (Eq. 6)."""
    x, y, z, psi, theta = _floats(q)
    return {'x': x, 'y': y, 'z': z, 'psi': psi, 'theta': theta, 'phi': float(phi)}


def pose_stamped_dict(stamp_ns, q, phi, residual_rms=0.0):
    """cdpr_msgs/SchoenfliesPoseStamped (residual_rms [m]: FK residual, 0 if desired)."""
    return {'header': header_dict(stamp_ns), 'pose': pose_dict(q, phi),
            'residual_rms': float(residual_rms)}


def cable_tensions_dict(stamp_ns, actuated, physical, estimated):
    """cdpr_msgs/CableTensions: actuated (8,) and physical (12,) tensions [N]."""
    return {'header': header_dict(stamp_ns), 'actuated': _floats(actuated),
            'physical': _floats(physical), 'estimated': bool(estimated)}


def imu_dict(stamp_ns, quaternion, yaw_rate, yaw_variance, frame_id='imu'):
    """
    sensor_msgs/Imu with an orientation about z only.

    Parameters
    ----------
    stamp_ns : int
        Stamp [ns].
    quaternion : sequence of 4 floats
        Orientation (x, y, z, w).
    yaw_rate : float
        Angular velocity about z [rad/s].
    yaw_variance : float
        Variance of the yaw [rad^2].
    frame_id : str
        Frame of the sensor.

    Notes
    -----
    Linear acceleration is not simulated: its covariance[0] is -1 (REP 145,
    "not provided"); roll and pitch are exactly zero (Schoenflies motion).

    """
    x, y, z, w = _floats(quaternion)
    orientation_covariance = [0.0] * 9
    orientation_covariance[8] = float(yaw_variance)
    unknown = [-1.0] + [0.0] * 8
    return {'header': header_dict(stamp_ns, frame_id),
            'orientation': {'x': x, 'y': y, 'z': z, 'w': w},
            'orientation_covariance': orientation_covariance,
            'angular_velocity': {'x': 0.0, 'y': 0.0, 'z': float(yaw_rate)},
            'angular_velocity_covariance': [0.0] * 9,
            'linear_acceleration': {'x': 0.0, 'y': 0.0, 'z': 0.0},
            'linear_acceleration_covariance': unknown}


class RunningAngleError:
    """Running min/max/mean of the end-effector angle error (EndEffectorAngle fields)."""

    def __init__(self):
        self.samples = 0
        self.minimum = math.inf
        self.maximum = -math.inf
        self.total = 0.0

    def add(self, error):
        """Add one error sample [rad]."""
        self.samples += 1
        self.minimum = min(self.minimum, error)
        self.maximum = max(self.maximum, error)
        self.total += error

    @property
    def mean(self):
        """Mean error [rad] (0 before the first sample)."""
        return self.total / self.samples if self.samples else 0.0


def end_effector_angle_dict(stamp_ns, measured, desired, error, stats):
    """cdpr_msgs/EndEffectorAngle [rad] with the running statistics ``stats``."""
    return {'header': header_dict(stamp_ns), 'measured': float(measured),
            'desired': float(desired), 'error': float(error),
            'error_min': float(stats.minimum), 'error_max': float(stats.maximum),
            'error_mean': float(stats.mean), 'samples': int(stats.samples)}


def diagnostic_array_dict(stamp_ns, statuses):
    """
    diagnostic_msgs/DiagnosticArray.

    ``statuses``: iterable of (level, name, message, hardware_id, values), level
    0 OK, 1 WARN, 2 ERROR, 3 STALE, values a mapping key -> value (as text).
    """
    items = []
    for level, name, message, hardware_id, values in statuses:
        pairs = [{'key': str(key), 'value': diagnostic_text(value)}
                 for key, value in values.items()]
        items.append({'level': int(level), 'name': str(name), 'message': str(message),
                      'hardware_id': str(hardware_id), 'values': pairs})
    return {'header': header_dict(stamp_ns, ''), 'status': items}


def joint_trajectory_dict(stamp_ns, trajectory):
    """
    trajectory_msgs/JointTrajectory of a CableTrajectory (one point per sample).

    positions [m], velocities [m/s], accelerations [m/s^2], effort = feedforward
    cable tension [N]; time_from_start relative to ``header.stamp``.
    """
    lengths = trajectory.lengths.tolist()
    velocities = trajectory.velocities.tolist()
    accelerations = trajectory.accelerations.tolist()
    tensions = trajectory.tensions.tolist()
    points = [{'positions': lengths[k], 'velocities': velocities[k],
               'accelerations': accelerations[k], 'effort': tensions[k],
               'time_from_start': duration_dict(t)}
              for k, t in enumerate(trajectory.t.tolist())]
    return {'header': header_dict(stamp_ns), 'joint_names': list(names.JOINT_NAMES),
            'points': points}


def controller_status_dict(stamp_ns, state, fault=0, stop_latched=False, progress=1.0,
                           last_event=255, last_event_message='', last_event_cable=-1,
                           refusal=0, refusal_message='', refused_stamp_ns=0):
    """cdpr_msgs/ControllerStatus (codes: cdpr_common.controller_status enums)."""
    return {'header': header_dict(stamp_ns, ''), 'state': int(state), 'fault': int(fault),
            'stop_latched': bool(stop_latched), 'progress': float(progress),
            'last_event': int(last_event), 'last_event_message': str(last_event_message),
            'last_event_cable': int(last_event_cable), 'refusal': int(refusal),
            'refusal_message': str(refusal_message),
            'refused_stamp': time_dict(refused_stamp_ns)}


def goal_status_dict(stamp_ns, goal_id, status, reason=0, message=''):
    """cdpr_msgs/GoalStatus (status and reason: the STATUS_* / REASON_* constants)."""
    return {'header': header_dict(stamp_ns), 'goal_id': str(goal_id), 'status': int(status),
            'reason': int(reason), 'message': str(message)}
