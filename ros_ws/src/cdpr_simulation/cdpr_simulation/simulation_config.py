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
Configuration of the simulation: plant settings, mismatch presets, offline-run rates.

Read from ``cdpr_simulation/config/simulation.yaml`` (a ROS 2 parameter file,
``/**: ros__parameters: {plant, mismatch, offline}``). A mismatch preset turns
the nominal robot parameters into the plant's: masses and inertias scaled by
``1 +- error`` (random sign, seeded, so the size of the error is exact), friction
likewise per axis, attachment points moved by up to ``attachment_error``, centres
of mass moved horizontally by ``com_offset``, encoder zeros off by up to
``home_length_error``, and the cable stiffness of the plant.

Attachment-point errors (``attachment_distribution``)
-----------------------------------------------------
Coincident points of Eq. (1)-(2) are one eyelet and move together: there are
8 distinct base points (a_i1, a_i2 per corner; a_i3 is another corner's a_i2)
and 8 distinct platform points (b_i1, b_i2 = b_i3).

* ``sphere`` (presets ``default``, ``none``): every distinct point moves by
  exactly ``attachment_error`` in a random direction.
* ``ball`` (presets ``geometry-1mm``, ``geometry-3mm``, a hand-built frame):
  every distinct point gets an offset uniform in the ball of radius r =
  ``attachment_error``; then the 7 components that no encoder measurement can
  see (gauges) are removed, as one defines the world frame by the measured
  base anchors and the platform frame by its points:

  (a) a common translation t of all base anchors (3),
  (b) a rotation alpha of all base anchors about the vertical axis through the
      origin of T_A (1),
  (c) a common vertical shift d of all platform points (1),
  (d) a rotation beta_s of each sub-platform's points about its local z axis
      through P (2; sub-platform s of cable i, ``geometry.SUBPLATFORM_OF_CABLE``).

  They are measured in the model's parametrisation of the 8 actuated cables
  (``geometry.ActuatedCableGeometry``): with Da_k, Db_k (8, 3) the offsets of
  the effective anchors a_k, 0b_k (pair midpoints, Eq. 30; single cables
  a_i3, 0b_i3), the cancelling motion (t, alpha) is the least-squares solution
  of ``min sum_k |Da_k + t + alpha z x a_k|^2`` (4 x 4 normal equations), and
  (d, beta_1, beta_2) that of ``min sum_k |Db_k + d z + beta_s(k) z x 0b_k|^2``;
  the linearised rigid motions ``Delta += t + alpha (-y, x, 0)`` (nominal x, y
  of each point) and ``Delta += d z + beta_s (-y, x, 0)`` are applied to ALL
  distinct points. Afterwards ``sum_k Da_k = 0``, ``sum_k (a_kx Da_ky - a_ky
  Da_kx) = 0``, ``sum_k Db_kz = 0`` and ``sum_{k in s} (b_kx Db_ky - b_ky Db_kx)
  = 0`` (exactly, as linear functions of the offsets). If a distinct point then
  lies further than r from its nominal position, all geometric offsets are
  scaled by one factor so that the largest is r (a linear map: the gauge
  components stay zero).

Home-length errors: the encoder of actuated cable k reads ``l_enc = (the
homed reading) + delta_k``, delta_k uniform in ``[-home_length_error,
+home_length_error]``, one per motor (a pair's two strands share one drum).
The homed reading is set at ``homing_pose`` (preset field; default: the start
pose of each run) with the NOMINAL parameters' inverse kinematics, so that with
a fixed homing pose the encoder zeros are a property of the plant (the preset
and seed), not of the run or of the controller's (possibly calibrated) model.
"""

import dataclasses
import math
import pathlib

from cdpr_kinematics import geometry
from cdpr_kinematics.parameter_file import FileKind, read_parameter_file
from cdpr_kinematics.validation import integer, real, real_array
import numpy as np

DEFAULT_CONFIG_PATH = pathlib.Path(__file__).resolve().parent / 'config' / 'simulation.yaml'


#: A simulation configuration: any of the three sections (a file given to
#: ``cdpr sim --sim-config`` overrides the shipped values it names).
SIMULATION_FILE = FileKind('simulation configuration', sections=('plant', 'mismatch', 'offline'),
                           require_any=True, example='cdpr_simulation/config/simulation.yaml')


class SimulationConfigError(ValueError):
    """The simulation configuration is malformed or a value is out of range."""


def _finite(name, value, low=-math.inf, high=math.inf, low_open=False):
    value = real(name, value, SimulationConfigError, finite=False)    # a real number first
    ok = math.isfinite(value) and value <= high and (value > low if low_open else value >= low)
    if not ok:
        bracket = '(' if low_open else '['
        raise SimulationConfigError('%s must be finite and in %s%g, %g], got %r'
                                    % (name, bracket, low, high, value))
    return value


def _offsets(name, value, shape=(4, 3, 3)):
    if value is None:
        array = np.zeros(shape)
    else:
        array = np.array(real_array(name, value, shape=shape, error=SimulationConfigError))
    if np.max(np.abs(array)) > 0.05:
        raise SimulationConfigError('%s must stay within 0.05 m, got %g m'
                                    % (name, np.max(np.abs(array))))
    array.setflags(write=False)
    return array


@dataclasses.dataclass(frozen=True, eq=False)
class PlantConfig:
    """
    Settings of the simulated robot that are not robot parameters.

    Attributes
    ----------
    cable_axial_stiffness : float
        E*A of one cable [N]; cable stiffness k = EA / (l0 + cable_dead_length).
    cable_dead_length : float
        Cable length between the winch drum and the exit point A_ij [m]; it
        stretches with the free span.
    cable_damping_time : float
        Kelvin-Voigt damping time beta [s]: d = beta * k.
    encoder_counts_per_revolution : int
        Motor encoder resolution [counts/rev].
    imu_noise_std, imu_bias : float
        White noise standard deviation and initial bias of the IMU yaw [rad].
    imu_bias_random_walk : float
        Bias random walk [rad/sqrt(s)].
    max_substep : float
        Largest integration substep [s].
    substep_omega_dt : float
        Bound on omega_max * h [1] used to choose the substep from the highest
        natural frequency of the linearised plant (symplectic Euler is stable
        for omega h < 2).
    rigid_body_period : float
        How often M, c, G of the platform are re-evaluated [s] (0 = every
        step); they change on the time scale of the motion.
    base_attachment_offsets, platform_attachment_offsets : ndarray, shape (4, 3, 3)
        Errors of the attachment points a_ij (base frame) and 0b_ij (platform
        frame) of the plant against Eq. (1)-(2) [m].
    home_length_offsets : ndarray, shape (8,)
        Encoder zero errors delta_k [m] (names.JOINT_NAMES order): the encoder
        of actuated cable k reads its homed length plus delta_k.

    """

    cable_axial_stiffness: float = 5.0e4
    cable_dead_length: float = 1.0
    cable_damping_time: float = 1.5e-4
    encoder_counts_per_revolution: int = 10000
    imu_noise_std: float = 0.0017
    imu_bias: float = 0.0087
    imu_bias_random_walk: float = 0.0
    max_substep: float = 5.0e-4
    substep_omega_dt: float = 0.8
    rigid_body_period: float = 0.01
    base_attachment_offsets: np.ndarray = None
    platform_attachment_offsets: np.ndarray = None
    home_length_offsets: np.ndarray = None

    def __post_init__(self):
        """Validate every field; freeze the offset arrays."""
        _finite('cable_axial_stiffness', self.cable_axial_stiffness, 1.0, 1e9)
        _finite('cable_dead_length', self.cable_dead_length, 0.0, 100.0)
        _finite('cable_damping_time', self.cable_damping_time, 0.0, 0.1)
        object.__setattr__(self, 'encoder_counts_per_revolution', integer(
            'encoder_counts_per_revolution', self.encoder_counts_per_revolution,
            SimulationConfigError, low=1, high=2 ** 31))
        _finite('imu_noise_std', self.imu_noise_std, 0.0, 1.0)
        _finite('imu_bias', self.imu_bias, -math.pi, math.pi)
        _finite('imu_bias_random_walk', self.imu_bias_random_walk, 0.0, 1.0)
        _finite('max_substep', self.max_substep, 0.0, 0.01, low_open=True)
        _finite('substep_omega_dt', self.substep_omega_dt, 0.0, 1.9, low_open=True)
        _finite('rigid_body_period', self.rigid_body_period, 0.0, 0.1)
        for name in ('cable_axial_stiffness', 'cable_dead_length', 'cable_damping_time',
                     'imu_noise_std', 'imu_bias', 'imu_bias_random_walk', 'max_substep',
                     'substep_omega_dt', 'rigid_body_period'):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ('base_attachment_offsets', 'platform_attachment_offsets'):
            object.__setattr__(self, name, _offsets(name, getattr(self, name)))
        object.__setattr__(self, 'home_length_offsets', _offsets(
            'home_length_offsets', self.home_length_offsets, shape=(8,)))

    def replace(self, **changes):
        """Return a validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)


_PRESET_FIELDS = ('mass_error', 'inertia_error', 'motor_inertia_error', 'friction_error',
                  'attachment_error', 'com_offset', 'cable_axial_stiffness',
                  'cable_damping_time', 'home_length_error')

#: Values of MismatchPreset.attachment_distribution (see the module docstring).
ATTACHMENT_DISTRIBUTIONS = ('sphere', 'ball')


@dataclasses.dataclass(frozen=True)
class MismatchPreset:
    """
    How the plant differs from the controller's model.

    Attributes
    ----------
    name : str
        Preset name.
    mass_error, inertia_error, motor_inertia_error, friction_error : float
        Relative errors [1] in [0, 0.9], each applied as a factor 1 +- error.
    attachment_error : float
        Distance by which every distinct attachment point is moved [m], in [0, 0.01].
    com_offset : float
        Horizontal offset of every centre of mass [m], in [0, 0.05].
    cable_axial_stiffness : float
        E*A of the plant's cables [N].
    cable_damping_time : float
        Kelvin-Voigt damping time of the plant's cables [s].
    attachment_distribution : str
        ``sphere`` (every distinct point moved by exactly ``attachment_error``)
        or ``ball`` (uniform in the ball, gauges removed; module docstring).
    home_length_error : float
        Bound of the encoder zero errors delta_k [m], in [0, 0.01].
    homing_pose : tuple of 5 floats or None
        Pose at which the plant's encoders are homed [m, m, m, rad, rad]
        (None: the start pose of each run).

    """

    name: str = 'none'
    mass_error: float = 0.0
    inertia_error: float = 0.0
    motor_inertia_error: float = 0.0
    friction_error: float = 0.0
    attachment_error: float = 0.0
    com_offset: float = 0.0
    cable_axial_stiffness: float = 2.0e6
    cable_damping_time: float = 5.0e-5
    attachment_distribution: str = 'sphere'
    home_length_error: float = 0.0
    homing_pose: tuple = None

    def __post_init__(self):
        """Validate the ranges."""
        if not isinstance(self.name, str) or not self.name:
            raise SimulationConfigError('mismatch preset name must be a non-empty string, '
                                        'got %r' % (self.name,))
        for name in ('mass_error', 'inertia_error', 'motor_inertia_error', 'friction_error'):
            _finite('mismatch %s.%s' % (self.name, name), getattr(self, name), 0.0, 0.9)
        _finite('mismatch %s.attachment_error' % self.name, self.attachment_error, 0.0, 0.01)
        _finite('mismatch %s.com_offset' % self.name, self.com_offset, 0.0, 0.05)
        _finite('mismatch %s.cable_axial_stiffness' % self.name, self.cable_axial_stiffness,
                1.0, 1e9)
        _finite('mismatch %s.cable_damping_time' % self.name, self.cable_damping_time, 0.0, 0.1)
        _finite('mismatch %s.home_length_error' % self.name, self.home_length_error, 0.0, 0.01)
        if self.attachment_distribution not in ATTACHMENT_DISTRIBUTIONS:
            raise SimulationConfigError(
                'mismatch %s.attachment_distribution must be one of %s, got %r'
                % (self.name, ', '.join(ATTACHMENT_DISTRIBUTIONS), self.attachment_distribution))
        if self.homing_pose is not None:
            pose = real_array('mismatch %s.homing_pose' % self.name, self.homing_pose,
                              shape=(5,), error=SimulationConfigError)
            object.__setattr__(self, 'homing_pose', tuple(float(v) for v in pose))
        for name in _PRESET_FIELDS:
            object.__setattr__(self, name, float(getattr(self, name)))


@dataclasses.dataclass(frozen=True)
class OfflineConfig:
    """
    Rates and phases of the offline run of the stack.

    Attributes
    ----------
    settle_time, final_hold_time : float
        Hold at the start pose before, and at the end pose after, the motion [s].
    control_rate : float
        Controller and plant step rate [Hz].
    fk_rate, imu_rate, tension_rate, diagnostics_rate : float
        Recording rates [Hz] (each a divisor of the control rate is advised).
    mismatch_seed : int
        Seed of the mismatch preset's signs and offsets.

    """

    settle_time: float = 0.5
    final_hold_time: float = 0.3
    control_rate: float = 1000.0
    fk_rate: float = 1000.0
    imu_rate: float = 250.0
    tension_rate: float = 250.0
    diagnostics_rate: float = 1.0
    mismatch_seed: int = 1

    def __post_init__(self):
        """Validate the ranges."""
        _finite('settle_time', self.settle_time, 0.0, 60.0)
        _finite('final_hold_time', self.final_hold_time, 0.0, 60.0)
        _finite('control_rate', self.control_rate, 10.0, 20000.0)
        for name in ('fk_rate', 'imu_rate', 'tension_rate', 'diagnostics_rate'):
            _finite(name, getattr(self, name), 0.0, self.control_rate, low_open=True)
        for name in ('settle_time', 'final_hold_time', 'control_rate', 'fk_rate', 'imu_rate',
                     'tension_rate', 'diagnostics_rate'):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, 'mismatch_seed', integer(
            'mismatch_seed', self.mismatch_seed, SimulationConfigError, low=0,
            high=2 ** 63 - 1))


@dataclasses.dataclass(frozen=True)
class SimulationConfig:
    """Everything in simulation.yaml: plant defaults, mismatch presets, offline run."""

    plant: PlantConfig
    presets: dict
    offline: OfflineConfig

    def preset(self, name):
        """Return the mismatch preset ``name`` (raises SimulationConfigError if unknown)."""
        if name not in self.presets:
            raise SimulationConfigError('unknown mismatch preset %r (allowed: %s)'
                                        % (name, ', '.join(sorted(self.presets))))
        return self.presets[name]


def _section(data, key, path):
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise SimulationConfigError('%s: %r must be a mapping' % (path, key))
    return value


def _build(cls, values, path, prefix, internal=(), extra=None):
    fields = {f.name for f in dataclasses.fields(cls)} - set(internal)
    unknown = sorted(set(values) - fields)
    if unknown:
        raise SimulationConfigError('%s: unknown %s parameter(s) %s (allowed: %s)'
                                    % (path, prefix, ', '.join(unknown),
                                       ', '.join(sorted(fields))))
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    for name, value in values.items():
        if isinstance(defaults.get(name), float) and type(value) is int:
            # ROS 2 parameters are statically typed: 1 is an integer, not a double.
            raise SimulationConfigError('%s: %s.%s = %r is an integer; write a double (%r)'
                                        % (path, prefix, name, value, float(value)))
    try:
        return cls(**values, **(extra or {}))
    except (TypeError, SimulationConfigError) as error:
        raise SimulationConfigError('%s: %s: %s' % (path, prefix, error)) from None


def _merge(base, update):
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def load_simulation_config(path=None):
    """
    Read a simulation configuration file.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        ROS 2 parameter file; its values override those of the shipped
        ``config/simulation.yaml`` (so a file may set only a few). None reads the
        shipped file alone.

    Returns
    -------
    SimulationConfig

    Raises
    ------
    SimulationConfigError
        Not UTF-8 YAML, not a simulation configuration (none of the sections
        ``plant``, ``mismatch``, ``offline``, or other top-level names), a
        null, unknown keys, wrong types or values out of range; the message
        names the file and the key.
    OSError
        The file cannot be read.

    """
    data = read_parameter_file(DEFAULT_CONFIG_PATH, SimulationConfigError, SIMULATION_FILE)
    if path is not None:
        path = pathlib.Path(path)
        data = _merge(data, read_parameter_file(path, SimulationConfigError, SIMULATION_FILE))
    else:
        path = DEFAULT_CONFIG_PATH
    # The attachment-point offsets are set by apply_mismatch, not by a file
    # (a ROS 2 parameter cannot hold a (4, 3, 3) array).
    plant = _build(PlantConfig, _section(data, 'plant', path), path, 'plant',
                   internal=('base_attachment_offsets', 'platform_attachment_offsets',
                             'home_length_offsets'))
    presets = {}
    for name, values in _section(data, 'mismatch', path).items():
        if not isinstance(values, dict):
            raise SimulationConfigError('%s: mismatch.%s must be a mapping' % (path, name))
        presets[name] = _build(MismatchPreset, values, path, 'mismatch.%s' % name,
                               internal=('name',), extra={'name': name})
    if 'none' not in presets:
        presets['none'] = MismatchPreset(name='none')
    offline = _build(OfflineConfig, _section(data, 'offline', path), path, 'offline')
    return SimulationConfig(plant=plant, presets=presets, offline=offline)


#: (i, j) of the physical cables behind each actuated cable (0-based, names.JOINT_NAMES
#: order): a pair's midpoint (Eq. 30), a single cable's own point. The one pair map
#: of Eq. (33) is geometry.ACTUATED_TO_PHYSICAL.
ACTUATED_TO_PHYSICAL = geometry.ACTUATED_TO_PHYSICAL

#: Names of the 7 gauge components (module docstring), in gauge_components order.
GAUGE_NAMES = ('base translation x', 'base translation y', 'base translation z',
               'base rotation about z', 'platform vertical shift',
               'sub-platform 1 rotation about z', 'sub-platform 2 rotation about z')


def _coincident_groups(points):
    """Return the groups (lists of flat indices 0..11) of coincident points (Eq. 1-2)."""
    flat = np.asarray(points, dtype=float).reshape(12, 3)
    groups, done = [], np.zeros(12, dtype=bool)
    for k in range(12):
        if not done[k]:
            same = np.all(np.abs(flat - flat[k]) < 1e-9, axis=1)
            groups.append(np.flatnonzero(same))
            done |= same
    return groups


def _point_offsets(points, radius, rng):
    """Offsets (4, 3, 3) [m] moving each DISTINCT point of ``points`` by ``radius``."""
    offsets = np.zeros((12, 3))
    for same in _coincident_groups(points):
        direction = rng.standard_normal(3)
        offsets[same] = radius * direction / np.linalg.norm(direction)
    return offsets.reshape(4, 3, 3)


def _ball_offsets(points, radius, rng):
    """Offsets (4, 3, 3) [m], each DISTINCT point's uniform in the ball of ``radius``."""
    offsets = np.zeros((12, 3))
    for same in _coincident_groups(points):
        direction = rng.standard_normal(3)
        offsets[same] = (radius * rng.random() ** (1.0 / 3.0)
                         * direction / np.linalg.norm(direction))
    return offsets.reshape(4, 3, 3)


def effective_anchor_offsets(base_offsets, platform_offsets):
    """
    Offsets of the model's 8 actuated-cable anchors from those of the 12 points.

    Parameters
    ----------
    base_offsets, platform_offsets : array_like, shape (4, 3, 3)
        Offsets of a_ij (T_A) and 0b_ij (sub-platform frames) [m].

    Returns
    -------
    da, db : ndarray, shape (8, 3)
        Offsets of a_k and 0b_k [m]: a pair's the mean of its two points (the
        midpoints of Eq. 30), a single cable's its own point's.

    """
    base = np.asarray(base_offsets, dtype=float)
    platform = np.asarray(platform_offsets, dtype=float)
    da, db = np.empty((8, 3)), np.empty((8, 3))
    for k, members in enumerate(ACTUATED_TO_PHYSICAL):
        da[k] = np.mean([base[i, j] for i, j in members], axis=0)
        db[k] = np.mean([platform[i, j] for i, j in members], axis=0)
    return da, db


def _gauge_matrices(params):
    """Gauge directions (24, 4) of the base and (24, 3) of the platform anchor offsets."""
    cables = geometry.actuated_cable_geometry(params)
    base = np.zeros((8, 3, 4))
    platform = np.zeros((8, 3, 3))
    for k in range(8):
        ax, ay = cables.a[k, 0], cables.a[k, 1]
        bx, by = cables.b_local[k, 0], cables.b_local[k, 1]
        base[k, :, :3] = np.eye(3)                        # (a) translation
        base[k, :, 3] = (-ay, ax, 0.0)                    # (b) z x a_k
        platform[k, 2, 0] = 1.0                           # (c) vertical shift
        platform[k, :, 1 + geometry.SUBPLATFORM_OF_CABLE[k]] = (-by, bx, 0.0)   # (d)
    return base.reshape(24, 4), platform.reshape(24, 3)


def gauge_components(params, base_offsets, platform_offsets):
    """
    Return the 7 components of the offsets that no encoder measurement sees (module doc).

    Parameters
    ----------
    params : RobotParams
        Nominal parameters (the model's parametrisation of the anchors).
    base_offsets, platform_offsets : array_like, shape (4, 3, 3)
        Offsets of the 12 base and 12 platform points [m].

    Returns
    -------
    ndarray, shape (7,)
        ``G^T (Da, Db)``, names :data:`GAUGE_NAMES`: sum_k Da_k (3) [m],
        sum_k (a_kx Da_ky - a_ky Da_kx) [m^2], sum_k Db_kz [m] and, per
        sub-platform, sum_k (b_kx Db_ky - b_ky Db_kx) [m^2].

    """
    da, db = effective_anchor_offsets(base_offsets, platform_offsets)
    g_base, g_platform = _gauge_matrices(params)
    return np.concatenate([g_base.T @ da.ravel(), g_platform.T @ db.ravel()])


def remove_gauges(params, base_offsets, platform_offsets):
    """
    Remove the 7 gauge components by linearised rigid motions of all points.

    Parameters
    ----------
    params : RobotParams
        Nominal parameters.
    base_offsets, platform_offsets : array_like, shape (4, 3, 3)
        Offsets of the 12 base and 12 platform points [m].

    Returns
    -------
    base, platform : ndarray, shape (4, 3, 3)
        The offsets after ``Delta += t + alpha (-y, x, 0)`` (base) and ``Delta +=
        d z + beta_s (-y, x, 0)`` (platform, per sub-platform), (t, alpha) and
        (d, beta_1, beta_2) the least-squares cancelling motions of the effective
        anchors; :func:`gauge_components` of the result is zero to rounding.

    """
    da, db = effective_anchor_offsets(base_offsets, platform_offsets)
    g_base, g_platform = _gauge_matrices(params)
    move_base = -np.linalg.lstsq(g_base, da.ravel(), rcond=None)[0]            # t, alpha
    move_platform = -np.linalg.lstsq(g_platform, db.ravel(), rcond=None)[0]    # d, beta_s
    base = np.array(base_offsets, dtype=float)
    platform = np.array(platform_offsets, dtype=float)
    a_all = geometry.base_attachment_points(params)
    b_all = geometry.platform_attachment_points_local(params)
    t, alpha = move_base[:3], move_base[3]
    d, beta = move_platform[0], move_platform[1:]
    for i in range(4):
        for j in range(3):
            x, y = a_all[i, j, 0], a_all[i, j, 1]
            base[i, j] += t + alpha * np.array([-y, x, 0.0])
            x, y = b_all[i, j, 0], b_all[i, j, 1]
            platform[i, j] += (np.array([0.0, 0.0, d])
                               + beta[geometry.SUBPLATFORM_OF_CABLE[i]] * np.array([-y, x, 0.0]))
    return base, platform


def _gauge_free_offsets(params, radius, rng):
    """Ball offsets of all distinct points, gauges removed, scaled to at most ``radius``."""
    base = _ball_offsets(geometry.base_attachment_points(params), radius, rng)
    platform = _ball_offsets(geometry.platform_attachment_points_local(params), radius, rng)
    base, platform = remove_gauges(params, base, platform)
    largest = max(np.max(np.linalg.norm(base, axis=-1)),
                  np.max(np.linalg.norm(platform, axis=-1)))
    if largest > radius:
        base *= radius / largest
        platform *= radius / largest
    return base, platform


def apply_mismatch(params, plant_config, preset, seed=1):
    """
    Plant parameters and plant settings from the nominal ones, for a mismatch preset.

    Parameters
    ----------
    params : RobotParams
        The nominal robot parameters (the plant is built from them).
    plant_config : PlantConfig
        Plant settings (encoder, IMU, integration) to start from.
    preset : MismatchPreset
        The mismatch to apply.
    seed : int
        Seed of the random signs, offsets and encoder zero errors.

    Returns
    -------
    plant_params : RobotParams
        Perturbed copy made with ``params.replace`` (validated by the model library).
    plant_config : PlantConfig
        Copy with the preset's cable properties, attachment-point offsets and
        encoder zero errors (module docstring).

    """
    rng = np.random.default_rng(seed)

    def sign(shape=()):
        return np.where(rng.random(shape) < 0.5, -1.0, 1.0)

    changes = {}
    for mass, inertia, com in (('m_p1', 'I_c1', 'c_p1'), ('m_p2', 'I_c2', 'c_p2'),
                               ('m_ee', 'I_ce', 'c_ee')):
        changes[mass] = float(getattr(params, mass)) * (1.0 + preset.mass_error * sign())
        changes[inertia] = (np.asarray(getattr(params, inertia), dtype=float)
                            * (1.0 + preset.inertia_error * sign()))
        angle = rng.uniform(0.0, 2.0 * np.pi)
        changes[com] = (np.asarray(getattr(params, com), dtype=float)
                        + preset.com_offset * np.array([np.cos(angle), np.sin(angle), 0.0]))
    changes['I_m'] = (np.asarray(params.I_m, dtype=float)
                      * (1.0 + preset.motor_inertia_error * sign(8)))
    changes['K_c'] = np.asarray(params.K_c, dtype=float) * (1.0 + preset.friction_error * sign(8))
    changes['K_v'] = np.asarray(params.K_v, dtype=float) * (1.0 + preset.friction_error * sign(8))
    plant_params = params.replace(**changes)
    if preset.attachment_distribution == 'ball':
        base, platform = _gauge_free_offsets(params, preset.attachment_error, rng)
    else:
        base = _point_offsets(geometry.base_attachment_points(params),
                              preset.attachment_error, rng)
        platform = _point_offsets(geometry.platform_attachment_points_local(params),
                                  preset.attachment_error, rng)
    # Drawn last: the draws before it (and so the presets without it) are unchanged.
    home = rng.uniform(-preset.home_length_error, preset.home_length_error, 8)
    config = plant_config.replace(
        cable_axial_stiffness=preset.cable_axial_stiffness,
        cable_damping_time=preset.cable_damping_time,
        base_attachment_offsets=base, platform_attachment_offsets=platform,
        home_length_offsets=home)
    return plant_params, config
