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
Conversions between the controller core's arrays and ROS messages.

Used by the controller node. Message modules are imported inside the
functions (this module imports without ROS); every float field gets a Python
``float`` and fixed arrays exactly their declared length.

The cable trajectory travels as ``trajectory_msgs/JointTrajectory``: joint
names ``names.JOINT_NAMES``, positions [m], velocities [m/s], accelerations
[m/s^2], effort = feedforward cable tension [N], as waypoints (every 10 ms and
the end) that are interpolated back to the control rate
(:mod:`cdpr_planning.waypoints`).
"""

import array
import dataclasses

from cdpr_common import controller_status, names
from cdpr_common.kinematics_conversions import (doubles, duration_seconds, header,
                                                MessageConversionError)
from cdpr_planning import waypoints
import numpy as np


@dataclasses.dataclass(frozen=True, eq=False)
class ReceivedTrajectory:
    """
    A cable trajectory as it arrives from the planner.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time from start [s], uniform at ``rate``.
    lengths, velocities, accelerations : ndarray, shape (N, 8)
        Desired cable lengths [m], rates [m/s], accelerations [m/s^2].
    tensions : ndarray, shape (N, 8)
        Feedforward actuated cable tensions [N].
    rate : float
        Sample rate [Hz].

    """

    t: np.ndarray
    lengths: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    tensions: np.ndarray
    rate: float


@dataclasses.dataclass(frozen=True, eq=False)
class TrajectoryWaypoints:
    """
    The points of a JointTrajectory, in the stack's joint order (names.JOINT_NAMES).

    Attributes
    ----------
    t : ndarray, shape (M,)
        time_from_start of the points [s].
    positions, velocities, accelerations : ndarray, shape (M, 8)
        Cable lengths [m], rates [m/s], accelerations [m/s^2].
    effort : ndarray, shape (M, 8)
        Feedforward cable tensions [N].

    """

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    effort: np.ndarray


def trajectory_waypoints(msg):
    """
    Return the :class:`TrajectoryWaypoints` of a JointTrajectory (no interpolation).

    Joints are matched by name; every point must carry all four arrays of
    length 8 and finite values.

    Raises
    ------
    MessageConversionError
        Missing joints, wrong array lengths, non-finite values, no points.

    """
    joint_names = list(msg.joint_names)
    try:
        index = [joint_names.index(joint) for joint in names.JOINT_NAMES]
    except ValueError:
        missing = sorted(set(names.JOINT_NAMES) - set(joint_names))
        raise MessageConversionError('JointTrajectory lacks joints %s'
                                     % ', '.join(missing)) from None
    n = len(msg.points)
    if n < 1:
        raise MessageConversionError('JointTrajectory has no points')
    width = len(joint_names)
    arrays = {key: np.empty((n, width)) for key in
              ('positions', 'velocities', 'accelerations', 'effort')}
    t = np.empty(n)
    for k, point in enumerate(msg.points):
        for key, rows in arrays.items():
            values = getattr(point, key)
            if len(values) != width:
                raise MessageConversionError(
                    'JointTrajectory point %d has %d %s for %d joints (all four arrays '
                    'are required: positions, velocities, accelerations, effort)'
                    % (k, len(values), key, width))
            rows[k] = values
        t[k] = duration_seconds(point.time_from_start)
    for key, rows in arrays.items():
        if not np.all(np.isfinite(rows)):
            raise MessageConversionError('JointTrajectory %s contain non-finite values' % key)
    return TrajectoryWaypoints(t, *(arrays[key][:, index] for key in
                                    ('positions', 'velocities', 'accelerations', 'effort')))


def received_from_waypoints(points, rate=1000.0):
    """
    Return the :class:`ReceivedTrajectory` of waypoints, at the control rate.

    Point times start at 0 s, increase and lie on the control-rate grid
    (k / rate); waypoints (the planner sends one every 10 ms) are interpolated
    back to the control rate (:func:`cdpr_planning.waypoints.resample`:
    quintic Hermite on the lengths, rates and accelerations).

    Raises
    ------
    MessageConversionError
        A wrong time base.

    """
    try:
        samples = waypoints.resample(points.t, points.positions, points.velocities,
                                     points.accelerations, points.effort, rate)
    except waypoints.WaypointError as error:
        raise MessageConversionError('JointTrajectory points: %s' % error) from None
    return ReceivedTrajectory(*samples, float(rate))


def trajectory_from_msg(msg, rate=1000.0):
    """Return the :class:`ReceivedTrajectory` of a JointTrajectory, at the control rate."""
    return received_from_waypoints(trajectory_waypoints(msg), rate)


def _bytes(values):
    """Return an ``array.array('B')`` of an array of small non-negative integers."""
    out = array.array('B')
    out.frombytes(np.ascontiguousarray(values, dtype=np.uint8).tobytes())
    return out


def control_samples_msg(stamp, batch, period, out=None):
    """
    Return a ``cdpr_msgs/ControlSamples`` of a batch of loop cycles.

    Parameters
    ----------
    stamp : builtin_interfaces/Time
        Time of the first cycle of the batch, on the node clock.
    batch : cdpr_control.sample_ring.SampleBatch
        The cycles (n rows); its ``time`` is on the loop clock [s].
    period : float
        Nominal loop period [s].
    out : ControlSamples, optional
        A message made by this function before, filled again (cheaper at 100 Hz).

    """
    if out is None:
        from cdpr_msgs.msg import ControlSamples
        out = ControlSamples(header=header(stamp, ''), joint_names=list(names.JOINT_NAMES))
    else:
        out.header.stamp = stamp
    msg = out
    msg.first_cycle = int(batch.first_cycle)
    msg.dropped = min(int(batch.dropped), 0xFFFFFFFF)
    msg.period = float(period)
    msg.time = doubles(batch.time - batch.time[0])
    msg.lateness = doubles(batch.lateness)
    msg.position = doubles(batch.position)
    msg.velocity = doubles(batch.velocity)
    msg.effort = doubles(batch.effort)
    msg.command = doubles(batch.command)
    msg.reference = doubles(batch.reference)
    msg.mode = _bytes(batch.mode)
    msg.state = _bytes(batch.state)
    return msg


def controller_status_msg(stamp, controller, refusal=None):
    """
    Return the ``cdpr_msgs/ControllerStatus`` of a controller.

    Parameters
    ----------
    stamp : builtin_interfaces/Time
        Time of the report (node clock).
    controller : JointSpaceController
        Its ``state``, ``fault``, ``stop_latched``, ``progress`` and last ``events``
        entry (the enums' values are the message's constants,
        :mod:`cdpr_common.controller_status`).
    refusal : tuple (TrajectoryRefusal, str, int) or None
        The last refused trajectory: why, the controller's text, and its header
        stamp [ns]; None if none was refused.

    """
    from builtin_interfaces.msg import Time
    from cdpr_msgs.msg import ControllerStatus
    report = controller_status.report_of(controller, refusal)   # the one reading rule
    sec, nanosec = divmod(report.refused_stamp_ns, 1_000_000_000)
    return ControllerStatus(
        header=header(stamp, ''), state=int(report.state), fault=int(report.fault),
        stop_latched=report.stop_latched, progress=report.progress,
        last_event=int(report.last_event), last_event_message=report.last_event_message,
        last_event_cable=report.last_event_cable, refusal=report.refusal,
        refusal_message=report.refusal_message,
        refused_stamp=Time(sec=sec, nanosec=nanosec))


def key_samples(n, decimation):
    """Return the indices of the samples with an FK pose: every ``decimation``-th, the last."""
    return np.array(sorted(set(range(0, n, int(decimation))) | {n - 1}), dtype=int)


def cable_trajectory_from_received(received, pose_of_lengths, decimation=10):
    """
    Build the controller's CableTrajectory from a received trajectory.

    The JointTrajectory carries cable space only; the controller also needs
    the pose along the motion (for the gravity-holding torques of a stop or a
    fault). It is recovered by forward kinematics of every ``decimation``-th
    sample (and the last), linearly interpolated in between; rates and
    accelerations of the pose by finite differences (``numpy.gradient``).
    At 1 kHz and 10 the pose error of the interpolation is far below the FK
    resolution that matters for holding torques.

    Parameters
    ----------
    received : ReceivedTrajectory
        The message contents.
    pose_of_lengths : callable
        ``pose_of_lengths(lengths (8,)) -> pose (5,)`` (forward kinematics).
    decimation : int
        FK every ``decimation`` samples (>= 1).

    Returns
    -------
    CableTrajectory

    """
    from cdpr_planning.cable_trajectory import CableTrajectory
    n = received.t.shape[0]
    if int(decimation) < 1:
        raise MessageConversionError('decimation must be >= 1, got %r' % (decimation,))
    keys = key_samples(n, decimation)
    poses = np.array([pose_of_lengths(received.lengths[k]) for k in keys], dtype=float)
    q = np.stack([np.interp(received.t, received.t[keys], poses[:, j]) for j in range(5)],
                 axis=1)
    if n > 1:
        qd = np.gradient(q, received.t, axis=0)
        qdd = np.gradient(qd, received.t, axis=0)
    else:
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
    return CableTrajectory(
        t=received.t, q=q, qd=qd, qdd=qdd, lengths=received.lengths,
        velocities=received.velocities, accelerations=received.accelerations,
        tensions=received.tensions, tension_feasible=np.ones(n, dtype=bool),
        tension_margin=np.zeros(n), rate=received.rate, name='received')
