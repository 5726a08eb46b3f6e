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
Summary metrics and figures (like the paper's Figs. 8-10) of a recording.

Works from the recorded topics alone (names from :mod:`cdpr_kinematics.names`,
matched with or without a namespace), so the offline MCAP and a rosbag2 MCAP
recorded on the prototype are analysed the same way:

- desired cable lengths: the cable trajectory (``trajectory_msgs/JointTrajectory``,
  points ``time_from_start`` after ``header.stamp``, linear interpolation as
  the controller does), measured ones: every loop cycle of the control
  samples (``cdpr_msgs/ControlSamples``; the joint states of an older recording);
- Cartesian error: ``|p_FK - p_d|`` of the FK pose against the desired pose
  (interpolated at the FK stamps);
- rotation error: ``phi_IMU - phi_d`` wrapped to (-pi, pi], from the
  end-effector angle topic, or else from the IMU yaw and the desired pose's phi;
- tensions: ground truth when recorded (``estimated = false``), otherwise
  estimated from the drive torques through Eq. (59)-(60) (flagged);
- overruns and loop timing: from the diagnostics, when reported.

Metrics are taken over the motion (trajectory start to end). Times are header
stamps (log time where a stamp is zero). SI units in the summary dict (keys
carry the unit), mm and degrees in the printed text and the figures.
"""

import dataclasses
import json
import math
import pathlib

from cdpr_control._message_dicts import TOPIC_SIM_TRUE_POSE
from cdpr_control.mcap_recording import read_messages
from cdpr_control.offline_stack import PUBLISH_RATE
from cdpr_control.sim_imu import wrap_angle
from cdpr_kinematics import drive_train, geometry, names
from cdpr_kinematics.planning import waypoints
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

__all__ = ['Recording', 'ReportError', 'format_summary', 'load_recording', 'plot_report',
           'recording_from_run', 'summarize', 'yaw_from_quaternion', 'FIGURE_NAMES',
           'COMPARISON_FIGURE', 'plot_comparison', 'true_errors']

#: File names of the figures.
FIGURE_NAMES = ('fig8_cable_lengths.png', 'fig9_cartesian.png', 'fig10_rotation.png',
                'tensions.png')


class ReportError(ValueError):
    """A recording lacks what a metric needs, or is malformed."""


def yaw_from_quaternion(x, y, z, w):
    """
    Yaw (rotation about z, ZYX convention) of unit quaternions (x, y, z, w).

    Parameters
    ----------
    x, y, z, w : array_like, shape (...)
        Quaternion components.

    Returns
    -------
    ndarray, shape (...)
        Yaw [rad] in (-pi, pi].

    """
    x, y, z, w = (np.asarray(v, dtype=float) for v in (x, y, z, w))
    return wrap_angle(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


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
            rows['imu'].append((t, float(yaw_from_quaternion(o.x, o.y, o.z, o.w))))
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
        rec.desired_t = np.array([r[0] for r in rows['desired']])
        rec.desired_pose = _array([r[1] for r in rows['desired']], 5, 'desired pose')
        rec.desired_phi = np.array([r[2] for r in rows['desired']])
    if rows['pose']:
        rec.pose_t = np.array([r[0] for r in rows['pose']])
        rec.pose = _array([r[1] for r in rows['pose']], 5, 'pose')
        rec.pose_phi = np.array([r[2] for r in rows['pose']])
        rec.pose_residual = np.array([r[3] for r in rows['pose']])
    if rows['true']:
        rec.true_t = np.array([r[0] for r in rows['true']])
        rec.true_pose = _array([r[1] for r in rows['true']], 5, 'true pose')
        rec.true_phi = np.array([r[2] for r in rows['true']])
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


def recording_from_run(run):
    """
    Build the :class:`Recording` of an offline run, without writing and reading the MCAP.

    Holds the same values as ``load_recording`` of ``write_recording(run)``
    (a test checks that both give the same summary).
    """
    params = run.model_params
    rec = Recording(source='offline run (%s)' % run.trajectory.name)
    rec.joint_t = run.t.copy()
    rec.joint_position = run.lengths.copy()
    rec.joint_velocity = run.velocities.copy()
    rec.joint_effort = run.torques.copy()
    rec.joint_source = names.TOPIC_CONTROL_SAMPLES
    rec.trajectory_start = run.trajectory_start
    rec.trajectory_t = np.array(run.trajectory.t)
    rec.trajectory_positions = np.array(run.trajectory.lengths)
    rec.trajectory_velocities = np.array(run.trajectory.velocities)
    rec.trajectory_accelerations = np.array(run.trajectory.accelerations)
    rec.trajectory_efforts = np.array(run.trajectory.tensions)
    # The desired pose at the publish rate, as recorded (offline_stack.write_recording).
    every = max(1, int(round(run.info['control_rate'] / PUBLISH_RATE)))
    rec.desired_t = run.t[::every].copy()
    rec.desired_pose = run.reference_pose[::every].copy()
    rec.desired_phi = geometry.end_effector_angle(rec.desired_pose[:, 3],
                                                  rec.desired_pose[:, 4], params)
    rec.true_t = rec.desired_t.copy()
    rec.true_pose = run.true_pose[::every].copy()
    rec.true_phi = geometry.end_effector_angle(
        rec.true_pose[:, 3], rec.true_pose[:, 4],
        params if run.plant_params is None else run.plant_params)
    ok = np.isfinite(run.fk_rms)
    rec.pose_t = run.t[run.fk_index][ok]
    rec.pose = run.fk_pose[ok]
    rec.pose_phi = geometry.end_effector_angle(rec.pose[:, 3], rec.pose[:, 4], params)
    rec.pose_residual = run.fk_rms[ok]
    rec.imu_t = run.t[run.imu_index]
    rec.imu_yaw = run.imu_yaw.copy()
    rec.ee_t = rec.imu_t.copy()
    rec.ee_measured = rec.imu_yaw.copy()
    rec.ee_desired = wrap_angle(geometry.end_effector_angle(
        run.reference_pose[run.imu_index, 3], run.reference_pose[run.imu_index, 4], params))
    rec.ee_error = wrap_angle(rec.ee_measured - rec.ee_desired)
    rec.tension_t = run.t[run.tension_index]
    rec.tension_actuated = run.actuated_tensions.copy()
    rec.tension_physical = run.tensions.copy()
    rec.tension_estimated = False
    per_second = int(round(run.info['control_rate']))
    for k in range(0, len(run.t), per_second):
        rec.diagnostics.append((float(run.t[k]), {
            'overruns': str(int(run.info['overruns'])), 'compute_time_mean_us': '%.6g' % (np.mean(
                run.compute_time[:k + 1]) * 1e6),
            'compute_time_max_us': '%.6g' % (np.max(run.compute_time[:k + 1]) * 1e6),
            'real_time_factor': '%.6g' % run.info['real_time_factor']}))
    for status in run.goal_statuses:
        rec.goal_statuses.append((status[0], run.info.get('goal_id', ''), status[1],
                                  status[2], status[3]))
    return rec


def _window(rec):
    """(start, end, t0) of the motion [s]: the trajectory, else the whole recording."""
    if rec.trajectory_start is not None and len(rec.trajectory_t):
        start = rec.trajectory_start + float(rec.trajectory_t[0])
        return start, rec.trajectory_start + float(rec.trajectory_t[-1]), rec.trajectory_start
    return float(rec.joint_t[0]), float(rec.joint_t[-1]), float(rec.joint_t[0])


def desired_lengths(rec, t):
    """
    Desired cable lengths at times ``t`` from the cable trajectory (clamped).

    The points are interpolated as the controller does: quintic Hermite on the
    lengths, rates and accelerations (:func:`cdpr_kinematics.planning.waypoints.
    evaluate`; the planner sends a waypoint every 10 ms), linear where a recording
    carries no rates and accelerations.

    Parameters
    ----------
    rec : Recording
        The recording.
    t : ndarray, shape (N,)
        Times [s].

    Returns
    -------
    ndarray, shape (N, 8) or None
        [m]; None without a trajectory.

    """
    if rec.trajectory_start is None or not len(rec.trajectory_t):
        return None
    tt = rec.trajectory_start + rec.trajectory_t
    if rec.trajectory_velocities.shape == rec.trajectory_accelerations.shape == \
            rec.trajectory_positions.shape:
        return waypoints.evaluate(tt, rec.trajectory_positions, rec.trajectory_velocities,
                                  rec.trajectory_accelerations, t)[0]
    return np.stack([np.interp(t, tt, rec.trajectory_positions[:, k]) for k in range(8)],
                    axis=-1)


def _in(t, window):
    return (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)


def _last_diagnostic(rec, key):
    for _, values in reversed(rec.diagnostics):
        if key in values:
            try:
                return float(values[key])
            except ValueError:
                return None
    return None


def _rotation_error(rec, window):
    """Return (times, measured, desired, error) [s, rad] over the window, or None."""
    if len(rec.ee_t):
        inside = _in(rec.ee_t, window)
        return (rec.ee_t[inside], rec.ee_measured[inside], rec.ee_desired[inside],
                wrap_angle(rec.ee_error[inside]))
    if len(rec.imu_t) and len(rec.desired_t):
        inside = _in(rec.imu_t, window)
        t = rec.imu_t[inside]
        # Unwrap before interpolating so that a jump by 2 pi is not averaged.
        desired = wrap_angle(np.interp(t, rec.desired_t, np.unwrap(rec.desired_phi)))
        measured = rec.imu_yaw[inside]
        return t, measured, desired, wrap_angle(measured - desired)
    return None


def _tensions(rec, window, params):
    """Return (times, actuated (T, 8), physical or None, source) over the window, or None."""
    if len(rec.tension_t):
        inside = _in(rec.tension_t, window)
        source = 'estimated (recorded)' if rec.tension_estimated else 'ground truth'
        return (rec.tension_t[inside], rec.tension_actuated[inside],
                rec.tension_physical[inside], source)
    if params is None or len(rec.joint_t) < 3 or not np.all(np.isfinite(rec.joint_effort)):
        return None
    inside = _in(rec.joint_t, window)
    t = rec.joint_t
    accel = np.gradient(rec.joint_velocity, t, axis=0)
    estimate = drive_train.cable_tensions_from_torques(
        rec.joint_effort, rec.joint_velocity, accel, params)                 # Eq. (59)-(60)
    return t[inside], estimate[inside], None, 'estimated from drive torques (Eq. 59)'


def summarize(rec, params=None):
    """
    Summary metrics of a recording over its motion.

    Parameters
    ----------
    rec : Recording
        The recording.
    params : RobotParams, optional
        Model parameters, needed only to estimate tensions from torques.

    Returns
    -------
    dict
        JSON-ready; SI units in the key names (``_m``, ``_deg``, ``_n``, ``_s``),
        None where the recording lacks the data.

    """
    window = _window(rec)
    out = {'source': rec.source, 'duration_s': window[1] - window[0],
           'samples_joint_states': int(np.sum(_in(rec.joint_t, window))),
           'joint_source': rec.joint_source}
    inside = _in(rec.joint_t, window)
    desired = desired_lengths(rec, rec.joint_t[inside])
    if desired is not None and np.any(inside):
        error = rec.joint_position[inside] - desired
        per_cable = np.max(np.abs(error), axis=0)
        out['max_cable_length_error_m'] = float(np.max(per_cable))
        out['max_cable_length_error_per_cable_m'] = dict(
            zip(names.JOINT_NAMES, (float(v) for v in per_cable)))
        out['rms_cable_length_error_m'] = float(np.sqrt(np.mean(error ** 2)))
    else:
        out['max_cable_length_error_m'] = None
    pose_in = _in(rec.pose_t, window) if len(rec.pose_t) else np.zeros(0, dtype=bool)
    if len(rec.desired_t) and np.any(pose_in):
        t = rec.pose_t[pose_in]
        ref = np.stack([np.interp(t, rec.desired_t, rec.desired_pose[:, k])
                        for k in range(3)], axis=-1)
        distance = np.linalg.norm(rec.pose[pose_in, :3] - ref, axis=-1)
        out['cartesian_error_mean_m'] = float(np.mean(distance))
        out['cartesian_error_max_m'] = float(np.max(distance))
        out['fk_residual_rms_max_m'] = float(np.max(rec.pose_residual[pose_in]))
    else:
        out['cartesian_error_mean_m'] = out['cartesian_error_max_m'] = None
    rotation = _rotation_error(rec, window)
    if rotation is not None and len(rotation[0]):
        error = np.degrees(rotation[3])
        out.update(rotation_error_min_deg=float(np.min(error)),
                   rotation_error_max_deg=float(np.max(error)),
                   rotation_error_mean_deg=float(np.mean(error)))
    else:
        out.update(rotation_error_min_deg=None, rotation_error_max_deg=None,
                   rotation_error_mean_deg=None)
    tensions = _tensions(rec, window, params)
    if tensions is not None and len(tensions[0]):
        out['tension_min_n'] = float(np.min(tensions[1]))
        out['tension_max_n'] = float(np.max(tensions[1]))
        out['physical_tension_min_n'] = (None if tensions[2] is None
                                         else float(np.min(tensions[2])))
        out['tension_source'] = tensions[3]
    else:
        out.update(tension_min_n=None, tension_max_n=None, physical_tension_min_n=None,
                   tension_source=None)
    overruns = _last_diagnostic(rec, 'overruns')
    out['overruns'] = None if overruns is None else int(overruns)
    for key in ('compute_time_mean_us', 'compute_time_max_us', 'real_time_factor'):
        out[key] = _last_diagnostic(rec, key)
    out['goal_statuses'] = [{'t_s': s[0], 'goal_id': s[1], 'status': s[2], 'reason': s[3],
                             'message': s[4]} for s in rec.goal_statuses]
    return out


def _mm(value):
    return 'n/a' if value is None else '%.3f mm' % (value * 1e3)


def format_summary(summary):
    """Human-readable text of a :func:`summarize` dict (mm, degrees, N)."""
    def deg(key):
        value = summary.get(key)
        return 'n/a' if value is None else '%+.3f deg' % value

    def newton(key):
        value = summary.get(key)
        return 'n/a' if value is None else '%.2f N' % value

    lines = [
        'source:                       %s' % summary.get('source', ''),
        'motion duration:              %.3f s' % summary['duration_s'],
        'max cable-length error:       %s   (prototype, paper: 1.26 mm)'
        % _mm(summary.get('max_cable_length_error_m')),
        'Cartesian error (FK) mean/max: %s / %s   (paper: 0.35 / 0.99 mm)'
        % (_mm(summary.get('cartesian_error_mean_m')), _mm(summary.get('cartesian_error_max_m'))),
        'rotation error min/max/mean:  %s / %s / %s   (paper: -2.05 / 2.81 / 0.54 deg)'
        % (deg('rotation_error_min_deg'), deg('rotation_error_max_deg'),
           deg('rotation_error_mean_deg')),
        'tension min/max (actuated):   %s / %s   [%s]'
        % (newton('tension_min_n'), newton('tension_max_n'), summary.get('tension_source')),
    ]
    if summary.get('overruns') is not None:
        text = 'overruns:                     %d' % summary['overruns']
        if summary.get('compute_time_mean_us') is not None:
            text += ('   (controller compute time mean %.1f us, max %.1f us)'
                     % (summary['compute_time_mean_us'], summary['compute_time_max_us']))
        lines.append(text)
    return '\n'.join(lines)


def _figure(rows, height=6.5):
    figure = Figure(figsize=(9.0, height), dpi=110, constrained_layout=True)
    FigureCanvasAgg(figure)
    return figure


def _save(figure, path):
    figure.savefig(str(path))
    return path


def plot_report(rec, out_dir, params=None):
    """
    Write the figures of a recording as PNG files into ``out_dir``.

    fig8_cable_lengths.png (a: desired lengths of the 8 cables; b: their errors),
    fig9_cartesian.png (a: desired vs FK trajectory in 3-D; b: the error),
    fig10_rotation.png (a: desired vs measured phi; b: the error),
    tensions.png (actuated tensions with the bounds, if any tensions are known).

    Returns
    -------
    list of pathlib.Path
        The files written (figures without data are skipped).

    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    window = _window(rec)
    t0 = window[2]
    written = []
    inside = _in(rec.joint_t, window)
    t = rec.joint_t[inside]
    desired = desired_lengths(rec, t)
    if desired is not None and len(t):
        figure = _figure(2)
        top, bottom = figure.subplots(2, 1, sharex=True)
        error = (rec.joint_position[inside] - desired) * 1e3
        for k, name in enumerate(names.JOINT_NAMES):
            top.plot(t - t0, desired[:, k], label=name, linewidth=1.2)
            bottom.plot(t - t0, error[:, k], label=name, linewidth=0.9)
        top.set_ylabel('desired cable length [m]')
        top.set_title('(a) desired cable lengths (IK of the trajectory)')
        top.legend(ncol=4, fontsize=8, loc='best')
        bottom.set_ylabel('length error [mm]')
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_title('(b) cable-length error, measured - desired (max |e| = %.3f mm)'
                         % np.max(np.abs(error)))
        bottom.axhline(0.0, color='black', linewidth=0.5)
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
        written.append(_save(figure, out_dir / FIGURE_NAMES[0]))
    pose_in = _in(rec.pose_t, window) if len(rec.pose_t) else np.zeros(0, dtype=bool)
    if len(rec.desired_t) and np.any(pose_in):
        tp = rec.pose_t[pose_in]
        ref = np.stack([np.interp(tp, rec.desired_t, rec.desired_pose[:, k])
                        for k in range(3)], axis=-1)
        fk = rec.pose[pose_in, :3]
        figure = Figure(figsize=(9.0, 8.0), dpi=110, constrained_layout=True)
        FigureCanvasAgg(figure)
        grid = figure.add_gridspec(2, 1, height_ratios=(1.3, 1.0))
        axis3d = figure.add_subplot(grid[0], projection='3d')
        desired_in = _in(rec.desired_t, window)
        axis3d.plot(rec.desired_pose[desired_in, 0] * 1e3, rec.desired_pose[desired_in, 1] * 1e3,
                    rec.desired_pose[desired_in, 2] * 1e3, label='desired', linewidth=2.0)
        axis3d.plot(fk[:, 0] * 1e3, fk[:, 1] * 1e3, fk[:, 2] * 1e3, '--',
                    label='forward kinematics of the measured lengths', linewidth=1.2)
        axis3d.set_xlabel('x [mm]')
        axis3d.set_ylabel('y [mm]')
        axis3d.set_zlabel('z [mm]')
        axis3d.set_title('(a) desired and calculated (FK) trajectory of P')
        axis3d.legend(fontsize=8, loc='upper left')
        bottom = figure.add_subplot(grid[1])
        error = (fk - ref) * 1e3
        for k, label in enumerate(('x', 'y', 'z')):
            bottom.plot(tp - t0, error[:, k], label='e_%s' % label, linewidth=0.9)
        distance = np.linalg.norm(error, axis=-1)
        bottom.plot(tp - t0, distance, color='black', label='|e|', linewidth=1.2)
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_ylabel('position error [mm]')
        bottom.set_title('(b) Cartesian error FK - desired (mean %.3f mm, max %.3f mm)'
                         % (np.mean(distance), np.max(distance)))
        bottom.grid(True, alpha=0.3)
        bottom.legend(ncol=4, fontsize=8)
        written.append(_save(figure, out_dir / FIGURE_NAMES[1]))
    rotation = _rotation_error(rec, window)
    if rotation is not None and len(rotation[0]):
        tr, measured, desired_phi, error = rotation
        figure = _figure(2)
        top, bottom = figure.subplots(2, 1, sharex=True)
        top.plot(tr - t0, np.degrees(desired_phi), label='desired (Eq. 6)', linewidth=2.0)
        top.plot(tr - t0, np.degrees(measured), '--', label='measured (IMU)', linewidth=1.0)
        top.set_ylabel('end-effector angle phi [deg]')
        top.set_title('(a) rotation angle of the end-effector')
        top.legend(fontsize=8)
        bottom.plot(tr - t0, np.degrees(error), linewidth=0.9)
        bottom.axhline(0.0, color='black', linewidth=0.5)
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_ylabel('rotation error [deg]')
        bottom.set_title('(b) rotation error, measured - desired (min %.2f, max %.2f, '
                         'mean %.2f deg)' % (np.degrees(np.min(error)),
                                             np.degrees(np.max(error)),
                                             np.degrees(np.mean(error))))
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
        written.append(_save(figure, out_dir / FIGURE_NAMES[2]))
    tensions = _tensions(rec, window, params)
    if tensions is not None and len(tensions[0]):
        tt, actuated, _, source = tensions
        figure = _figure(1, height=4.5)
        axis = figure.subplots(1, 1)
        planned = None
        if rec.trajectory_start is not None and len(rec.trajectory_efforts):
            times = rec.trajectory_start + rec.trajectory_t
            planned = np.stack([np.interp(tt, times, rec.trajectory_efforts[:, k])
                                for k in range(8)], axis=-1)
        for k, name in enumerate(names.JOINT_NAMES):
            line = axis.plot(tt - t0, actuated[:, k], label=name, linewidth=1.0)[0]
            if planned is not None:
                axis.plot(tt - t0, planned[:, k], ':', color=line.get_color(), linewidth=1.0,
                          label='feedforward (planned), dotted' if k == 0 else None)
        top = float(np.nanmax(actuated)) if planned is None else float(
            max(np.nanmax(actuated), np.nanmax(planned)))
        low = min(0.0, float(np.nanmin(actuated)))
        axis.set_ylim(low - 0.5, 1.15 * top + 0.5)
        if params is not None:
            f_min, f_max = float(np.min(params.f_min)), float(np.max(params.f_max))
            axis.axhline(f_min, color='red', linestyle='-.', label='f_min = %g N' % f_min)
            if f_max <= 1.15 * top + 0.5:
                axis.axhline(f_max, color='red', linestyle='--', label='f_max = %g N' % f_max)
            else:
                axis.text(0.01, 0.97, 'f_max = %g N (above the plot)' % f_max,
                          transform=axis.transAxes, fontsize=8, va='top', color='red')
        axis.set_xlabel('time since trajectory start [s]')
        axis.set_ylabel('actuated cable tension f_c [N]')
        axis.set_title('cable tensions (%s; pairs summed, Eq. 33)' % source)
        axis.grid(True, alpha=0.3)
        axis.legend(ncol=4, fontsize=8, loc='upper right')
        written.append(_save(figure, out_dir / FIGURE_NAMES[3]))
    return written


def write_summary_json(summary, path):
    """Write a summary dict as JSON (UTF-8, indented); return the path."""
    path = pathlib.Path(path)
    path.write_text(json.dumps(summary, indent=2, sort_keys=True) + '\n', encoding='utf-8')
    return path


#: File name of the comparison figure (:func:`plot_comparison`).
COMPARISON_FIGURE = 'fig_compare_true_error.png'


def true_errors(rec):
    """
    Return the true errors of the platform over the motion of an offline recording.

    Parameters
    ----------
    rec : Recording
        A recording with the plant's true pose (``cdpr/sim/true_pose``) and the
        desired pose.

    Returns
    -------
    t : ndarray, shape (R,)
        Time since the trajectory start [s].
    position : ndarray, shape (R, 3)
        p_true - p_ref [m].
    phi : ndarray, shape (R,)
        phi_true - phi_ref (Eq. 6), wrapped [rad].

    Raises
    ------
    ReportError
        No true pose or no desired pose in the recording (not an offline run).

    """
    if not len(rec.true_t) or not len(rec.desired_t):
        raise ReportError('%s has no %s and %s: the true errors need an offline recording '
                          '(cdpr sim)' % (rec.source or 'the recording', TOPIC_SIM_TRUE_POSE,
                                          names.TOPIC_DESIRED_POSE))
    window = _window(rec)
    inside = _in(rec.true_t, window)
    t = rec.true_t[inside]
    ref = np.stack([np.interp(t, rec.desired_t, rec.desired_pose[:, k]) for k in range(3)],
                   axis=-1)
    # phi is unwrapped before it is interpolated (it may cross +-pi).
    phi_ref = np.interp(t, rec.desired_t, np.unwrap(rec.desired_phi))
    position = rec.true_pose[inside, :3] - ref
    phi = wrap_angle(rec.true_phi[inside] - phi_ref)
    return t - window[2], position, phi


def plot_comparison(recordings, labels, path):
    """
    Draw the true Cartesian and rotation errors of several runs on the same axes.

    As Figs. 9(b) and 10(b) (:func:`plot_report`), but with the plant's TRUE pose
    instead of FK and IMU: (a) |p_true - p_ref|, (b) its components, (c)
    phi_true - phi_ref, one colour per run (e.g. before and after calibration).

    Parameters
    ----------
    recordings : sequence of Recording
        Offline recordings (``cdpr sim``).
    labels : sequence of str
        Legend label per recording.
    path : str or pathlib.Path
        PNG file to write.

    Returns
    -------
    path : pathlib.Path
        The file written.
    stats : list of dict
        Per recording: ``label``, ``position_error_max_m``,
        ``position_error_mean_m``, ``phi_error_max_abs_rad``.

    """
    if len(recordings) != len(labels):
        raise ReportError('plot_comparison: %d recordings but %d labels'
                          % (len(recordings), len(labels)))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure = Figure(figsize=(9.0, 9.0), dpi=110, constrained_layout=True)
    FigureCanvasAgg(figure)
    top, middle, bottom = figure.subplots(3, 1, sharex=True)
    stats = []
    colours = ['C0', 'C3', 'C2', 'C1', 'C4', 'C5']
    for n, (rec, label) in enumerate(zip(recordings, labels)):
        t, position, phi = true_errors(rec)
        colour = colours[n % len(colours)]
        distance = np.linalg.norm(position, axis=-1) * 1e3
        stats.append({'label': label, 'position_error_max_m': float(np.max(distance) * 1e-3),
                      'position_error_mean_m': float(np.mean(distance) * 1e-3),
                      'phi_error_max_abs_rad': float(np.max(np.abs(phi)))})
        top.plot(t, distance, color=colour, linewidth=1.2,
                 label='%s (mean %.3f mm, max %.3f mm)' % (label, np.mean(distance),
                                                           np.max(distance)))
        for k, (axis_name, style) in enumerate((('x', '-'), ('y', '--'), ('z', ':'))):
            middle.plot(t, position[:, k] * 1e3, style, color=colour, linewidth=0.9,
                        label='%s e_%s' % (label, axis_name))
        bottom.plot(t, np.degrees(phi), color=colour, linewidth=0.9,
                    label='%s (max |e| %.3f deg)' % (label, np.degrees(np.max(np.abs(phi)))))
    top.set_ylabel('|p_true - p_ref| [mm]')
    top.set_title('(a) true Cartesian position error of P')
    middle.set_ylabel('position error [mm]')
    middle.set_title('(b) its components (solid x, dashed y, dotted z)')
    bottom.set_ylabel('rotation error [deg]')
    bottom.set_xlabel('time since trajectory start [s]')
    bottom.set_title('(c) true end-effector angle error phi_true - phi_ref (Eq. 6)')
    for axis in (top, middle, bottom):
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7, ncol=2 if axis is middle else 1, loc='upper right')
    middle.axhline(0.0, color='black', linewidth=0.5)
    bottom.axhline(0.0, color='black', linewidth=0.5)
    return _save(figure, path), stats
