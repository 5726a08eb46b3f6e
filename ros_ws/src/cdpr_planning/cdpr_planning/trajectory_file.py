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
Pose trajectories read from files (CSV or YAML) for experiments.

CSV: a header row naming the columns ``t, x, y, z, psi, theta``, each optionally
followed by a unit in brackets (``t [s]``, ``x [mm]``, ``psi [deg]``; default SI),
then one row per sample; ``#`` starts a comment line.

YAML::

    units: {time: s, length: mm, angle: deg}   # optional, default s / m / rad
    points:                                    # rows of t, x, y, z, psi, theta
      - [0.0, 0.0, 0.0, 100.0, 0.0, 90.0]
      - [2.0, 100.0, 0.0, 100.0, 5.0, 90.0]

(or ``t: [...]``, ``x: [...]``, ... as columns). Times must be finite and strictly
increasing; they are shifted to start at 0. The samples are interpolated by a C2
cubic spline with clamped ends (zero velocity at start and end), and the result is
rejected if its speed or acceleration exceeds the :class:`MotionLimits`.
"""

import csv
import math
import pathlib
import re

from cdpr_common.names import POSE_COORDINATES
from cdpr_kinematics.validation import real_array
from cdpr_planning.limits import MotionLimits
from cdpr_planning.pose_trajectory import SplineTrajectory, TrajectoryError
import numpy as np
from scipy.interpolate import CubicSpline
import yaml

COLUMNS = ('t',) + tuple(POSE_COORDINATES)
TIME_UNITS = {'s': 1.0, 'ms': 1e-3}
LENGTH_UNITS = {'m': 1.0, 'mm': 1e-3, 'cm': 1e-2}
ANGLE_UNITS = {'rad': 1.0, 'deg': math.pi / 180.0}
#: Longest file trajectory [s] and largest number of samples.
MAX_DURATION = 3600.0
MAX_SAMPLES = 1_000_000
#: Resolution of the limit check [s].
CHECK_PERIOD = 1e-3

#: libyaml's safe loader when available (same types as yaml.safe_load, faster).
_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
_HEADER = re.compile(r'^\s*([A-Za-z_]+)\s*(?:\[\s*([A-Za-z]+)\s*\])?\s*$')


class TrajectoryFileError(TrajectoryError):
    """A trajectory file is malformed, inconsistent or too fast for the limits."""


def _unit_factor(column, unit, path=''):
    table = TIME_UNITS if column == 't' else (
        LENGTH_UNITS if column in ('x', 'y', 'z') else ANGLE_UNITS)
    if unit is None:
        return 1.0
    if not isinstance(unit, str) or unit not in table:
        raise TrajectoryFileError('%sunit %r of column %r not allowed (allowed: %s)'
                                  % ('%s: ' % path if path else '', unit, column,
                                     ', '.join(sorted(table))))
    return table[unit]


def _read_text(path):
    """Return the text of a trajectory file; TrajectoryFileError naming it if not UTF-8."""
    with open(path, 'rb') as handle:       # OSError names the file
        data = handle.read()
    try:
        text = data.decode('utf-8-sig')
    except UnicodeDecodeError as exc:
        raise TrajectoryFileError('%s: not a UTF-8 text file (byte 0x%02x at offset %d)'
                                  % (path, data[exc.start], exc.start)) from None
    if '\x00' in text:
        raise TrajectoryFileError('%s: not a text file (it holds NUL characters)' % path)
    return text


def _read_csv(path):
    rows = []
    lines = [(number, line) for number, line in enumerate(
        _read_text(path).splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith('#')]
    if not lines:
        raise TrajectoryFileError('%s: empty file' % path)

    def cells(number, line):
        try:
            return next(csv.reader([line]))
        except (csv.Error, StopIteration) as exc:
            raise TrajectoryFileError('%s: line %d is not CSV: %s' % (path, number, exc)) \
                from None

    header = cells(*lines[0])
    names, factors = [], []
    for cell in header:
        match = _HEADER.match(cell)
        if match is None:
            raise TrajectoryFileError('%s: bad header cell %r (want e.g. "x [mm]")'
                                      % (path, cell))
        names.append(match.group(1))
        factors.append(match.group(2))
    if sorted(names) != sorted(COLUMNS):
        raise TrajectoryFileError('%s: columns must be %s (any order), got %s'
                                  % (path, ', '.join(COLUMNS), ', '.join(names)))
    for number, line in lines[1:]:
        row = cells(number, line)
        if len(row) != len(names):
            raise TrajectoryFileError('%s: line %d has %d values, expected %d'
                                      % (path, number, len(row), len(names)))
        try:
            values = [float(v) for v in row]
        except ValueError:
            raise TrajectoryFileError('%s: line %d is not numeric: %r'
                                      % (path, number, row)) from None
        bad = [names[k] for k, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            raise TrajectoryFileError('%s: line %d: %s not finite (%r)'
                                      % (path, number, ', '.join(bad), row))
        rows.append(values)
        if len(rows) > MAX_SAMPLES:
            raise TrajectoryFileError('%s: more than %d samples' % (path, MAX_SAMPLES))
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    order = [names.index(c) for c in COLUMNS]
    scale = np.array([_unit_factor(names[k], factors[k], path) for k in order])
    return data[:, order] * scale


def _samples_array(path, name, value, error_shape):
    """Return the samples ``value`` as a float array, TrajectoryFileError naming ``name``."""
    try:
        return real_array(name, value, error=TrajectoryFileError, finite=False)
    except TrajectoryFileError as exc:
        raise TrajectoryFileError('%s: %s (%s)' % (path, exc, error_shape)) from None


def _read_yaml(path):
    try:
        doc = yaml.load(_read_text(path), Loader=_LOADER)
    except yaml.YAMLError as exc:
        raise TrajectoryFileError('%s: not valid YAML: %s' % (path, exc)) from None
    except (ValueError, TypeError, OverflowError, RecursionError) as exc:
        raise TrajectoryFileError('%s: invalid YAML value: %s' % (path, exc)) from None
    if not isinstance(doc, dict):
        raise TrajectoryFileError('%s: expected a mapping with "points" or columns %s, got %s'
                                  % (path, ', '.join(COLUMNS), type(doc).__name__))
    layout = {'points'} if 'points' in doc else set(COLUMNS)
    unknown = sorted(str(key) for key in set(doc) - layout - {'units'})
    if unknown:
        raise TrajectoryFileError('%s: unknown key(s) %s of a trajectory file (allowed: units '
                                  'and either points or the columns %s)'
                                  % (path, ', '.join(unknown), ', '.join(COLUMNS)))
    units = doc.get('units', {})
    if not isinstance(units, dict) or set(units) - {'time', 'length', 'angle'}:
        raise TrajectoryFileError('%s: "units" must map time/length/angle to a unit, got %r'
                                  % (path, units))
    rows_text = 'samples must be rows of %d values: %s' % (len(COLUMNS), ', '.join(COLUMNS))
    if 'points' in doc:
        data = _samples_array(path, 'points', doc['points'], rows_text)
    else:
        missing = [c for c in COLUMNS if c not in doc]
        if missing:
            raise TrajectoryFileError('%s: missing columns %s' % (path, missing))
        columns = [_samples_array(path, c, doc[c], 'a column is a list of numbers')
                   for c in COLUMNS]
        shapes = {column.shape for column in columns}
        if len(shapes) != 1 or columns[0].ndim != 1:
            raise TrajectoryFileError('%s: the columns %s must be lists of equal length, got '
                                      'shapes %s' % (path, ', '.join(COLUMNS),
                                                     [c.shape for c in columns]))
        data = np.stack(columns, axis=-1)
    if data.ndim != 2 or data.shape[1] != len(COLUMNS):
        raise TrajectoryFileError('%s: %s, got shape %s' % (path, rows_text, data.shape))
    bad = np.flatnonzero(~np.all(np.isfinite(data), axis=1))
    if bad.size:
        raise TrajectoryFileError('%s: %s %d is not finite: %s' % (
            path, 'points row' if 'points' in doc else 'sample', bad[0], data[bad[0]].tolist()))
    scale = np.array([_unit_factor('t', units.get('time'), path)]
                     + [_unit_factor('x', units.get('length'), path)] * 3
                     + [_unit_factor('psi', units.get('angle'), path)] * 2)
    return data * scale


def read_trajectory_samples(path):
    """
    Read and validate the samples of a trajectory file.

    Parameters
    ----------
    path : str or os.PathLike
        ``.csv``, ``.yaml`` or ``.yml`` file.

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times [s], starting at 0, strictly increasing.
    q : ndarray, shape (N, 5)
        Poses [m, m, m, rad, rad].

    Raises
    ------
    TrajectoryFileError
        Not UTF-8 text, invalid CSV or YAML, unknown columns, keys or units, a
        value that is not a number (text, bool, null), ragged rows, non-finite
        samples, times not strictly increasing, too many samples or too long;
        the message names the file and the line, row or key.
    OSError
        The file cannot be read.

    """
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix == '.csv':
        data = _read_csv(path)
    elif suffix in ('.yaml', '.yml'):
        data = _read_yaml(path)
    else:
        raise TrajectoryFileError('%s: unknown trajectory file type %r (use .csv, .yaml)'
                                  % (path, suffix))
    if data.shape[0] < 2 or data.shape[0] > MAX_SAMPLES:
        raise TrajectoryFileError('%s: need 2..%d samples, got %d'
                                  % (path, MAX_SAMPLES, data.shape[0]))
    if not np.all(np.isfinite(data)):
        bad = int(np.argwhere(~np.all(np.isfinite(data), axis=1))[0, 0])
        raise TrajectoryFileError('%s: sample %d is not finite' % (path, bad))
    t = data[:, 0] - data[0, 0]
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        bad = int(np.argmax(steps <= 0.0))
        raise TrajectoryFileError('%s: times must increase strictly (sample %d: %g s after '
                                  '%g s)' % (path, bad + 1, data[bad + 1, 0], data[bad, 0]))
    if t[-1] > MAX_DURATION:
        raise TrajectoryFileError('%s: duration %g s exceeds %g s' % (path, t[-1], MAX_DURATION))
    return t, data[:, 1:].copy()


def trajectory_from_samples(t, q, limits=None, name='file'):
    """
    Interpolate samples by a clamped C2 cubic spline and check it against limits.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing times starting at 0 [s].
    q : array_like, shape (N, 5)
        Poses [m, m, m, rad, rad].
    limits : MotionLimits, optional
        Rejects the trajectory if exceeded (default ``MotionLimits()``).
    name : str
        Name of the trajectory.

    Returns
    -------
    SplineTrajectory
        Zero velocity at both ends (clamped spline).

    """
    limits = MotionLimits() if limits is None else limits
    t = real_array('sample times t', t, error=TrajectoryFileError)
    q = real_array('sample poses q', q, error=TrajectoryFileError)
    if t.ndim != 1 or q.shape != (t.size, 5) or t.size < 2:
        raise TrajectoryFileError('samples must be t (N,) and q (N, 5) with N >= 2, got %s '
                                  'and %s' % (t.shape, q.shape))
    if abs(t[0]) > 0.0 or np.any(np.diff(t) <= 0.0):
        raise TrajectoryFileError('sample times must start at 0 and increase strictly')
    spline = CubicSpline(t, q, axis=0, bc_type='clamped')
    trajectory = SplineTrajectory(spline, float(t[-1]), name=name)
    check_rate_limits(trajectory, limits)
    return trajectory


def check_rate_limits(trajectory, limits, period=CHECK_PERIOD):
    """
    Raise TrajectoryFileError where a trajectory exceeds the motion limits.

    The check samples the trajectory every ``period`` seconds [s].
    """
    n = int(math.ceil(trajectory.duration / period)) + 1
    times = np.linspace(0.0, trajectory.duration, n)
    _, qd, qdd = trajectory.evaluate(times)
    checks = (
        ('linear velocity', np.linalg.norm(qd[:, :3], axis=1), limits.linear_velocity, 'm/s'),
        ('angular velocity', np.max(np.abs(qd[:, 3:]), axis=1), limits.angular_velocity,
         'rad/s'),
        ('linear acceleration', np.linalg.norm(qdd[:, :3], axis=1),
         limits.linear_acceleration, 'm/s^2'),
        ('angular acceleration', np.max(np.abs(qdd[:, 3:]), axis=1),
         limits.angular_acceleration, 'rad/s^2'),
    )
    for label, values, limit, unit in checks:
        k = int(np.argmax(values))
        if values[k] > limit * (1.0 + 1e-9):
            raise TrajectoryFileError('%s: %s %.3g %s at t = %.3f s exceeds the limit %.3g %s'
                                      % (trajectory.name, label, values[k], unit, times[k],
                                         limit, unit))


def load_trajectory_file(path, limits=None):
    """
    Read, validate and interpolate a trajectory file (see module docstring).

    Returns
    -------
    SplineTrajectory
        Named after the file stem.

    """
    t, q = read_trajectory_samples(path)
    return trajectory_from_samples(t, q, limits, name=pathlib.Path(path).stem)
