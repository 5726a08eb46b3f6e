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
The topics of a ROS 2 MCAP recording as arrays: :class:`Recording`.

:func:`load_recording` reads an MCAP file (an offline run of ``cdpr sim`` or a
rosbag2 of the prototype) by topic name (:mod:`cdpr_common.names`, matched
with or without a namespace, :func:`topic_matches`);
:func:`cdpr_simulation.run_recording.recording_from_run` builds the same arrays
from an offline run in memory, without writing and reading the file. Times are
header stamps (log time where a stamp is zero), SI units. The metrics
(:mod:`cdpr_recording.report_metrics`), the figures
(:mod:`cdpr_recording.report_plots`) and the calibration
(:mod:`cdpr_recording.calibrate_cli`) read recordings through this module.
"""

import dataclasses
import math
import pathlib

from cdpr_common import names
from cdpr_kinematics import geometry
from cdpr_kinematics.validation import ModelInputError
from cdpr_recording._message_dicts import TOPIC_SIM_TRUE_POSE
from cdpr_recording.mcap_recording import read_messages
import numpy as np

__all__ = ['Recording', 'ReportError', 'find_mcap', 'load_recording', 'topic_matches']


class ReportError(ValueError):
    """A recording lacks what a metric needs, or is malformed."""


def _empty(*shape):
    return np.zeros((0,) + shape)


@dataclasses.dataclass(eq=False)
class Recording:
    """
    The topics of a recording as arrays; times [s] on the stamps' clock.

    Attributes
    ----------
    joint_t : ndarray, shape (N,)
    joint_position, joint_velocity, joint_effort : ndarray, shape (N, 8)
        Cable lengths [m], rates [m/s], motor torques [N m] of every control cycle
        (``cdpr/control_samples``), or of the joint states of an older recording.
    trajectory_start : float or None
        header.stamp of the (last) cable trajectory [s].
    trajectory_t : ndarray, shape (P,)
        time_from_start of its points [s].
    trajectory_positions, trajectory_efforts : ndarray, shape (P, 8)
        Desired lengths [m] and feedforward tensions [N].
    trajectory_velocities, trajectory_accelerations : ndarray, shape (P, 8)
        Their rates [m/s] and accelerations [m/s^2] (empty if not recorded).
    desired_t, desired_pose, desired_phi : ndarray, shapes (D,), (D, 5), (D,)
    pose_t, pose, pose_phi, pose_residual : ndarray, shapes (F,), (F, 5), (F,), (F,)
    imu_t, imu_yaw : ndarray, shape (I,)
    ee_t, ee_measured, ee_desired, ee_error : ndarray, shape (E,)
    tension_t : ndarray, shape (T,)
    tension_actuated, tension_physical : ndarray, shapes (T, 8), (T, 12)
    tension_estimated : bool
        True if the tension messages say they are estimates.
    diagnostics : list of (t, dict)
        Key/values of every diagnostic status.
    goal_statuses : list of (t, goal_id, status, reason, message)
    source : str
    joint_source : str
        Topic of the joint arrays: every loop cycle from the control samples, or
        the joint states of an older recording.
    true_t, true_pose, true_phi : ndarray, shapes (R,), (R, 5), (R,)
        The plant's TRUE pose (``cdpr/sim/true_pose``, offline recordings only).

    """

    joint_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    joint_position: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    joint_velocity: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    joint_effort: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    trajectory_start: float = None
    trajectory_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    trajectory_positions: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    trajectory_velocities: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    trajectory_accelerations: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    trajectory_efforts: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    desired_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    desired_pose: np.ndarray = dataclasses.field(default_factory=lambda: _empty(5))
    desired_phi: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    pose_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    pose: np.ndarray = dataclasses.field(default_factory=lambda: _empty(5))
    pose_phi: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    pose_residual: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    imu_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    imu_yaw: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    ee_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    ee_measured: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    ee_desired: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    ee_error: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    tension_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    tension_actuated: np.ndarray = dataclasses.field(default_factory=lambda: _empty(8))
    tension_physical: np.ndarray = dataclasses.field(default_factory=lambda: _empty(12))
    tension_estimated: bool = False
    diagnostics: list = dataclasses.field(default_factory=list)
    goal_statuses: list = dataclasses.field(default_factory=list)
    source: str = ''
    joint_source: str = ''
    true_t: np.ndarray = dataclasses.field(default_factory=lambda: _empty())
    true_pose: np.ndarray = dataclasses.field(default_factory=lambda: _empty(5))
    true_phi: np.ndarray = dataclasses.field(default_factory=lambda: _empty())


def topic_matches(topic, name):
    """Whether a recorded topic is ``name`` (relative name, any namespace)."""
    name = name.lstrip('/')
    return topic.lstrip('/') == name or topic.endswith('/' + name)


def find_mcap(bag):
    """
    Return the MCAP file of ``bag``: the file itself, or the first .mcap of a folder.

    Raises
    ------
    OSError
        No such file, or a folder (a rosbag2 bag) without an .mcap file.

    """
    path = pathlib.Path(bag)
    if path.is_dir():
        found = sorted(path.glob('*.mcap'))
        if not found:
            raise OSError('%s is a folder without an .mcap file' % path)
        return found[0]
    if not path.is_file():
        raise OSError('%s: no such file' % path)
    return path


def _stamp(message, log_time_ns):
    stamp = getattr(getattr(message, 'header', None), 'stamp', None)
    if stamp is not None and (stamp.sec or stamp.nanosec):
        return stamp.sec + 1e-9 * stamp.nanosec
    return 1e-9 * log_time_ns


def _pose_series(rows, what):
    """Return the times (R,), poses (R, 5) and phi (R,) of pose rows (t, pose, phi, ...)."""
    return (np.array([r[0] for r in rows]), _array([r[1] for r in rows], 5, what),
            np.array([r[2] for r in rows]))


def _array(rows, width, what):
    if not rows:
        return _empty(width)
    try:
        return np.array(rows, dtype=float).reshape(len(rows), width)
    except ValueError:
        raise ReportError('%s: every message must carry %d values' % (what, width)) from None


def _pose_row(pose):
    return [pose.x, pose.y, pose.z, pose.psi, pose.theta]


def _joint_order(message_names):
    """Column of each JOINT_NAMES entry in a JointState's name list."""
    order = []
    for name in names.JOINT_NAMES:
        if name not in message_names:
            raise ReportError('joint state without %s (names: %s)' % (name, message_names))
        order.append(list(message_names).index(name))
    return order


