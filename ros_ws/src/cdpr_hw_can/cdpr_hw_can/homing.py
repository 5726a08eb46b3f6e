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
Homing: cable-length offsets of the relative encoders, calibrated at a known pose.

The encoders count increments from power-up, so cable length needs an offset
per drive, ``l = offset + length_per_count * counts`` (:mod:`cdpr_hw_can.units`).
With the robot at the home pose q_home, ``offset = l_home - length_per_count *
counts`` where l_home are the IK cable lengths of q_home (Eq. (9)).  The
offsets are saved as JSON with a UTC timestamp and the unit parameters they
were made with; a file made with other drives, node ids or unit parameters is
not valid.  Drives that reboot lose their count: the bridge then drops the
calibration (a boot-up message is seen) and torque control stays refused.
"""

import dataclasses
import datetime
import json
import math
import os
import pathlib
import tempfile

import numpy as np

#: Version of the calibration file format.
FORMAT_VERSION = 1


class CalibrationError(ValueError):
    """No valid cable-length calibration (missing, corrupt or made for other drives)."""


def how_to_home(home_pose):
    """Return the instruction printed when torque control is refused for lack of homing."""
    return ('no valid cable-length calibration: bring the robot to the home pose '
            '(x, y, z, psi, theta) = (%s) [m, m, m, rad, rad], then call the drive '
            "bridge's home service (ros2 service call /cdpr/home std_srvs/srv/Trigger) "
            'or DriveBridge.home(); torque control stays disabled until then'
            % ', '.join('%.4g' % v for v in home_pose))


@dataclasses.dataclass(frozen=True)
class Calibration:
    """Cable-length offsets of the drives and what they were made with."""

    offsets: tuple            # (n,) [m]
    joints: tuple             # joint names, JOINT_NAMES order
    node_ids: tuple
    length_per_count: tuple   # (n,) [m / increment], signed
    home_pose: tuple          # (5,) [m, m, m, rad, rad]
    home_lengths: tuple       # (n,) [m]
    home_counts: tuple        # (n,) [increments]
    timestamp: str            # ISO 8601, UTC
    version: int = FORMAT_VERSION

    @property
    def offsets_array(self):
        """Return the offsets as a float array, shape (n,) [m]."""
        return np.asarray(self.offsets, dtype=float)


def calibrate(counts, home_lengths, length_per_count, joints, node_ids, home_pose,
              now=None):
    """
    Return the :class:`Calibration` for encoder counts read at the home pose.

    Parameters
    ----------
    counts : array_like, shape (n,)
        Position actual values 0x6064 at the home pose [increments].
    home_lengths : array_like, shape (n,)
        IK cable lengths of the home pose [m] (Eq. (9)).
    length_per_count : array_like, shape (n,)
        Signed cable length per increment [m].
    joints, node_ids : sequence, length n
        Joint names and node ids of the drives.
    home_pose : array_like, shape (5,)
        The home pose [m, m, m, rad, rad].
    now : datetime.datetime, optional
        Timestamp (UTC now by default).

    """
    counts = np.asarray(counts, dtype=float)
    home_lengths = np.asarray(home_lengths, dtype=float)
    per_count = np.asarray(length_per_count, dtype=float)
    n = len(joints)
    for name, value in (('counts', counts), ('home_lengths', home_lengths),
                        ('length_per_count', per_count)):
        if value.shape != (n,) or not np.all(np.isfinite(value)):
            raise CalibrationError('%s must be %d finite numbers, got shape %s'
                                   % (name, n, value.shape))
    if np.any(home_lengths <= 0.0):
        raise CalibrationError('home cable lengths must be > 0 m, got %s'
                               % home_lengths.tolist())
    now = datetime.datetime.now(datetime.timezone.utc) if now is None else now
    offsets = home_lengths - per_count * counts
    return Calibration(
        offsets=tuple(float(v) for v in offsets), joints=tuple(joints),
        node_ids=tuple(int(v) for v in node_ids),
        length_per_count=tuple(float(v) for v in per_count),
        home_pose=tuple(float(v) for v in home_pose),
        home_lengths=tuple(float(v) for v in home_lengths),
        home_counts=tuple(int(v) for v in counts), timestamp=now.isoformat())


def save_calibration(calibration, path):
    """Write the calibration atomically as JSON (temporary file, then rename)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(prefix=path.name, dir=str(path.parent))
    try:
        with os.fdopen(handle, 'w', encoding='utf-8') as stream:
            json.dump(dataclasses.asdict(calibration), stream, indent=2)
            stream.write('\n')
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def load_calibration(path):
    """
    Read a calibration file.

    Raises
    ------
    CalibrationError
        Missing, unreadable or malformed file.

    """
    path = pathlib.Path(path)
    try:
        with open(path, encoding='utf-8') as stream:
            data = json.load(stream)
    except FileNotFoundError:
        raise CalibrationError('calibration file %s does not exist' % path) from None
    except (OSError, json.JSONDecodeError) as error:
        raise CalibrationError('calibration file %s unreadable: %s' % (path, error)) from None
    if not isinstance(data, dict) or data.get('version') != FORMAT_VERSION:
        raise CalibrationError('calibration file %s: not format version %d'
                               % (path, FORMAT_VERSION))
    try:
        calibration = Calibration(**{field.name: (tuple(data[field.name])
                                                  if isinstance(data[field.name], list)
                                                  else data[field.name])
                                     for field in dataclasses.fields(Calibration)})
        datetime.datetime.fromisoformat(calibration.timestamp)
    except (KeyError, TypeError, ValueError) as error:
        raise CalibrationError('calibration file %s malformed: %s' % (path, error)) from None
    if not all(isinstance(v, (int, float)) and math.isfinite(v)
               for v in calibration.offsets + calibration.length_per_count):
        raise CalibrationError('calibration file %s: offsets not finite' % path)
    return calibration


def check_calibration(calibration, joints, node_ids, length_per_count, rel_tol=1e-9):
    """
    Raise :class:`CalibrationError` unless the calibration fits these drives.

    The joints, node ids and per-increment lengths (winch radius, encoder
    resolution, gear ratio, direction sign) must be those it was made with.
    """
    if tuple(calibration.joints) != tuple(joints):
        raise CalibrationError('calibration made for joints %s, configured %s'
                               % (list(calibration.joints), list(joints)))
    if tuple(calibration.node_ids) != tuple(node_ids):
        raise CalibrationError('calibration made for node ids %s, configured %s'
                               % (list(calibration.node_ids), list(node_ids)))
    if len(calibration.offsets) != len(joints):
        raise CalibrationError('calibration has %d offsets for %d drives'
                               % (len(calibration.offsets), len(joints)))
    made = np.asarray(calibration.length_per_count, dtype=float)
    now = np.asarray(length_per_count, dtype=float)
    if made.shape != now.shape or not np.allclose(made, now, rtol=rel_tol, atol=0.0):
        raise CalibrationError('calibration made with other unit parameters (winch radius, '
                               'encoder resolution, gear ratio or direction sign)')


def home_cable_lengths(home_pose, params):
    """
    Return the IK cable lengths [m], shape (8,), of the home pose (Eq. (9)).

    Uses :func:`cdpr_kinematics.inverse_kinematics.cable_lengths` (imported here,
    so the rest of this module has no model dependency).
    """
    from cdpr_kinematics.inverse_kinematics import cable_lengths
    q = np.asarray(home_pose, dtype=float)
    if q.shape != (5,) or not np.all(np.isfinite(q)):
        raise CalibrationError('home pose must be 5 finite numbers, got %s' % (q.tolist(),))
    return np.asarray(cable_lengths(q, params), dtype=float)
