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
Conversions between the drive-layer cores' arrays and ROS messages.

Used by the simulated drive and IMU listener nodes. Message
modules are imported inside the functions (this module imports without ROS);
every float field gets a Python ``float``, fixed arrays their declared length.

- ``cdpr_msgs/CableTensions``: 12 physical tensions (i-major) and the 8
  actuated ones (pairs summed, Eq. 33).
- ``sensor_msgs/Imu``: orientation = rotation by the end-effector yaw about z;
  angular velocity and linear acceleration marked unavailable (covariance[0] = -1).
"""

import math

from cdpr_common.kinematics_conversions import floats, header, MessageConversionError
from cdpr_kinematics import geometry
import numpy as np


def actuated_tensions(physical):
    """
    Sum the physical tensions into the actuated ones, Eq. (33).

    Parameters
    ----------
    physical : array_like, shape (12,)
        Tensions f_ij [N], i-major (f11, f12, f13, f21, ...).

    Returns
    -------
    ndarray, shape (8,)
        f_c = (f11 + f12, f21 + f22, f31 + f32, f41 + f42, f13, f23, f33, f43) [N].

    """
    f = np.asarray(physical, dtype=float)
    if f.shape != (12,):
        raise MessageConversionError('physical tensions must have shape (12,), got %s'
                                     % (f.shape,))
    out = np.zeros(8)
    np.add.at(out, list(geometry.PHYSICAL_TO_ACTUATED), f)             # Eq. (33)
    return out


def cable_tensions_msg(stamp, physical, estimated=False, out=None):
    """
    Return a ``cdpr_msgs/CableTensions`` of the 12 physical tensions [N].

    ``out``: a message made by this function before, filled again (cheaper at 100 Hz).
    """
    if out is None:
        from cdpr_msgs.msg import CableTensions
        out = CableTensions(header=header(stamp))
    else:
        out.header.stamp = stamp
    out.actuated = floats(actuated_tensions(physical))
    out.physical = floats(physical)
    out.estimated = bool(estimated)
    return out


def imu_msg(stamp, yaw, frame_id='imu', yaw_variance=1e-4, out=None):
    """
    Return a ``sensor_msgs/Imu`` carrying only the end-effector yaw.

    Parameters
    ----------
    stamp : builtin_interfaces/Time
        Time of the sample.
    yaw : float
        Rotation about z of the base [rad].
    frame_id : str
        Frame of the sensor.
    yaw_variance : float
        Variance of the yaw [rad^2] (orientation_covariance[8]).
    out : sensor_msgs/Imu, optional
        A message made by this function before (same frame and variance), whose
        stamp and orientation are set again (cheaper at 100 Hz).

    """
    half = 0.5 * float(yaw)
    if out is not None:
        out.header.stamp = stamp
        out.orientation.z = math.sin(half)
        out.orientation.w = math.cos(half)
        return out
    from geometry_msgs.msg import Quaternion
    from sensor_msgs.msg import Imu
    msg = Imu(header=header(stamp, frame_id),
              orientation=Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))
    covariance = [0.0] * 9
    covariance[0] = covariance[4] = 1e-6
    covariance[8] = float(yaw_variance)
    msg.orientation_covariance = covariance
    unavailable = [-1.0] + [0.0] * 8  # REP 145: covariance[0] = -1 -> not provided
    msg.angular_velocity_covariance = list(unavailable)
    msg.linear_acceleration_covariance = list(unavailable)
    return msg
