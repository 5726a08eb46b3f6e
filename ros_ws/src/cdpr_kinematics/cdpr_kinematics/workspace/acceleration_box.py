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
Required platform accelerations, Eq. (61), and the four scenarios of Eq. (64).

The box is over the pose accelerations ``(x_dd, y_dd, z_dd, psi_dd, theta_dd)``
[m/s^2, m/s^2, m/s^2, rad/s^2, rad/s^2]; the generalized acceleration of
Eq. (61) is ``X_dd = (p_dd, 0, 0, alpha_dd)`` (the two zeros are the angular
accelerations about x and y, which Schoenflies motion does not have).

The required wrench ``M X_dd + c + G`` is affine in ``X_dd``, so the set of
required wrenches is the image of the box and the criterion of Eq. (63) holds
for the whole box iff it holds at its vertices: the wrenches that tensions in
[f_min, f_max] produce, ``-J^T f``, form a convex set, and the box's image is the
convex hull of its vertices' wrenches. A box
with ``m`` non-degenerate sides has ``2**m`` distinct vertices (32 for the
full boxes of Eq. 64, 1 for the static scenario 1).

Eq. (64) gives the linear bounds in mm/s^2 (1500 mm/s^2 = 1.5 m/s^2) and the
angular ones as 150 rad/s^2. That angular bound is large but used as printed:
the platform's rotational inertia about z is only ~1e-4 kg m^2, so the moments
it needs are small.
"""

import dataclasses
import itertools

from cdpr_kinematics.workspace.errors import AccelerationBoxError
import numpy as np

#: Names of the five box coordinates, in order.
BOX_COORDINATES = ('x_dd', 'y_dd', 'z_dd', 'psi_dd', 'theta_dd')
#: Units of the five box coordinates.
BOX_UNITS = ('m/s^2', 'm/s^2', 'm/s^2', 'rad/s^2', 'rad/s^2')
#: Columns of the generalized acceleration X_dd (Eq. 61) filled by the box.
GENERALIZED_COLUMNS = (0, 1, 2, 5, 6)
#: Largest magnitude accepted for a box bound (m/s^2 or rad/s^2).
MAX_ACCELERATION = 1.0e4


def _vector5(name, value):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise AccelerationBoxError('%s must be 5 numbers (x_dd, y_dd, z_dd, psi_dd, theta_dd) '
                                   '[m/s^2, rad/s^2], got %r' % (name, value)) from error
    if array.shape != (5,):
        raise AccelerationBoxError(
            '%s must have 5 values (x_dd, y_dd, z_dd, psi_dd, theta_dd) [m/s^2, rad/s^2], '
            'got shape %s' % (name, array.shape))
    if not np.all(np.isfinite(array)):
        raise AccelerationBoxError('%s must be finite, got %s' % (name, array.tolist()))
    if np.any(np.abs(array) > MAX_ACCELERATION):
        raise AccelerationBoxError('%s must be within [-%g, %g] m/s^2 or rad/s^2, got %s'
                                   % (name, MAX_ACCELERATION, MAX_ACCELERATION,
                                      array.tolist()))
    array.setflags(write=False)
    return array


@dataclasses.dataclass(frozen=True, eq=False)
class AccelerationBox:
    """
    Box of required pose accelerations, Eq. (61).

    Attributes
    ----------
    lower, upper : ndarray, shape (5,)
        ``(x_dd, y_dd, z_dd, psi_dd, theta_dd)`` bounds [m/s^2, rad/s^2],
        ``lower <= upper`` component-wise.

    """

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        """Validate the bounds (5 finite values each, lower <= upper)."""
        lower = _vector5('acceleration box lower bound', self.lower)
        upper = _vector5('acceleration box upper bound', self.upper)
        bad = np.flatnonzero(lower > upper)
        if bad.size:
            k = int(bad[0])
            raise AccelerationBoxError(
                'acceleration box lower bound of %s = %g %s exceeds its upper bound %g'
                % (BOX_COORDINATES[k], lower[k], BOX_UNITS[k], upper[k]))
        object.__setattr__(self, 'lower', lower)
        object.__setattr__(self, 'upper', upper)
        corners = [(lo,) if lo == hi else (lo, hi) for lo, hi in zip(lower, upper)]
        vertices = np.array(list(itertools.product(*corners)), dtype=float)
        vertices.setflags(write=False)
        object.__setattr__(self, '_vertices', vertices)

    @classmethod
    def symmetric(cls, linear=(0.0, 0.0, 0.0), angular=(0.0, 0.0)):
        """
        Return the box ``-max <= a <= max`` of Eq. (64).

        Parameters
        ----------
        linear : array_like, shape (3,)
            ``p_dd_max = -p_dd_min`` [m/s^2], each >= 0.
        angular : array_like, shape (2,)
            ``alpha_dd_max = -alpha_dd_min`` [rad/s^2], each >= 0.

        """
        linear = np.asarray(linear, dtype=float).reshape(-1)
        angular = np.asarray(angular, dtype=float).reshape(-1)
        if linear.shape != (3,) or angular.shape != (2,):
            raise AccelerationBoxError(
                'a symmetric box needs 3 linear [m/s^2] and 2 angular [rad/s^2] bounds, '
                'got %d and %d' % (linear.size, angular.size))
        upper = np.concatenate([linear, angular])
        if np.any(upper < 0.0):
            raise AccelerationBoxError('symmetric box bounds must be >= 0, got %s'
                                       % upper.tolist())
        return cls(0.0 - upper, upper)

    @classmethod
    def from_pose_acceleration(cls, lower, upper):
        """Return the box between two pose accelerations (5,) [m/s^2, rad/s^2]."""
        return cls(lower, upper)

    @classmethod
    def static(cls):
        """Return the box of zero acceleration (static equilibrium, scenario 1)."""
        return cls(np.zeros(5), np.zeros(5))

    @property
    def is_static(self):
        """Return True if the box is the single point of zero acceleration."""
        return bool(np.all(self.lower == 0.0) and np.all(self.upper == 0.0))

    def vertices(self):
        """
        Return the distinct vertices of the box.

        Returns
        -------
        ndarray, shape (2**m, 5)
            Pose accelerations [m/s^2, rad/s^2]; ``m`` = number of sides with
            ``lower < upper``. Read-only.

        """
        return self._vertices

    def generalized_vertices(self):
        """
        Return the vertices as generalized accelerations X_dd = (p_dd, 0, 0, alpha_dd), Eq. (61).

        Returns
        -------
        ndarray, shape (2**m, 7)
            [m/s^2, rad/s^2].

        """
        out = np.zeros((self._vertices.shape[0], 7))
        out[:, GENERALIZED_COLUMNS] = self._vertices
        return out

    def contains(self, qdd):
        """Return True if the pose acceleration ``qdd`` (5,) lies in the box (bounds included)."""
        qdd = np.asarray(qdd, dtype=float)
        return bool(np.all(qdd >= self.lower) and np.all(qdd <= self.upper))

    def as_dict(self):
        """Return the bounds as a JSON-ready dict (SI units)."""
        return {'lower': [float(v) for v in self.lower],
                'upper': [float(v) for v in self.upper]}

    def __repr__(self):
        """Return ``AccelerationBox(lower=[...], upper=[...])``."""
        return 'AccelerationBox(lower=%s, upper=%s)' % (self.lower.tolist(), self.upper.tolist())


@dataclasses.dataclass(frozen=True)
class Scenario:
    """
    A named workspace scenario: acceleration box and platform orientation.

    Attributes
    ----------
    name : str
        Short name (``'scenario_1'`` ... ``'scenario_4'`` for the presets of Eq. 64).
    box : AccelerationBox
        Required accelerations, Eq. (61).
    description : str
        One line for people.
    psi, theta : float
        Platform orientation of the analysis [rad] (the paper: 0 and pi/2).

    """

    name: str
    box: AccelerationBox
    description: str
    psi: float = 0.0
    theta: float = float(np.pi / 2.0)


def _paper_scenario(name, linear_mm, angular, description):
    # Eq. (64): linear bounds printed in mm/s^2, angular ones in rad/s^2.
    return Scenario(name=name, box=AccelerationBox.symmetric(
        np.full(3, linear_mm * 1e-3), np.full(2, float(angular))), description=description)


#: The four scenarios of Eq. (64), at psi = 0, theta = pi/2 as in the paper.
SCENARIOS = {s.name: s for s in (
    _paper_scenario('scenario_1', 0.0, 0.0, 'static (wrench-feasible) workspace'),
    _paper_scenario('scenario_2', 1500.0, 0.0, 'linear accelerations |p_dd| <= 1.5 m/s^2'),
    _paper_scenario('scenario_3', 0.0, 150.0,
                    'angular accelerations |alpha_dd| <= 150 rad/s^2'),
    _paper_scenario('scenario_4', 1500.0, 150.0,
                    'linear 1.5 m/s^2 and angular 150 rad/s^2 accelerations'),
)}
