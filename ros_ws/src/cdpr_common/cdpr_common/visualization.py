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
What RViz shows of the robot, as plain data (no ROS import).

The planner node turns a :class:`RobotScene` into a
``visualization_msgs/MarkerArray`` (:mod:`cdpr_common.kinematics_conversions`):

- the base frame: the 12 edges of the cuboid ``L_A1 x L_A2 x L_A3`` around O;
- the 12 physical cables A_ij -> B_ij (Eq. 1-3), coloured by tension from blue
  (at f_min) through green to red (at f_max), magenta above f_max; a slack
  cable (tension below ``slack_tension``) is drawn grey and thin;
- both sub-platforms as thin boxes at P rotated by theta1 and theta2 (Eq. 4-5),
  spanning their attachment points (Eq. 2), and the end-effector as a box
  below P rotated by phi (Eq. 6).

All lengths in metres, angles in radians, tensions in newtons, colours RGBA in [0, 1].
"""

import dataclasses

from cdpr_common import names
from cdpr_kinematics import geometry
import numpy as np

#: RGBA of a slack cable.
SLACK_COLOUR = (0.55, 0.55, 0.55, 0.6)
#: RGBA above f_max.
OVERLOAD_COLOUR = (1.0, 0.0, 1.0, 1.0)
#: Line width [m] of a taut cable and of a slack one.
CABLE_WIDTH = 0.006
SLACK_WIDTH = 0.002
#: Colours of the bodies (sub-platform 1 cyan, 2 magenta as in Fig. 4 of the paper).
SUBPLATFORM_1_COLOUR = (0.0, 0.8, 0.8, 0.9)
SUBPLATFORM_2_COLOUR = (0.8, 0.0, 0.8, 0.9)
END_EFFECTOR_COLOUR = (1.0, 0.6, 0.0, 1.0)
FRAME_COLOUR = (0.8, 0.8, 0.8, 1.0)


class VisualizationError(ValueError):
    """Input of the scene builder has the wrong shape or is not finite."""


@dataclasses.dataclass(frozen=True)
class CableSegments:
    """
    The 12 physical cables as line segments.

    Attributes
    ----------
    names : tuple of str
        ``names.PHYSICAL_CABLE_NAMES`` (i-major: l11, l12, l13, l21, ...).
    start, end : ndarray, shape (12, 3)
        Base attachment point A_ij and platform attachment point B_ij [m] in cdpr_base.
    tensions : ndarray, shape (12,)
        Tension per cable [N] (NaN where unknown, drawn as taut grey-blue).
    slack : ndarray of bool, shape (12,)
        True where the tension is below the slack threshold.
    colours : ndarray, shape (12, 4)
        RGBA per cable.
    widths : ndarray, shape (12,)
        Line width per cable [m].

    """

    names: tuple
    start: np.ndarray
    end: np.ndarray
    tensions: np.ndarray
    slack: np.ndarray
    colours: np.ndarray
    widths: np.ndarray


@dataclasses.dataclass(frozen=True)
class Body:
    """
    A rigid body drawn as a box.

    Attributes
    ----------
    name : str
        Marker namespace (``subplatform_1``, ``subplatform_2``, ``end_effector``).
    frame : str
        TF frame the body belongs to (names.FRAME_*).
    position : ndarray, shape (3,)
        Centre of the box [m] in cdpr_base.
    yaw : float
        Rotation of the box about z of cdpr_base [rad].
    size : ndarray, shape (3,)
        Edge lengths along the box's own x, y, z [m].
    colour : tuple of float
        RGBA.

    """

    name: str
    frame: str
    position: np.ndarray
    yaw: float
    size: np.ndarray
    colour: tuple


@dataclasses.dataclass(frozen=True)
class RobotScene:
    """
    Everything drawn for one pose.

    Attributes
    ----------
    pose : ndarray, shape (5,)
        (x, y, z, psi, theta) [m, m, m, rad, rad].
    phi : float
        End-effector angle [rad], Eq. (6).
    frame_edges : ndarray, shape (12, 2, 3)
        Edges of the base cuboid [m].
    cables : CableSegments
        The 12 cables.
    bodies : tuple of Body
        Sub-platform 1, sub-platform 2, end-effector.

    """

    pose: np.ndarray
    phi: float
    frame_edges: np.ndarray
    cables: CableSegments
    bodies: tuple


def _check_pose(q):
    pose = np.asarray(q, dtype=float)
    if pose.shape != (5,):
        raise VisualizationError('pose must have shape (5,) = (x, y, z, psi, theta), '
                                 'got %s' % (pose.shape,))
    if not np.all(np.isfinite(pose)):
        raise VisualizationError('pose must be finite, got %s' % (pose.tolist(),))
    return pose


def tension_colours(tensions, f_min, f_max, slack_tension=1.0):
    """
    Colour cables by tension.

    Parameters
    ----------
    tensions : array_like, shape (...,)
        Cable tensions [N]; NaN = unknown (drawn in the f_min colour).
    f_min, f_max : float or array_like broadcastable to tensions
        Tension bounds [N], ``f_min < f_max``.
    slack_tension : float
        Below this tension [N] a cable counts as slack (grey).

    Returns
    -------
    colours : ndarray, shape (..., 4)
        RGBA; blue at f_min, green midway, red at f_max, magenta above,
        grey when slack.
    slack : ndarray of bool, shape (...,)
        True where the cable is slack.

    """
    f = np.asarray(tensions, dtype=float)
    lo = np.broadcast_to(np.asarray(f_min, dtype=float), f.shape)
    hi = np.broadcast_to(np.asarray(f_max, dtype=float), f.shape)
    if np.any(~np.isfinite(lo)) or np.any(~np.isfinite(hi)) or np.any(hi <= lo):
        raise VisualizationError('tension bounds must be finite with f_min < f_max')
    known = np.isfinite(f)
    s = np.clip(np.where(known, (f - lo) / (hi - lo), 0.0), 0.0, 1.0)
    # Blue -> green -> red along s in [0, 1].
    red = np.clip(2.0 * s - 1.0, 0.0, 1.0)
    blue = np.clip(1.0 - 2.0 * s, 0.0, 1.0)
    green = 1.0 - red - blue
    colours = np.stack([red, green, blue, np.ones_like(s)], axis=-1)
    slack = known & (f < slack_tension)
    over = known & (f > hi)
    colours[over] = OVERLOAD_COLOUR
    colours[slack] = SLACK_COLOUR
    return colours, slack


def base_frame_edges(params):
    """
    Return the 12 edges of the base cuboid centred at O.

    Returns
    -------
    ndarray, shape (12, 2, 3)
        Start and end point of each edge [m]; sizes L_A1 (x), L_A2 (y), L_A3 (z).

    """
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3], dtype=float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                       dtype=float) * half
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if np.count_nonzero(corners[a] != corners[b]) == 1:
                edges.append((corners[a], corners[b]))
    return np.array(edges)


def cable_segments(q, params, tensions=None, slack_tension=1.0):
    """
    Return the 12 cables of a pose as coloured segments.

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters (attachment points, tension bounds).
    tensions : array_like, shape (12,) or (8,), optional
        Physical (i-major) or actuated cable tensions [N]; actuated ones are
        split equally over the two cables of a pair. None = unknown.
    slack_tension : float
        Slack threshold [N].

    Returns
    -------
    CableSegments

    """
    pose = _check_pose(q)
    start = np.asarray(geometry.actuated_cable_geometry(params).a_all,
                       dtype=float).reshape(12, 3)                # calibrated anchors
    platform = np.asarray(geometry.platform_attachment_points(pose, params), dtype=float)
    end = platform.reshape(12, 3) + pose[:3]  # Eq. (3): B_ij = P + b_ij
    f_min = np.asarray(params.f_min, dtype=float)
    f_max = np.asarray(params.f_max, dtype=float)
    f12, lo12, hi12 = physical_tension_bounds(tensions, f_min, f_max)
    colours, slack = tension_colours(f12, lo12, hi12, slack_tension)
    widths = np.where(slack, SLACK_WIDTH, CABLE_WIDTH)
    return CableSegments(names.PHYSICAL_CABLE_NAMES, start, end, f12, slack, colours, widths)


def physical_tension_bounds(tensions, f_min, f_max):
    """
    Map tensions and the actuated-cable bounds onto the 12 physical cables.

    Parameters
    ----------
    tensions : array_like, shape (12,) or (8,), or None
        Physical (i-major) or actuated tensions [N].
    f_min, f_max : ndarray, shape (8,)
        Bounds of the actuated tensions [N] (a pair's bound is split in halves).

    Returns
    -------
    f12, lo12, hi12 : ndarray, shape (12,)
        Per physical cable: tension (NaN if unknown), lower and upper bound [N].

    """
    # Actuated k = 0..3 are the pairs (i1, i2), k = 4..7 the single cables i3 (Eq. 33).
    pair = np.array(geometry.PHYSICAL_TO_ACTUATED)
    share = 1.0 / np.array(geometry.STRANDS_PER_CABLE, dtype=float)[pair]
    lo12 = f_min[pair] * share
    hi12 = f_max[pair] * share
    if tensions is None:
        return np.full(12, np.nan), lo12, hi12
    f = np.asarray(tensions, dtype=float)
    if f.shape == (8,):
        f = f[pair] * share
    elif f.shape != (12,):
        raise VisualizationError('tensions must have shape (12,) (physical) or (8,) '
                                 '(actuated), got %s' % (f.shape,))
    return f.copy(), lo12, hi12


def robot_scene(q, params, tensions=None, slack_tension=1.0):
    """
    Return everything drawn for one pose.

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters.
    tensions : array_like, shape (12,) or (8,), optional
        Cable tensions [N], see :func:`cable_segments`.
    slack_tension : float
        Slack threshold [N].

    Returns
    -------
    RobotScene

    """
    pose = _check_pose(q)
    phi = float(geometry.end_effector_angle(pose[3], pose[4], params))  # Eq. (6)
    return RobotScene(pose, phi, base_frame_edges(params),
                      cable_segments(pose, params, tensions, slack_tension),
                      platform_bodies(pose, params))


def platform_bodies(q, params):
    """
    Return the two sub-platforms and the end-effector of a pose (what TF needs).

    Parameters
    ----------
    q : array_like, shape (5,)
        Pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    params : RobotParams
        Robot parameters (platform sizes, gear ratio eta).

    Returns
    -------
    tuple of Body
        Sub-platform 1 at theta1, sub-platform 2 at theta2 (Eq. 4-5), the
        end-effector at phi (Eq. 6) below them.

    """
    pose = _check_pose(q)
    theta1, theta2 = geometry.subplatform_angles(pose[3], pose[4])  # Eq. (4)-(5)
    phi = float(geometry.end_effector_angle(pose[3], pose[4], params))  # Eq. (6)
    thickness = 0.15 * params.L_B1
    sub_size = np.array([params.L_B1, thickness, params.L_B2])
    ee_size = np.array([0.6 * params.L_B1, 0.2 * params.L_B1, 0.3 * thickness])
    below = pose[:3] - np.array([0.0, 0.0, 0.5 * params.L_B2 + ee_size[2]])
    return (
        Body('subplatform_1', names.FRAME_SUBPLATFORM_1, pose[:3].copy(), float(theta1),
             sub_size, SUBPLATFORM_1_COLOUR),
        Body('subplatform_2', names.FRAME_SUBPLATFORM_2, pose[:3].copy(), float(theta2),
             sub_size, SUBPLATFORM_2_COLOUR),
        Body('end_effector', names.FRAME_END_EFFECTOR, below, phi, ee_size,
             END_EFFECTOR_COLOUR),
    )


def yaw_quaternion(yaw):
    """Return the unit quaternion (x, y, z, w) of a rotation by ``yaw`` [rad] about z."""
    half = 0.5 * float(yaw)
    return (0.0, 0.0, float(np.sin(half)), float(np.cos(half)))
