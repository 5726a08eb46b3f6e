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
Admission of a received cable trajectory: can the robot follow it at all.

The controller takes its motions from a topic (``cdpr/cable_trajectory``), and
anything may be published there: a planner's checked motion, but also a file
with a typo or a hand-made message whose lengths jump by 5 mm between two
points. The quintic interpolation of the waypoints turns such a jump into a
smooth but violent motion (tens of m/s^2 of the platform) that the PID would
follow as far as the torque limits allow. So before a motion is loaded the
controller checks it with the robot's own criteria, independently of whoever
planned it (the planner applies the same ones, :mod:`cdpr_planning.goal_check`):

1. every cable length within [l_min, l_max] (the cable limits of robot.yaml);
2. every feedforward tension (the message's effort) within
   [f_min - tol, f_max + tol], the band of the controller's tension guard
   (``limits.tension_tolerance``): a motion the guard would fault on is refused
   before it starts;
3. the pose along the motion (forward kinematics at the key samples) in the
   dynamic feasible workspace (Eq. 63: for the pose's velocity and acceleration,
   tensions within [f_min, f_max + tol] exist, no collision), with the velocity and
   acceleration of the pose by central differences over the key samples (10 ms
   apart: smooth, unlike differences of the interpolated 1 kHz poses);
4. the 8 lengths consistent with one pose at the key samples:
   |l - IK(FK(l))| <= :data:`LENGTH_CONSISTENCY` (Eq. 1 of the FK pose). 8 lengths
   for 5 degrees of freedom: 3 components of a length error cannot come from any
   pose, and the PID would pull the cables against each other over them.

A refusal raises :class:`TrajectoryAdmissionError` (a ``ValueError``) that names
the check, the cable or pose and the time; the controller node reports it on
/diagnostics (refusal DOES_NOT_FIT) and the planner aborts the goal. Nothing moves.
"""

from cdpr_kinematics.inverse_kinematics import cable_lengths
from cdpr_kinematics.workspace import trajectory_feasibility
from cdpr_kinematics.workspace.reasons import Reason
import numpy as np


#: Largest distance of a received length from the lengths of its FK pose [m]. The
#: planner's motions are exact (IK of the same model): 0.5 um here.
LENGTH_CONSISTENCY = 1.0e-3


class TrajectoryAdmissionError(ValueError):
    """A received trajectory leaves the cable limits, the tension band or the workspace."""


def check_limits(received, params, tension_tolerance):
    """
    Refuse cable lengths and feedforward tensions outside their limits (checks 1, 2).

    Parameters
    ----------
    received : ReceivedTrajectory
        The message's motion at the control rate (``t``, ``lengths``, ``tensions``).
    params : RobotParams
        The controller's model (cable and tension limits).
    tension_tolerance : float
        Band of the tension guard beyond [f_min, f_max] [N].

    Raises
    ------
    TrajectoryAdmissionError
        The first sample and cable outside its limits, named.

    """
    t = received.t
    lengths = received.lengths
    outside = (lengths < params.l_min) | (lengths > params.l_max)
    if outside.any():
        k, j = np.argwhere(outside)[0]
        raise TrajectoryAdmissionError(
            'cable %d length %.4f m at t = %.3f s outside [%.3f, %.3f] m'
            % (j, lengths[k, j], t[k], params.l_min[j], params.l_max[j]))
    tensions = received.tensions
    low = params.f_min - tension_tolerance
    high = params.f_max + tension_tolerance
    outside = (tensions < low) | (tensions > high)
    if outside.any():
        k, j = np.argwhere(outside)[0]
        raise TrajectoryAdmissionError(
            'feedforward tension %.2f N of cable %d at t = %.3f s outside the tension '
            "guard's band [%.1f, %.1f] N" % (tensions[k, j], j, t[k], low[j], high[j]))


def check_workspace(trajectory, params, tension_tolerance, keys):
    """
    Refuse lengths that fit no pose, and poses outside the workspace (checks 4, 3).

    Parameters
    ----------
    trajectory : CableTrajectory
        The received motion with the pose along it (forward kinematics).
    params : RobotParams
        The controller's model.
    tension_tolerance : float
        Band of the tension guard beyond f_max [N].
    keys : array_like of int
        Indices of the samples whose pose is exact (forward kinematics).

    Raises
    ------
    TrajectoryAdmissionError
        The first key sample whose lengths fit no pose, or outside the workspace
        (with its pose, acceleration and reason).

    """
    t = trajectory.t
    keys = np.asarray(keys, dtype=int)
    q = trajectory.q[keys]
    residual = np.abs(cable_lengths(q, params) - trajectory.lengths[keys])
    if residual.max() > LENGTH_CONSISTENCY:
        k, j = np.unravel_index(int(np.argmax(residual)), residual.shape)
        raise TrajectoryAdmissionError(
            'the 8 lengths at t = %.3f s fit no pose: cable %d is %.2f mm from the lengths '
            'of the nearest pose (allowed %.2f mm)'
            % (t[keys[k]], j, 1e3 * residual[k, j], 1e3 * LENGTH_CONSISTENCY))
    if len(keys) >= 3:
        qd = np.gradient(q, t[keys], axis=0)
        qdd = np.gradient(qd, t[keys], axis=0)
    else:                      # a hold: at most two points, no motion to differentiate
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
    batch = trajectory_feasibility(q, qd, qdd, params, f_max=params.f_max + tension_tolerance,
                                   with_margin=False)
    if not batch.feasible.all():
        k = int(np.argmin(batch.feasible))
        raise TrajectoryAdmissionError(
            'pose %s at t = %.3f s (acceleration %s) is outside the dynamic feasible '
            'workspace: %s' % (np.round(q[k], 4).tolist(), t[keys[k]],
                               np.round(qdd[k], 2).tolist(),
                               Reason(int(batch.reason[k])).describe()))
