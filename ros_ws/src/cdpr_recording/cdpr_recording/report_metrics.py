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
Metrics of a recording over its motion (:func:`summarize`, :func:`true_errors`).

From a :class:`cdpr_recording.recording_reader.Recording`:

- desired cable lengths: the cable trajectory (points ``time_from_start``
  after ``header.stamp``, interpolated as the controller does,
  :func:`desired_lengths`), measured ones: every loop cycle of the control
  samples (the joint states of an older recording);
- Cartesian error: ``|p_FK - p_d|`` of the FK pose against the desired pose
  (interpolated at the FK stamps);
- rotation error: ``phi_IMU - phi_d`` wrapped to [-pi, pi), from the
  end-effector angle topic, or else from the IMU yaw and the desired pose's phi
  (:func:`rotation_error`);
- tensions: ground truth when recorded (``estimated = false``), otherwise
  estimated from the drive torques through Eq. (59)-(60) (flagged,
  :func:`tension_series`);
- overruns and loop timing: from the diagnostics, when reported;
- true errors of an offline run: the plant's true pose against the desired
  one (:func:`true_errors`).

Metrics are taken over the motion (:func:`motion_window`: trajectory start to
end). SI units; the summary's keys carry the unit.
"""

from cdpr_common import names
from cdpr_kinematics import drive_train
from cdpr_kinematics.geometry import wrap_angle
from cdpr_planning import waypoints
from cdpr_recording._message_dicts import TOPIC_SIM_TRUE_POSE
from cdpr_recording.recording_reader import ReportError
import numpy as np

__all__ = ['desired_lengths', 'in_window', 'motion_window', 'rotation_error', 'summarize',
           'tension_series', 'true_errors']


def motion_window(rec):
    """Return (start, end, t0) of the motion [s]: the trajectory, else the whole recording."""
    if rec.trajectory_start is not None and len(rec.trajectory_t):
        start = rec.trajectory_start + float(rec.trajectory_t[0])
        return start, rec.trajectory_start + float(rec.trajectory_t[-1]), rec.trajectory_start
    return float(rec.joint_t[0]), float(rec.joint_t[-1]), float(rec.joint_t[0])


def desired_lengths(rec, t):
    """
    Desired cable lengths at times ``t`` from the cable trajectory (clamped).

    The points are interpolated as the controller does: quintic Hermite on the
    lengths, rates and accelerations (:func:`cdpr_planning.waypoints.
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


def in_window(t, window):
    """Return the mask of the times ``t`` [s] within ``window`` (:func:`motion_window`)."""
    return (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)


def _last_diagnostic(rec, key):
    for _, values in reversed(rec.diagnostics):
        if key in values:
            try:
                return float(values[key])
            except ValueError:
                return None
    return None


def rotation_error(rec, window):
    """Return (times, measured, desired, error) [s, rad] over the window, or None."""
    if len(rec.ee_t):
        inside = in_window(rec.ee_t, window)
        return (rec.ee_t[inside], rec.ee_measured[inside], rec.ee_desired[inside],
                wrap_angle(rec.ee_error[inside]))
    if len(rec.imu_t) and len(rec.desired_t):
        inside = in_window(rec.imu_t, window)
        t = rec.imu_t[inside]
        # Unwrap before interpolating so that a jump by 2 pi is not averaged.
        desired = wrap_angle(np.interp(t, rec.desired_t, np.unwrap(rec.desired_phi)))
        measured = rec.imu_yaw[inside]
        return t, measured, desired, wrap_angle(measured - desired)
    return None


def tension_series(rec, window, params):
    """Return (times, actuated (T, 8), physical or None, source) over the window, or None."""
    if len(rec.tension_t):
        inside = in_window(rec.tension_t, window)
        source = 'estimated (recorded)' if rec.tension_estimated else 'ground truth'
        return (rec.tension_t[inside], rec.tension_actuated[inside],
                rec.tension_physical[inside], source)
    if params is None or len(rec.joint_t) < 3 or not np.all(np.isfinite(rec.joint_effort)):
        return None
    inside = in_window(rec.joint_t, window)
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
    window = motion_window(rec)
    out = {'source': rec.source, 'duration_s': window[1] - window[0],
           'samples_joint_states': int(np.sum(in_window(rec.joint_t, window))),
           'joint_source': rec.joint_source}
    inside = in_window(rec.joint_t, window)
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
    pose_in = in_window(rec.pose_t, window) if len(rec.pose_t) else np.zeros(0, dtype=bool)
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
    rotation = rotation_error(rec, window)
    if rotation is not None and len(rotation[0]):
        error = np.degrees(rotation[3])
        out.update(rotation_error_min_deg=float(np.min(error)),
                   rotation_error_max_deg=float(np.max(error)),
                   rotation_error_mean_deg=float(np.mean(error)))
    else:
        out.update(rotation_error_min_deg=None, rotation_error_max_deg=None,
                   rotation_error_mean_deg=None)
    tensions = tension_series(rec, window, params)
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
    window = motion_window(rec)
    inside = in_window(rec.true_t, window)
    t = rec.true_t[inside]
    ref = np.stack([np.interp(t, rec.desired_t, rec.desired_pose[:, k]) for k in range(3)],
                   axis=-1)
    # phi is unwrapped before it is interpolated (it may cross +-pi).
    phi_ref = np.interp(t, rec.desired_t, np.unwrap(rec.desired_phi))
    position = rec.true_pose[inside, :3] - ref
    phi = wrap_angle(rec.true_phi[inside] - phi_ref)
    return t - window[2], position, phi
