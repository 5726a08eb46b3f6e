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
An offline run in memory as the recording that reading its MCAP gives.

:func:`recording_from_run` builds the
:class:`~cdpr_recording.recording_reader.Recording` of a run, for the summary and
the figures of ``cdpr sim`` without writing and reading the file.
"""

from cdpr_common import names
from cdpr_kinematics import geometry
from cdpr_recording.recording_reader import Recording
from cdpr_simulation.offline_stack import PUBLISH_RATE
import numpy as np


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
    rec.ee_desired = geometry.wrap_angle(geometry.end_effector_angle(
        run.reference_pose[run.imu_index, 3], run.reference_pose[run.imu_index, 4], params))
    rec.ee_error = geometry.wrap_angle(rec.ee_measured - rec.ee_desired)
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
