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
Conversions between the kinematics cores' arrays and ROS messages.

Used by the nodes and by the planning and control conversions. Message modules
are imported inside the functions, so that this module imports without ROS and always binds the
message classes currently installed (rclpy's or the test harness's).

Every float field gets a Python ``float`` (``ROS_PYTHON_CHECK_FIELDS=1``
rejects numpy scalars and ints in float64 fields); fixed arrays get lists of
floats of the declared length.
"""

import array
import math

from cdpr_common import names
from cdpr_common.visualization import yaw_quaternion
import numpy as np


class MessageConversionError(ValueError):
    """A message does not carry what the stack needs (names, lengths, finite values)."""


def floats(values):
    """Return a list of Python floats of an array-like (rclpy-safe)."""
    return [float(v) for v in np.asarray(values, dtype=float).ravel()]


def duration_parts(seconds):
    """
    Return ``(sec, nanosec)`` of a duration of ``seconds`` (>= 0), to the nearest ns.

    The one rounding rule of every Duration the stack writes: the nodes' messages
    (:func:`duration_msg`) and the offline recording's dicts
    (:func:`cdpr_recording._message_dicts.duration_dict`).
    """
    seconds = float(seconds)
    if not math.isfinite(seconds) or seconds < 0.0:
        raise MessageConversionError('duration must be finite and >= 0 s, got %r' % seconds)
    return divmod(int(round(seconds * 1e9)), 1_000_000_000)


def duration_msg(seconds):
    """Return a ``builtin_interfaces/Duration`` of ``seconds`` (>= 0)."""
    from builtin_interfaces.msg import Duration
    sec, nanosec = duration_parts(seconds)
    return Duration(sec=sec, nanosec=nanosec)


def duration_seconds(msg):
    """Return the seconds [s] of a ``builtin_interfaces/Duration`` or ``Time``."""
    return float(msg.sec) + 1e-9 * float(msg.nanosec)


def header(stamp, frame_id=names.FRAME_BASE):
    """Return a ``std_msgs/Header`` with ``stamp`` (builtin_interfaces/Time) and frame."""
    from std_msgs.msg import Header
    return Header(stamp=stamp, frame_id=str(frame_id))


def pose_msg(q, phi):
    """
    Return a ``cdpr_msgs/SchoenfliesPose``.

    Parameters
    ----------
    q : array_like, shape (5,)
        (x, y, z, psi, theta) [m, m, m, rad, rad].
    phi : float
        End-effector angle [rad], Eq. (6).

    """
    from cdpr_msgs.msg import SchoenfliesPose
    x, y, z, psi, theta = floats(q)
    return SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta, phi=float(phi))


def pose_from_msg(msg):
    """Return the pose (5,) = (x, y, z, psi, theta) of a SchoenfliesPose (phi ignored)."""
    return np.array([msg.x, msg.y, msg.z, msg.psi, msg.theta], dtype=float)


def pose_stamped_msg(q, phi, stamp, residual_rms=0.0):
    """Return a ``cdpr_msgs/SchoenfliesPoseStamped`` in cdpr_base."""
    from cdpr_msgs.msg import SchoenfliesPoseStamped
    return SchoenfliesPoseStamped(header=header(stamp), pose=pose_msg(q, phi),
                                  residual_rms=float(residual_rms))


def goal_limits_from_msg(msg):
    """
    Return the timing request of a PoseGoal or MoveToPose goal.

    Returns
    -------
    dict
        ``duration`` [s], ``max_linear_velocity`` [m/s], ``max_angular_velocity``
        [rad/s], ``max_linear_acceleration`` [m/s^2], ``max_angular_acceleration``
        [rad/s^2]; 0 means "derive" / "configured default".

    """
    keys = ('duration', 'max_linear_velocity', 'max_angular_velocity',
            'max_linear_acceleration', 'max_angular_acceleration')
    return {key: float(getattr(msg, key)) for key in keys}


def goal_status_msg(stamp, goal_id, status, reason=0, message=''):
    """Return a ``cdpr_msgs/GoalStatus`` (status, reason: its uint8 constants)."""
    from cdpr_msgs.msg import GoalStatus
    return GoalStatus(header=header(stamp), goal_id=str(goal_id), status=int(status),
                      reason=int(reason), message=str(message))


def joint_state_arrays(msg):
    """
    Return the cable lengths and rates of a ``sensor_msgs/JointState``.

    Joints are matched by name (``names.JOINT_NAMES``), so any order is accepted.

    Returns
    -------
    lengths : ndarray, shape (8,)
        Actuated cable lengths [m].
    velocities : ndarray, shape (8,)
        Cable rates [m/s] (zeros if the message carries none).

    Raises
    ------
    MessageConversionError
        A cable is missing, the arrays do not match the names, or a value is not finite.

    """
    name_list = list(msg.name)
    positions = np.asarray(msg.position, dtype=float)
    velocities = np.asarray(msg.velocity, dtype=float)
    if positions.shape != (len(name_list),):
        raise MessageConversionError('JointState has %d names but %d positions'
                                     % (len(name_list), positions.size))
    if velocities.size not in (0, len(name_list)):
        raise MessageConversionError('JointState has %d names but %d velocities'
                                     % (len(name_list), velocities.size))
    try:
        index = [name_list.index(joint) for joint in names.JOINT_NAMES]
    except ValueError:
        missing = sorted(set(names.JOINT_NAMES) - set(name_list))
        raise MessageConversionError('JointState lacks cables %s' % ', '.join(missing)) from None
    lengths = positions[index]
    rates = velocities[index] if velocities.size else np.zeros(len(index))
    if not (np.all(np.isfinite(lengths)) and np.all(np.isfinite(rates))):
        raise MessageConversionError('JointState carries non-finite cable lengths or rates')
    return lengths, rates


def doubles(values):
    """
    Return an ``array.array('d')`` of an array-like, for a ``float64[]`` field.

    rclpy takes an ``array.array`` of the right type code as it is, without a
    check per element (what a list of floats costs).
    """
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def joint_state_msg(stamp, lengths, velocities, torques, out=None):
    """
    Return a ``sensor_msgs/JointState`` of the 8 cables (m, m/s, N m).

    ``out``: a JointState made by this function before, filled again instead of a
    new one (cheaper at 100 Hz; publishing copies the message).
    """
    if out is None:
        from sensor_msgs.msg import JointState
        out = JointState(header=header(stamp, ''), name=list(names.JOINT_NAMES))
    else:
        out.header.stamp = stamp
    out.position = doubles(lengths)
    out.velocity = doubles(velocities)
    out.effort = doubles(torques)
    return out


def transform_msg(stamp, parent, child, translation, yaw):
    """Return a ``geometry_msgs/TransformStamped`` (translation [m], yaw about z [rad])."""
    from geometry_msgs.msg import Quaternion, Transform, TransformStamped, Vector3
    tx, ty, tz = floats(translation)
    qx, qy, qz, qw = yaw_quaternion(yaw)
    return TransformStamped(
        header=header(stamp, parent), child_frame_id=str(child),
        transform=Transform(translation=Vector3(x=tx, y=ty, z=tz),
                            rotation=Quaternion(x=qx, y=qy, z=qz, w=qw)))


def platform_transforms(pose, bodies, stamp):
    """
    Return the TF transforms of the moving platform.

    cdpr_base -> cdpr_platform (P, psi), and cdpr_platform -> each body
    (sub-platform 1 at theta1 - psi = -theta/2, sub-platform 2 at +theta/2,
    end-effector at phi - psi, Eq. 4-6), from the pose (5,) and its
    :func:`cdpr_common.visualization.platform_bodies`.
    """
    transforms = [transform_msg(stamp, names.FRAME_BASE, names.FRAME_PLATFORM, pose[:3], pose[3])]
    for body in bodies:
        offset = body.position - pose[:3]
        c, s = math.cos(-pose[3]), math.sin(-pose[3])
        local = (c * offset[0] - s * offset[1], s * offset[0] + c * offset[1], offset[2])
        transforms.append(transform_msg(stamp, names.FRAME_PLATFORM, body.frame, local,
                                        body.yaw - pose[3]))
    return transforms


def _colour(rgba):
    from std_msgs.msg import ColorRGBA
    r, g, b, a = floats(rgba)
    return ColorRGBA(r=r, g=g, b=b, a=a)


def _point(xyz):
    from geometry_msgs.msg import Point
    x, y, z = floats(xyz)
    return Point(x=x, y=y, z=z)


def marker_array_msg(scene, stamp):
    """
    Return a ``visualization_msgs/MarkerArray`` of a :class:`RobotScene`.

    Namespaces: ``frame`` (LINE_LIST), ``cables`` (one LINE_LIST with a colour
    per vertex, taut cables), ``slack_cables`` (thin grey LINE_LIST), and one
    CUBE per body (``subplatform_1``, ``subplatform_2``, ``end_effector``).
    """
    from geometry_msgs.msg import Pose, Quaternion, Vector3
    from visualization_msgs.msg import Marker, MarkerArray

    def line_list(namespace, width, segments, colours):
        marker = Marker(header=header(stamp), ns=namespace, id=0, type=Marker.LINE_LIST,
                        action=Marker.ADD, scale=Vector3(x=float(width), y=0.0, z=0.0))
        marker.pose.orientation.w = 1.0
        marker.points = [_point(p) for segment in segments for p in segment]
        marker.colors = [_colour(c) for c in colours for _ in range(2)]
        marker.color = _colour(colours[0] if len(colours) else (1.0, 1.0, 1.0, 1.0))
        return marker

    from cdpr_common import visualization
    cables = scene.cables
    segments = np.stack([cables.start, cables.end], axis=1)
    taut = ~cables.slack
    markers = [
        line_list('frame', 0.01, scene.frame_edges,
                  [visualization.FRAME_COLOUR] * len(scene.frame_edges)),
        line_list('cables', visualization.CABLE_WIDTH, segments[taut], cables.colours[taut]),
        line_list('slack_cables', visualization.SLACK_WIDTH, segments[~taut],
                  cables.colours[~taut]),
    ]
    for body in scene.bodies:
        qx, qy, qz, qw = yaw_quaternion(body.yaw)
        sx, sy, sz = floats(body.size)
        marker = Marker(header=header(stamp), ns=body.name, id=0, type=Marker.CUBE,
                        action=Marker.ADD, scale=Vector3(x=sx, y=sy, z=sz),
                        color=_colour(body.colour),
                        pose=Pose(position=_point(body.position),
                                  orientation=Quaternion(x=qx, y=qy, z=qz, w=qw)))
        markers.append(marker)
    # An empty LINE_LIST (no slack cable) stays ADD with no points: DELETE would flicker.
    return MarkerArray(markers=markers)
