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
Robot parameters of the Schoenflies CDPR (Table 1 of the paper), SI units.

The parameters live in a ROS 2 parameter file (``config/robot.yaml``)::

    /**:
      ros__parameters:
        robot:
          base:
            L_A1: 1.2
            ...

Nested names become dotted parameter names (``robot.base.L_A1``), exactly as
rclpy declares them. :data:`PARAMETER_SCHEMA` lists every name with its
field, shape, unit and allowed range; :func:`load_robot_params` validates
every value and raises :class:`RobotParamsError` naming the key and the range.

Values not given by the paper (winch radius, motor inertia, cable-length and
internal-angle limits) are documented defaults, marked in the YAML file.

Calibration (optional, ``robot.calibration.*``, written by ``cdpr calibrate``;
all zero, the nominal geometry of Eq. (1)-(2), when left out)::

    robot:
      calibration:
        base_anchor_offsets: [24 doubles]       # [m] (8, 3) row-major, in T_A
        platform_anchor_offsets: [24 doubles]   # [m] (8, 3), sub-platform frame
        length_offsets: [8 doubles]             # [m] delta_k

One row (or value) per actuated cable in ``names.JOINT_NAMES`` order
(l1, l2, l3, l4, l13, l23, l33, l43):

- ``base_anchor_offsets[k]`` is added to the base anchor a_k of cable k (for
  a parallel pair the midpoint of a_i1, a_i2, Eq. 30; for a single cable a_i3);
- ``platform_anchor_offsets[k]`` is added to 0b_k, the platform anchor in its
  sub-platform frame before the rotation R_z(theta_sub) of Eq. (3); it may
  have a y component (the nominal 0b_k has none);
- ``length_offsets[k]`` = delta_k: the encoders report
  ``l_k(q) = |a_k - p - R_z(theta_sub(k)) 0b_k| + delta_k`` (Eq. 9 plus the
  offset; the home-length error), and :func:`~cdpr_kinematics.inverse_kinematics.cable_lengths`
  returns this encoder length. ``l_min``/``l_max`` bound the same lengths.
  Homing with a calibrated file sets the encoders to this l_k(q_home), so the
  identified delta_k stays consistent with the encoders after a new homing.

Every element is bounded by 0.05 m, and so is the norm of each anchor offset:
a larger error is a wrong robot description, not a calibration. The model
(:mod:`~cdpr_kinematics.geometry` and everything built on it: IK, Jacobian,
FK, dynamics, tension distribution, planning checks) honours the offsets;
with all of them zero every result is the nominal one, to the bit.
:func:`write_robot_params` writes a parameter file that
:func:`load_robot_params` reads back exactly.
"""

from dataclasses import dataclass, field, fields
import math
import os
import tempfile

from cdpr_kinematics import parameter_spec
from cdpr_kinematics.parameter_file import (check_known_keys, FileKind, flatten_parameters,
                                            read_parameter_file)
from cdpr_kinematics.validation import real_array
import numpy as np
import yaml

__all__ = [
    'CALIBRATION_FIELDS', 'DEFAULT_CONFIG_PATH', 'MAX_CALIBRATION_OFFSET',
    'PARAMETER_SCHEMA', 'ParameterSpec', 'RobotParams',
    'RobotParamsError', 'default_robot_params', 'load_robot_params',
    'params_from_parameter_dict', 'robot_parameter_dict', 'write_robot_params',
]

#: Path of the shipped default parameter file.
DEFAULT_CONFIG_PATH = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), 'config', 'robot.yaml')

#: Namespace of the robot parameters inside ``ros__parameters``.
PARAMETER_PREFIX = 'robot'

#: A robot parameter file holds the ``robot`` section and nothing else.
ROBOT_FILE = FileKind('robot parameter file', sections=(PARAMETER_PREFIX,),
                      required=(PARAMETER_PREFIX,),
                      example='cdpr_kinematics/config/robot.yaml')


class RobotParamsError(ValueError):
    """A robot parameter is missing, of the wrong type or out of range."""


@dataclass(frozen=True, kw_only=True)
class ParameterSpec(parameter_spec.ParameterSpec):
    """
    One robot parameter: dotted ROS name, RobotParams attribute, shape, range.

    The schema class :class:`cdpr_kinematics.parameter_spec.ParameterSpec`
    (name, default, description, unit, interval) with the RobotParams
    attribute ``attr``, the ``kind`` and ``optional``. ``kind`` is
    ``'scalar'``, ``'vec3'``, ``'vec8'``, ``'inertia'`` (six values
    ``[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`` giving a symmetric 3x3 matrix) or
    ``'anchors'`` (24 values, an (8, 3) array row-major: one 3-vector per
    actuated cable). ``low``/``high`` bound every element (and, for
    ``'anchors'``, the norm of every row); ``low_open``/``high_open`` make
    the bound exclusive. ``optional`` parameters may be left out of a complete
    file (``allow_missing=False``): the calibration, zero when absent.
    """

    attr: str
    kind: str
    optional: bool = False

    def length(self):
        """Return the number of YAML values of this parameter (1, 3, 6, 8 or 24)."""
        return {'scalar': 1, 'vec3': 3, 'vec8': 8, 'inertia': 6, 'anchors': 24}[self.kind]


_PI = math.pi
_KG_CM2 = 1e-4  # kg cm^2 -> kg m^2 (Table 1 gives inertias in kg cm^2)

#: Largest calibration offset [m], per element and per anchor-offset norm.
MAX_CALIBRATION_OFFSET = 0.05


def _spec(name, attr, kind, default, low, high, unit, description, **kw):
    return ParameterSpec(name=PARAMETER_PREFIX + '.' + name, attr=attr, kind=kind,
                         default=default, low=low, high=high, unit=unit,
                         description=description, **kw)


#: Every robot parameter, in file order. Defaults: Table 1 converted to SI.
PARAMETER_SCHEMA = (
    _spec('base.L_A1', 'L_A1', 'scalar', 1.2, 0.0, 100.0, 'm',
          'length of the base cuboid (x)', low_open=True),
    _spec('base.L_A2', 'L_A2', 'scalar', 1.2, 0.0, 100.0, 'm',
          'width of the base cuboid (y)', low_open=True),
    _spec('base.L_A3', 'L_A3', 'scalar', 0.8, 0.0, 100.0, 'm',
          'height of the base cuboid (z)', low_open=True),
    _spec('platform.L_B1', 'L_B1', 'scalar', 0.12, 0.0, 10.0, 'm',
          'length of the moving platform', low_open=True),
    _spec('platform.L_B2', 'L_B2', 'scalar', 0.12, 0.0, 10.0, 'm',
          'height of the moving platform', low_open=True),
    _spec('platform.dL_B', 'dL_B', 'scalar', 0.0175, 0.0, 10.0, 'm',
          'offset of the moving platform height (must be < L_B2)'),
    _spec('platform.eta', 'eta', 'scalar', 4.25, 0.0, 100.0, '',
          'amplification ratio of the gearbox', low_open=True),
    _spec('platform.theta10', 'theta10', 'scalar', -_PI / 4, -2 * _PI, 2 * _PI, 'rad',
          'initial value of theta1'),
    _spec('platform.theta20', 'theta20', 'scalar', _PI / 4, -2 * _PI, 2 * _PI, 'rad',
          'initial value of theta2'),
    _spec('platform.phi0', 'phi0', 'scalar', 0.0, -2 * _PI, 2 * _PI, 'rad',
          'initial value of the end-effector angle phi'),
    _spec('platform.theta_min', 'theta_min', 'scalar', math.radians(10.0), 0.0, _PI, 'rad',
          'lower mechanical limit of the internal angle theta (not in the paper)',
          low_open=True, high_open=True),
    _spec('platform.theta_max', 'theta_max', 'scalar', math.radians(170.0), 0.0, _PI, 'rad',
          'upper mechanical limit of the internal angle theta (not in the paper)',
          low_open=True, high_open=True),
    _spec('subplatform_1.mass', 'm_p1', 'scalar', 0.6, 0.0, 1000.0, 'kg',
          'mass of sub-platform 1', low_open=True),
    _spec('subplatform_1.com', 'c_p1', 'vec3', (0.0, 0.0, -0.075), -10.0, 10.0, 'm',
          'centre of mass of sub-platform 1 in frame T_p1'),
    _spec('subplatform_1.inertia', 'I_c1', 'inertia',
          (1.2 * _KG_CM2, 2.5 * _KG_CM2, 4.4 * _KG_CM2, 0.0, 0.0, 0.0), -100.0, 100.0,
          'kg m^2', 'inertia of sub-platform 1 about its COM in T_p1 [xx, yy, zz, xy, xz, yz]'),
    _spec('subplatform_2.mass', 'm_p2', 'scalar', 0.35, 0.0, 1000.0, 'kg',
          'mass of sub-platform 2', low_open=True),
    _spec('subplatform_2.com', 'c_p2', 'vec3', (0.0, 0.0, -0.075), -10.0, 10.0, 'm',
          'centre of mass of sub-platform 2 in frame T_p2'),
    _spec('subplatform_2.inertia', 'I_c2', 'inertia',
          (0.5 * _KG_CM2, 0.9 * _KG_CM2, 1.5 * _KG_CM2, 0.0, 0.0, 0.0), -100.0, 100.0,
          'kg m^2', 'inertia of sub-platform 2 about its COM in T_p2 [xx, yy, zz, xy, xz, yz]'),
    _spec('end_effector.mass', 'm_ee', 'scalar', 0.18, 0.0, 1000.0, 'kg',
          'mass of the end-effector'),
    _spec('end_effector.com', 'c_ee', 'vec3', (0.0, 0.0, -0.1), -10.0, 10.0, 'm',
          'centre of mass of the end-effector in frame T_ee'),
    _spec('end_effector.inertia', 'I_ce', 'inertia',
          (0.1 * _KG_CM2, 0.1 * _KG_CM2, 0.2 * _KG_CM2, 0.0, 0.0, 0.0), -100.0, 100.0,
          'kg m^2', 'inertia of the end-effector about its COM in T_ee [xx, yy, zz, xy, xz, yz]'),
    _spec('gravity', 'g', 'vec3', (0.0, 0.0, -9.81), -100.0, 100.0, 'm/s^2',
          'gravity vector in frame T_A'),
    _spec('drive.winch_radius', 'r_w', 'vec8', (0.03,) * 8, 0.0, 1.0, 'm',
          'winch radius per actuated cable (not in the paper)', low_open=True),
    _spec('drive.motor_inertia', 'I_m', 'vec8', (1.2e-4,) * 4 + (7.0e-5,) * 4, 0.0, 10.0,
          'kg m^2', 'inertia about the motor axis: rotor + winch(es) (not in the paper)'),
    _spec('drive.coulomb_friction', 'K_c', 'vec8', (0.042,) * 8, 0.0, 100.0, 'N m',
          'Coulomb friction torque of the drive unit, Eq. (60)'),
    _spec('drive.viscous_friction', 'K_v', 'vec8', (5.3e-4,) * 8, 0.0, 100.0, 'N m s/rad',
          'viscous friction coefficient of the drive unit, Eq. (60)'),
    _spec('cables.f_min', 'f_min', 'vec8', (0.0,) * 8, 0.0, 1.0e5, 'N',
          'lower tension bound per actuated cable (pairs: sum of both)'),
    _spec('cables.f_max', 'f_max', 'vec8', (50.0,) * 8, 0.0, 1.0e5, 'N',
          'upper tension bound per actuated cable (pairs: sum of both)', low_open=True),
    _spec('cables.l_min', 'l_min', 'vec8', (0.05,) * 8, 0.0, 100.0, 'm',
          'shortest admissible cable length (not in the paper)'),
    _spec('cables.l_max', 'l_max', 'vec8', (2.0,) * 8, 0.0, 100.0, 'm',
          'longest admissible cable length (not in the paper)', low_open=True),
    _spec('cables.diameter', 'cable_diameter', 'scalar', 0.002, 0.0, 0.05, 'm',
          'cable diameter for the collision check of goals (not in the paper)'),
    _spec('calibration.base_anchor_offsets', 'base_anchor_offsets', 'anchors', (0.0,) * 24,
          -MAX_CALIBRATION_OFFSET, MAX_CALIBRATION_OFFSET, 'm',
          'calibration: offset of the base anchor a_k of each actuated cable in T_A, '
          '(8, 3) row-major in JOINT_NAMES order (pair: midpoint of a_i1, a_i2)',
          optional=True),
    _spec('calibration.platform_anchor_offsets', 'platform_anchor_offsets', 'anchors',
          (0.0,) * 24, -MAX_CALIBRATION_OFFSET, MAX_CALIBRATION_OFFSET, 'm',
          'calibration: offset of the platform anchor 0b_k of each actuated cable in its '
          'sub-platform frame (before R_z of Eq. 3), (8, 3) row-major', optional=True),
    _spec('calibration.length_offsets', 'length_offsets', 'vec8', (0.0,) * 8,
          -MAX_CALIBRATION_OFFSET, MAX_CALIBRATION_OFFSET, 'm',
          'calibration: encoder length minus geometric length delta_k per actuated cable',
          optional=True),
)

#: Attributes of the calibration parameters (all zero: the nominal geometry).
CALIBRATION_FIELDS = ('base_anchor_offsets', 'platform_anchor_offsets', 'length_offsets')

_SPEC_BY_NAME = {spec.name: spec for spec in PARAMETER_SCHEMA}
_SPEC_BY_FIELD = {spec.attr: spec for spec in PARAMETER_SCHEMA}


def _inertia_matrix(values):
    xx, yy, zz, xy, xz, yz = values
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], dtype=float)


def _inertia_values(matrix):
    m = np.asarray(matrix, dtype=float)
    return (m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2])


def _check_number(spec, value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                         np.integer)):
        raise RobotParamsError('%s: %r is not a number (allowed range %s)'
                               % (where, value, spec.range_text()))
    value = float(value)
    if not math.isfinite(value):
        raise RobotParamsError('%s = %r is not finite (allowed range %s)'
                               % (where, value, spec.range_text()))
    if not spec.in_range(value):
        raise RobotParamsError('%s = %r is out of range: allowed %s'
                               % (where, value, spec.range_text()))
    return value


def _convert(spec, value):
    """Return the validated field value (float or read-only array) of one parameter."""
    n = spec.length()
    if spec.kind == 'scalar':
        return _check_number(spec, value, spec.name)
    if not isinstance(value, (list, tuple, np.ndarray)):
        raise RobotParamsError('%s must be a list of %d numbers, got %r'
                               % (spec.name, n, value))
    array = real_array(spec.name, value, error=RobotParamsError, finite=False)
    if spec.kind == 'inertia' and array.shape == (3, 3):
        array = np.array(_inertia_values(array))
    if spec.kind == 'anchors' and array.shape == (8, 3):
        array = array.reshape(24)
    if array.shape != (n,):
        shape = ' (or an (8, 3) array)' if spec.kind == 'anchors' else ''
        raise RobotParamsError('%s must be a list of %d numbers%s, got %r'
                               % (spec.name, n, shape, value))
    value = array.tolist()
    items = [_check_number(spec, v, '%s[%d]' % (spec.name, k)) for k, v in enumerate(value)]
    if spec.kind == 'anchors':
        array = np.array(items, dtype=float).reshape(8, 3)
        norms = np.sqrt(np.sum(array * array, axis=-1))
        bad = np.nonzero(norms > spec.high)[0]
        if bad.size:
            k = int(bad[0])
            raise RobotParamsError(
                '%s row %d (values [%d:%d]) has |offset| = %.6g m, more than %g m: a '
                'calibration corrects millimetres, not a wrong robot description'
                % (spec.name, k, 3 * k, 3 * k + 3, norms[k], spec.high))
    elif spec.kind == 'inertia':
        array = _inertia_matrix(items)
        # Only positive semi-definiteness is required: Table 1's own values
        # (1.2, 2.5, 4.4 kg cm^2) violate the triangle inequality of rigid-body
        # principal moments, so that check would reject the paper's robot.
        principal = np.linalg.eigvalsh(array)
        if principal[0] < 0.0:
            raise RobotParamsError(
                '%s = %r is not an inertia matrix: principal moments %s must be >= 0'
                % (spec.name, items, principal))
    else:
        array = np.array(items, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class RobotParams:
    """
    Kinematic, dynamic and drive parameters of the robot (SI units).

    Attributes
    ----------
    L_A1, L_A2, L_A3 : float
        Base cuboid length, width, height [m] (Table 1).
    L_B1, L_B2, dL_B : float
        Platform length, height and height offset [m].
    eta : float
        Gearbox amplification ratio [-].
    theta10, theta20, phi0 : float
        Initial values of theta1, theta2, phi [rad] (Eq. 6).
    theta_min, theta_max : float
        Mechanical range of the internal angle theta [rad] (not in the paper).
    m_p1, m_p2, m_ee : float
        Masses of sub-platform 1, sub-platform 2, end-effector [kg].
    c_p1, c_p2, c_ee : ndarray, shape (3,)
        Centres of mass in the body frames [m].
    I_c1, I_c2, I_ce : ndarray, shape (3, 3)
        Inertia matrices about the centres of mass in the body frames [kg m^2].
    g : ndarray, shape (3,)
        Gravity vector in T_A [m/s^2].
    r_w : ndarray, shape (8,)
        Winch radius [m]. I_m : ndarray, shape (8,), inertia about the motor
        axis [kg m^2]. K_c : ndarray, shape (8,), Coulomb torque [N m].
        K_v : ndarray, shape (8,), viscous coefficient [N m s/rad].
    f_min, f_max : ndarray, shape (8,)
        Tension bounds of the actuated cables [N].
    l_min, l_max : ndarray, shape (8,)
        Cable length bounds [m] (not in the paper), on the encoder lengths
        (including ``length_offsets``).
    cable_diameter : float
        Cable diameter [m] (not in the paper): two cable axes closer than it,
        or a cable axis closer than half of it to a plate, touch.
    base_anchor_offsets : ndarray, shape (8, 3)
        Calibration: offset of the base anchor a_k of each actuated cable in
        T_A [m] (names.JOINT_NAMES order; zeros: Eq. 1). See the module doc.
    platform_anchor_offsets : ndarray, shape (8, 3)
        Calibration: offset of the platform anchor 0b_k in its sub-platform
        frame, before the rotation of Eq. (3) [m] (zeros: Eq. 2).
    length_offsets : ndarray, shape (8,)
        Calibration: encoder length minus geometric length delta_k [m].

    """

    L_A1: float = 1.2
    L_A2: float = 1.2
    L_A3: float = 0.8
    L_B1: float = 0.12
    L_B2: float = 0.12
    dL_B: float = 0.0175
    eta: float = 4.25
    theta10: float = -_PI / 4
    theta20: float = _PI / 4
    phi0: float = 0.0
    theta_min: float = math.radians(10.0)
    theta_max: float = math.radians(170.0)
    m_p1: float = 0.6
    c_p1: np.ndarray = None
    I_c1: np.ndarray = None
    m_p2: float = 0.35
    c_p2: np.ndarray = None
    I_c2: np.ndarray = None
    m_ee: float = 0.18
    c_ee: np.ndarray = None
    I_ce: np.ndarray = None
    g: np.ndarray = None
    r_w: np.ndarray = None
    I_m: np.ndarray = None
    K_c: np.ndarray = None
    K_v: np.ndarray = None
    f_min: np.ndarray = None
    f_max: np.ndarray = None
    l_min: np.ndarray = None
    l_max: np.ndarray = None
    cable_diameter: float = 0.002
    base_anchor_offsets: np.ndarray = None
    platform_anchor_offsets: np.ndarray = None
    length_offsets: np.ndarray = None
    #: Per-object memo of derived constants (filled by the model modules).
    cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        """Validate every field (defaults from Table 1 where None)."""
        for spec in PARAMETER_SCHEMA:
            value = getattr(self, spec.attr)
            if value is None:
                value = spec.default
            object.__setattr__(self, spec.attr, _convert(spec, value))
        self._check_relations()

    def _check_relations(self):
        if self.dL_B >= self.L_B2:
            raise RobotParamsError(
                'robot.platform.dL_B = %r must be smaller than robot.platform.L_B2 = %r'
                % (self.dL_B, self.L_B2))
        if self.L_B2 >= self.L_A3:
            raise RobotParamsError(
                'robot.platform.L_B2 = %r must be smaller than robot.base.L_A3 = %r'
                % (self.L_B2, self.L_A3))
        if self.L_B1 >= math.hypot(self.L_A1, self.L_A2):
            raise RobotParamsError(
                'robot.platform.L_B1 = %r must be smaller than the base diagonal %r m'
                % (self.L_B1, math.hypot(self.L_A1, self.L_A2)))
        if self.theta_min >= self.theta_max:
            raise RobotParamsError(
                'robot.platform.theta_min = %r must be smaller than theta_max = %r'
                % (self.theta_min, self.theta_max))
        bad = np.nonzero(self.f_min >= self.f_max)[0]
        if bad.size:
            raise RobotParamsError(
                'robot.cables.f_min[%d] = %r must be smaller than f_max[%d] = %r'
                % (bad[0], self.f_min[bad[0]], bad[0], self.f_max[bad[0]]))
        bad = np.nonzero(self.l_min >= self.l_max)[0]
        if bad.size:
            raise RobotParamsError(
                'robot.cables.l_min[%d] = %r must be smaller than l_max[%d] = %r'
                % (bad[0], self.l_min[bad[0]], bad[0], self.l_max[bad[0]]))
        if not np.linalg.norm(self.g) > 0.0:
            raise RobotParamsError('robot.gravity must not be zero for a suspended robot')

    @property
    def calibrated(self):
        """Return True if any calibration offset is non-zero (else the nominal geometry)."""
        return any(bool(np.any(getattr(self, name) != 0.0)) for name in CALIBRATION_FIELDS)

    def without_calibration(self):
        """Return a copy with zero calibration offsets (the nominal geometry of Eq. 1-2)."""
        return self.replace(base_anchor_offsets=np.zeros((8, 3)),
                            platform_anchor_offsets=np.zeros((8, 3)),
                            length_offsets=np.zeros(8))

    @property
    def total_mass(self):
        """Return the mass of the moving platform [kg]."""
        return self.m_p1 + self.m_p2 + self.m_ee

    def replace(self, **changes):
        """
        Return a validated copy with some fields changed (plant/model mismatch, calibration).

        Field names are the attributes (``m_p1``, ``base_anchor_offsets``, ...);
        arrays may be given in their attribute shape (an (8, 3) anchor-offset
        array) or flat as in the parameter file (24 values).

        Raises
        ------
        RobotParamsError
            For an unknown field name or an invalid value.

        """
        unknown = sorted(set(changes) - set(_SPEC_BY_FIELD))
        if unknown:
            raise RobotParamsError('unknown robot parameter field(s) %s; known: %s'
                                   % (', '.join(unknown), ', '.join(_SPEC_BY_FIELD)))
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        values.update(changes)
        return RobotParams(**values)

    def to_parameter_dict(self):
        """Return the flat ``{dotted_name: value}`` dict of this object (see module doc)."""
        result = {}
        for spec in PARAMETER_SCHEMA:
            value = getattr(self, spec.attr)
            if spec.kind == 'scalar':
                result[spec.name] = float(value)
            elif spec.kind == 'anchors':
                result[spec.name] = [float(v) for v in np.reshape(value, 24)]
            elif spec.kind == 'inertia':
                result[spec.name] = [float(v) for v in _inertia_values(value)]
            else:
                result[spec.name] = [float(v) for v in value]
        return result


def default_robot_params():
    """Return the parameters of Table 1 (plus the documented drive defaults)."""
    return RobotParams()


def robot_parameter_dict(params=None):
    """
    Return the flat ``{dotted_name: value}`` parameter dict for node declaration.

    Values are Python floats or lists of Python floats (rclpy parameter types
    ``double`` and ``double_array``). ``params=None`` gives the defaults.
    """
    if params is None:
        params = default_robot_params()
    return params.to_parameter_dict()


def params_from_parameter_dict(values, allow_missing=True):
    """
    Build :class:`RobotParams` from a flat ``{dotted_name: value}`` dict.

    Parameters
    ----------
    values : dict
        Dotted names (``robot.base.L_A1``) to values; names outside the
        ``robot.`` namespace are ignored.
    allow_missing : bool
        If True, missing names take the default value. The optional
        calibration parameters (``robot.calibration.*``) may always be
        missing: zero offsets.

    Raises
    ------
    RobotParamsError
        For an unknown ``robot.*`` name, a missing one (if not allowed), an
        integer where a double is required, or an out-of-range value.

    """
    kwargs = {}
    for name, value in values.items():
        if not str(name).startswith(PARAMETER_PREFIX + '.'):
            continue
        spec = _SPEC_BY_NAME.get(name)
        if spec is None:
            raise RobotParamsError('unknown robot parameter %r; known: %s'
                                   % (name, ', '.join(_SPEC_BY_NAME)))
        items = value if isinstance(value, (list, tuple)) else [value]
        for item in items:
            if isinstance(item, int) and not isinstance(item, bool):
                raise RobotParamsError(
                    '%s: %r is an integer; write it as a double (e.g. %r) because '
                    'rclpy parameters are statically typed' % (name, item, float(item)))
        if value is None:
            raise RobotParamsError('%s is null: give a value (or leave the name out for '
                                   'the default)' % name)
        kwargs[spec.attr] = value
    if not allow_missing:
        missing = [spec.name for spec in PARAMETER_SCHEMA
                   if spec.attr not in kwargs and not spec.optional]
        if missing:
            raise RobotParamsError('missing robot parameter(s): %s' % ', '.join(missing))
    return RobotParams(**kwargs)


def load_robot_params(path=None, allow_missing=True):
    """
    Load and validate the robot parameters from a ROS 2 parameter file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        YAML file ``/**: ros__parameters: robot: ...`` (any node-name key is
        accepted; ``/**`` is preferred). None: the shipped default file.
    allow_missing : bool
        If True, keys not in the file take the Table 1 defaults (the
        calibration, ``robot.calibration.*``, is optional either way).

    Returns
    -------
    RobotParams

    Raises
    ------
    RobotParamsError
        Not UTF-8 YAML, wrong layout, not a robot parameter file (no
        ``robot`` section, other top-level names), a null, unknown key,
        integer for a double, ragged list, out-of-range value (the message
        names the file, the key and the range).
    OSError
        If the file cannot be read.

    """
    if path is None:
        path = DEFAULT_CONFIG_PATH
    tree = read_parameter_file(path, RobotParamsError, ROBOT_FILE)
    check_known_keys(tree, _SPEC_BY_NAME, path, RobotParamsError, noun='robot parameter')
    flat = flatten_parameters(tree[PARAMETER_PREFIX], PARAMETER_PREFIX)
    try:
        return params_from_parameter_dict(flat, allow_missing=allow_missing)
    except RobotParamsError as error:
        raise RobotParamsError('%s: %s' % (path, error)) from error


class _ParameterDumper(yaml.SafeDumper):
    """Safe YAML dumper writing lists in flow style (``[0.0, 0.0, -9.81]``), maps in block."""


_ParameterDumper.add_representer(
    list, lambda dumper, value: dumper.represent_sequence('tag:yaml.org,2002:seq', value,
                                                          flow_style=True))


def _parameter_tree(params):
    """Return the nested ``{'robot': {...}}`` tree of ``params`` (calibration if non-zero)."""
    tree = {}
    for name, value in params.to_parameter_dict().items():
        spec = _SPEC_BY_NAME[name]
        if spec.optional and not any(value):
            continue                       # zero offsets: nominal, leave them out
        node = tree
        parts = name.split('.')
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return tree


def write_robot_params(params, path, comment=None):
    """
    Write ``params`` as a robot parameter file that :func:`load_robot_params` reads back.

    Every value is written (doubles with their shortest exact representation,
    so the file reads back bitwise); the calibration section only where an
    offset is non-zero. The file is written to a temporary file beside
    ``path`` and renamed, so a reader never sees half a file.

    Parameters
    ----------
    params : RobotParams
        Parameters to write.
    path : str or os.PathLike
        Output file (``/**: ros__parameters: robot: ...``).
    comment : str, optional
        Text written as ``#`` comment lines at the top (e.g. how the file
        was made: the calibration's command, condition and residual).

    """
    if not isinstance(params, RobotParams):
        raise RobotParamsError('write_robot_params needs a RobotParams, got %r'
                               % type(params).__name__)
    document = {'/**': {'ros__parameters': _parameter_tree(params)}}
    header = ''
    if comment:
        header = ''.join('# %s\n' % line if line else '#\n'
                         for line in str(comment).splitlines())
    text = header + yaml.dump(document, Dumper=_ParameterDumper, sort_keys=False,
                              default_flow_style=False, width=99)
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix='.robot-', suffix='.yaml', dir=directory)
    try:
        with os.fdopen(handle, 'w', encoding='utf-8') as stream:
            stream.write(text)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