def _sample_rows(msg, stamp, order):
    """Return (t (n,), position, velocity, effort (n, 8)) of a ControlSamples message."""
    n = len(msg.time)
    width = len(msg.joint_names)
    arrays = []
    for key in ('position', 'velocity', 'effort'):
        values = np.asarray(getattr(msg, key), dtype=float)
        if values.size != n * width:
            raise ReportError('ControlSamples %s has %d values for %d cycles x %d joints'
                              % (key, values.size, n, width))
        arrays.append(values.reshape(n, width)[:, order])
    return (stamp + np.asarray(msg.time, dtype=float),) + tuple(arrays)


def load_recording(path):
    """
    Read the stack's topics of an MCAP file (offline run or rosbag2 of the prototype).

    Parameters
    ----------
    path : str or pathlib.Path
        MCAP file.

    Returns
    -------
    Recording

    Raises
    ------
    ReportError
        No joint states in the file, or malformed messages.
    OSError
        File not readable.

    """
    rows = {key: [] for key in ('joint', 'desired', 'pose', 'imu', 'ee', 'tension', 'true')}
    samples = []
    rec = Recording(source=str(path))
    order = None
    sample_order = None
    estimated = []
    for topic, _, log_time, msg in read_messages(path):
        t = _stamp(msg, log_time)
        if topic_matches(topic, names.TOPIC_CONTROL_SAMPLES):
            if sample_order is None:
                sample_order = _joint_order(msg.joint_names)
            samples.append(_sample_rows(msg, t, sample_order))
        elif topic_matches(topic, names.TOPIC_JOINT_STATES):
            if order is None:
                order = _joint_order(msg.name)
            rows['joint'].append((t, [msg.position[k] for k in order],
                                  [msg.velocity[k] for k in order] if msg.velocity else
                                  [math.nan] * 8,
                                  [msg.effort[k] for k in order] if msg.effort else
                                  [math.nan] * 8))
        elif topic_matches(topic, names.TOPIC_CABLE_TRAJECTORY):
            traj_order = _joint_order(msg.joint_names)
            rec.trajectory_start = t
            points = msg.points
            rec.trajectory_t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                                         for p in points], dtype=float)
            rec.trajectory_positions = _array([[p.positions[k] for k in traj_order]
                                               for p in points], 8, 'cable trajectory')
            rec.trajectory_efforts = (_array([[p.effort[k] for k in traj_order]
                                              for p in points], 8, 'cable trajectory effort')
                                      if points and points[0].effort else _empty(8))
            for key in ('velocities', 'accelerations'):
                setattr(rec, 'trajectory_' + key,
                        _array([[getattr(p, key)[k] for k in traj_order] for p in points], 8,
                               'cable trajectory ' + key)
                        if points and len(getattr(points[0], key)) else _empty(8))
        elif topic_matches(topic, names.TOPIC_DESIRED_POSE):
            rows['desired'].append((t, _pose_row(msg.pose), msg.pose.phi))
        elif topic_matches(topic, TOPIC_SIM_TRUE_POSE):
            rows['true'].append((t, _pose_row(msg.pose), msg.pose.phi))
        elif topic_matches(topic, names.TOPIC_POSE):
            rows['pose'].append((t, _pose_row(msg.pose), msg.pose.phi, msg.residual_rms))
        elif topic_matches(topic, names.TOPIC_IMU):
            o = msg.orientation
            try:
                yaw = geometry.yaw_from_quaternion(o.x, o.y, o.z, o.w)
            except ModelInputError as error:
                raise ReportError('%s: %s message at t = %.6f s: %s'
                                  % (path, topic, t, error)) from None
            rows['imu'].append((t, yaw))
        elif topic_matches(topic, names.TOPIC_EE_ANGLE):
            rows['ee'].append((t, msg.measured, msg.desired, msg.error))
        elif topic_matches(topic, names.TOPIC_CABLE_TENSIONS):
            rows['tension'].append((t, list(msg.actuated), list(msg.physical)))
            estimated.append(bool(msg.estimated))
        elif topic_matches(topic, names.TOPIC_DIAGNOSTICS):
            for status in msg.status:
                values = {kv.key: kv.value for kv in status.values}
                values['_name'] = status.name
                rec.diagnostics.append((t, values))
        elif topic_matches(topic, names.TOPIC_GOAL_STATUS):
            rec.goal_statuses.append((t, msg.goal_id, msg.status, msg.reason, msg.message))
    if samples:
        # Every loop cycle (1 kHz); cycles without a valid measurement are left out.
        t, position, velocity, effort = (np.concatenate(parts) for parts in zip(*samples))
        valid = np.all(np.isfinite(position), axis=1)
        rec.joint_t, rec.joint_position = t[valid], position[valid]
        rec.joint_velocity, rec.joint_effort = velocity[valid], effort[valid]
        rec.joint_source = names.TOPIC_CONTROL_SAMPLES
    elif rows['joint']:
        j = rows['joint']
        rec.joint_t = np.array([r[0] for r in j])
        rec.joint_position = _array([r[1] for r in j], 8, 'joint position')
        rec.joint_velocity = _array([r[2] for r in j], 8, 'joint velocity')
        rec.joint_effort = _array([r[3] for r in j], 8, 'joint effort')
        rec.joint_source = names.TOPIC_JOINT_STATES
    if not len(rec.joint_t):
        raise ReportError('%s has no %s or %s messages with measurements: nothing to analyse'
                          % (path, names.TOPIC_CONTROL_SAMPLES, names.TOPIC_JOINT_STATES))
    if rows['desired']:
        rec.desired_t, rec.desired_pose, rec.desired_phi = _pose_series(rows['desired'],
                                                                        'desired pose')
    if rows['pose']:
        rec.pose_t, rec.pose, rec.pose_phi = _pose_series(rows['pose'], 'pose')
        rec.pose_residual = np.array([r[3] for r in rows['pose']])
    if rows['true']:
        rec.true_t, rec.true_pose, rec.true_phi = _pose_series(rows['true'], 'true pose')
    if rows['imu']:
        rec.imu_t = np.array([r[0] for r in rows['imu']])
        rec.imu_yaw = np.array([r[1] for r in rows['imu']])
    if rows['ee']:
        ee = np.array(rows['ee'], dtype=float)
        rec.ee_t, rec.ee_measured, rec.ee_desired, rec.ee_error = ee.T.copy()
    if rows['tension']:
        rec.tension_t = np.array([r[0] for r in rows['tension']])
        rec.tension_actuated = _array([r[1] for r in rows['tension']], 8, 'tensions')
        rec.tension_physical = _array([r[2] for r in rows['tension']], 12, 'tensions')
        rec.tension_estimated = any(estimated)
    return rec
