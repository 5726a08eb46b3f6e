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
Gains and limits of the joint-space controller, loaded from a ROS 2 parameter file.

The file (default ``config/controller.yaml``) is a ROS 2 parameter file::

    /**:
      ros__parameters:
        controller:
          rate: 1000.0
          pid:
            kp: 100.0
            ...

Nested names become dotted parameter names (``controller.pid.kp``), exactly as the
controller node declares them (:func:`controller_parameter_dict`). Every key is
typed (a double must be written with a decimal point, as rclpy parameters are
statically typed) and range-checked; :class:`ControllerConfigError` names the key,
the value and the allowed range.

Units: cable lengths in m, torques in N m (motor side), tensions in N, times in s.
The PID gains map a cable-length error to a motor torque: kp [N m/m],
ki [N m/(m s)], kd [N m s/m].
"""

import dataclasses
import enum
import math
import os

from cdpr_kinematics import parameter_spec
from cdpr_kinematics.parameter_file import (check_known_keys, FileKind, flatten_parameters,
                                            read_parameter_file)

#: Path of the shipped default parameter file.
DEFAULT_CONFIG_PATH = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), 'config', 'controller.yaml')
PARAMETER_PREFIX = 'controller'
#: A controller parameter file holds the ``controller`` section and nothing else.
CONTROLLER_FILE = FileKind('controller parameter file', sections=(PARAMETER_PREFIX,),
                           required=(PARAMETER_PREFIX,),
                           example='cdpr_control/config/controller.yaml')


class ControllerConfigError(ValueError):
    """A controller parameter is missing, unknown, of the wrong type or out of range."""


class DerivativeOn(enum.Enum):
    """What the D term differentiates."""

    ERROR = 'error'               # d/dt (l_d - l): tracks the reference velocity
    MEASUREMENT = 'measurement'   # -d/dt l: no derivative kick on reference steps


class AntiWindup(enum.Enum):
    """Integrator anti-windup scheme."""

    CONDITIONAL = 'conditional'            # stop integrating while saturated outward
    BACK_CALCULATION = 'back_calculation'  # bleed the integrator by (u_sat - u) / T_t


class ErrorProjection(enum.Enum):
    """What part of the cable-length error the PID acts on (cdpr_control.error_projection)."""

    RANGE = 'range'   # P e: the lengths a pose can produce, range of dl/dq (3 of 8 left out)
    NONE = 'none'     # e: every cable on its own (fights geometric mismatch)


class EStopMode(enum.Enum):
    """Output in the quick-stop state."""

    HOLD = 'hold'   # gravity-holding torques of the current pose, immediately
    ZERO = 'zero'   # zero torque; the drives' quick stop / brakes hold the winches


@dataclasses.dataclass(frozen=True)
class ControllerConfig:
    """
    Validated controller configuration (see the module docstring for units).

    Attributes
    ----------
    rate : float
        Control rate [Hz].
    kp, ki, kd : float
        PID gains, same for the 8 cables [N m/m, N m/(m s), N m s/m].
    derivative_on : DerivativeOn
        Derivative of the error or of the measurement.
    derivative_filter_time : float
        Time constant of the first-order filter of the D term [s] (0 = none).
    anti_windup : AntiWindup
        Integrator anti-windup scheme.
    tracking_time : float
        Back-calculation time constant T_t [s].
    integral_limit : float
        Bound of the integral term [N m].
    error_projection : ErrorProjection
        PID on the error projected onto the range of dl/dq, or on the raw error.
    drive_feedforward : bool
        Feed forward winch inertia and friction (Eq. 60).
    tension_feedforward : bool
        Feed forward -r_w f_ff (platform dynamics + tension distribution).
    friction_velocity : float
        v_eps of the smoothed Coulomb sign tanh(l_dot / v_eps) [m/s].
    torque_max : float
        Bound of |tau| [N m].
    torque_rate_max : float
        Bound of |d tau / dt| [N m/s].
    tension_tolerance : float
        Tension guard: fault when an implied tension leaves
        [f_min - tol, f_max + tol] [N].
    feedback_timeout_periods : int
        Fault after this many periods without a new measurement.
    stop_ramp_time : float
        Duration of the stop (path deceleration and torque ramp to holding) [s].
    fault_ramp_time : float
        Duration of the torque ramp to the holding torques after a fault [s].
    estop_mode : EStopMode
        Output of the quick-stop state.
    start_tolerance : float
        Largest cable-length error accepted when a trajectory starts [m].
    start_blend_time : float
        Time over which that error is blended out of the reference [s] (0 = stepped).

    """

    rate: float = 1000.0
    kp: float = 100.0
    ki: float = 500.0
    kd: float = 2.0
    derivative_on: DerivativeOn = DerivativeOn.ERROR
    derivative_filter_time: float = 0.002
    anti_windup: AntiWindup = AntiWindup.BACK_CALCULATION
    tracking_time: float = 0.02
    integral_limit: float = 0.3
    error_projection: ErrorProjection = ErrorProjection.RANGE
    drive_feedforward: bool = True
    tension_feedforward: bool = True
    friction_velocity: float = 0.002
    torque_max: float = 2.0
    torque_rate_max: float = 200.0
    tension_tolerance: float = 3.0
    feedback_timeout_periods: int = 10
    stop_ramp_time: float = 0.3
    fault_ramp_time: float = 0.1
    estop_mode: EStopMode = EStopMode.HOLD
    start_tolerance: float = 0.005
    start_blend_time: float = 0.3

    def __post_init__(self):
        """Check every field against :data:`SCHEMA` (types and ranges)."""
        for spec in SCHEMA:
            object.__setattr__(self, spec.attr, spec.convert(getattr(self, spec.attr),
                                                             strict=False))

    @property
    def period(self):
        """Control period [s]."""
        return 1.0 / self.rate

    def replace(self, **changes):
        """Return a validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def to_parameter_dict(self):
        """Return ``{dotted_name: value}`` with ROS parameter types (float, int, bool, str)."""
        return {spec.name: spec.to_parameter(getattr(self, spec.attr)) for spec in SCHEMA}


@dataclasses.dataclass(frozen=True, kw_only=True)
class ParameterSpec(parameter_spec.ParameterSpec):
    """
    One controller parameter: dotted ROS name, field, type, range, unit.

    The schema class :class:`cdpr_kinematics.parameter_spec.ParameterSpec`
    (name, description, unit, interval; the defaults are
    :class:`ControllerConfig`'s) with the ControllerConfig field ``attr`` and
    the ``kind``: ``'double'``, ``'integer'``, ``'bool'`` or an Enum class (a
    string parameter restricted to the enum's values). Numbers are unbounded
    unless ``low``/``high`` say otherwise.
    """

    attr: str
    kind: object
    low: float = -math.inf
    high: float = math.inf

    def range_text(self):
        """Describe the allowed values."""
        if isinstance(self.kind, type) and issubclass(self.kind, enum.Enum):
            return 'one of %s' % ', '.join(repr(m.value) for m in self.kind)
        if self.kind == 'bool':
            return 'true or false'
        return super().range_text()

    def convert(self, value, strict=True):
        """
        Check and convert a value; raise ControllerConfigError if it is not allowed.

        ``strict`` applies the ROS typing rules to file values (a double written
        without a decimal point is an error there); fields set from Python accept
        ints for doubles.
        """
        where = '%s = %r' % (self.name, value)
        kind = self.kind
        if isinstance(kind, type) and issubclass(kind, enum.Enum):
            if isinstance(value, kind):
                return value
            try:
                return kind(value)
            except ValueError:
                raise ControllerConfigError('%s: must be %s' % (where, self.range_text())) \
                    from None
        if kind == 'bool':
            if not isinstance(value, bool):
                raise ControllerConfigError('%s: must be a bool (true/false)' % where)
            return value
        if isinstance(value, bool):
            raise ControllerConfigError('%s: must be a number in %s' % (where, self.range_text()))
        if kind == 'integer':
            if not isinstance(value, int):
                raise ControllerConfigError('%s: must be an integer in %s'
                                            % (where, self.range_text()))
            number = int(value)
        else:
            if strict and isinstance(value, int):
                raise ControllerConfigError(
                    '%s: must be a double (ROS parameters are typed: write %s.0)'
                    % (where, value))
            if strict and not isinstance(value, float):
                raise ControllerConfigError('%s: must be a double in %s'
                                            % (where, self.range_text()))
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ControllerConfigError('%s: must be a number in %s'
                                            % (where, self.range_text())) from None
        if not math.isfinite(number) or not self.in_range(number):
            raise ControllerConfigError('%s: out of range, allowed %s'
                                        % (where, self.range_text()))
        return number

    def to_parameter(self, value):
        """Return the value as the ROS parameter type."""
        if isinstance(value, enum.Enum):
            return value.value
        if self.kind == 'double':
            return float(value)
        return value


def _spec(name, attr, kind, low=-math.inf, high=math.inf, unit='', description=''):
    return ParameterSpec(name=PARAMETER_PREFIX + '.' + name, attr=attr, kind=kind, low=low,
                         high=high, unit=unit, description=description)


#: Every controller parameter, in file order.
SCHEMA = (
    _spec('rate', 'rate', 'double', 10.0, 10000.0, 'Hz', 'control rate'),
    _spec('pid.kp', 'kp', 'double', 0.0, 1.0e5, 'N m/m', 'proportional gain'),
    _spec('pid.ki', 'ki', 'double', 0.0, 1.0e7, 'N m/(m s)', 'integral gain'),
    _spec('pid.kd', 'kd', 'double', 0.0, 1.0e4, 'N m s/m', 'derivative gain'),
    _spec('pid.derivative_on', 'derivative_on', DerivativeOn,
          description='differentiate the error or the measurement'),
    _spec('pid.derivative_filter_time', 'derivative_filter_time', 'double', 0.0, 1.0, 's',
          'first-order filter time constant of the D term (0 = unfiltered)'),
    _spec('pid.anti_windup', 'anti_windup', AntiWindup, description='anti-windup scheme'),
    _spec('pid.tracking_time', 'tracking_time', 'double', 1.0e-4, 10.0, 's',
          'back-calculation time constant'),
    _spec('pid.integral_limit', 'integral_limit', 'double', 0.0, 100.0, 'N m',
          'bound of the integral term'),
    _spec('pid.error_projection', 'error_projection', ErrorProjection,
          description='PID on the length error a pose can produce (range) or on all of it '
                      '(none)'),
    _spec('feedforward.drive_train', 'drive_feedforward', 'bool',
          description='winch inertia and friction feedforward, Eq. (60)'),
    _spec('feedforward.tensions', 'tension_feedforward', 'bool',
          description='cable tension feedforward from dynamics + tension distribution'),
    _spec('feedforward.friction_velocity', 'friction_velocity', 'double', 1.0e-6, 1.0, 'm/s',
          'velocity scale of the smoothed Coulomb sign'),
    _spec('limits.torque_max', 'torque_max', 'double', 1.0e-3, 1000.0, 'N m',
          'motor torque bound'),
    _spec('limits.torque_rate_max', 'torque_rate_max', 'double', 1.0e-3, 1.0e6, 'N m/s',
          'motor torque rate bound'),
    _spec('limits.tension_tolerance', 'tension_tolerance', 'double', 0.0, 1000.0, 'N',
          'tolerance of the tension guard'),
    _spec('safety.feedback_timeout_periods', 'feedback_timeout_periods', 'integer', 1, 10000,
          'periods', 'periods without a new measurement before a fault'),
    _spec('safety.stop_ramp_time', 'stop_ramp_time', 'double', 1.0e-3, 10.0, 's',
          'duration of a stop'),
    _spec('safety.fault_ramp_time', 'fault_ramp_time', 'double', 0.0, 10.0, 's',
          'torque ramp to the holding torques after a fault'),
    _spec('safety.estop_mode', 'estop_mode', EStopMode,
          description='quick-stop output: holding torques or zero'),
    _spec('safety.start_tolerance', 'start_tolerance', 'double', 1.0e-5, 0.1, 'm',
          'largest cable-length error at the start of a trajectory'),
    _spec('safety.start_blend_time', 'start_blend_time', 'double', 0.0, 10.0, 's',
          'time over which the start error is blended out of the reference'),
)

_SPEC_BY_NAME = {spec.name: spec for spec in SCHEMA}


def default_controller_parameter_dict():
    """Return the defaults as ``{dotted_name: value}`` for the node to declare."""
    return ControllerConfig().to_parameter_dict()


def config_from_parameter_dict(values, allow_missing=True):
    """
    Build a ControllerConfig from ``{dotted_name: value}`` (file or node parameters).

    Unknown names are errors; missing names take the defaults unless
    ``allow_missing`` is false.
    """
    unknown = sorted(set(values) - set(_SPEC_BY_NAME))
    if unknown:
        raise ControllerConfigError('unknown controller parameter(s): %s (known: %s)'
                                    % (', '.join(unknown), ', '.join(_SPEC_BY_NAME)))
    missing = [spec.name for spec in SCHEMA if spec.name not in values]
    if missing and not allow_missing:
        raise ControllerConfigError('missing controller parameter(s): %s' % ', '.join(missing))
    fields = {spec.attr: spec.convert(values[spec.name]) for spec in SCHEMA
              if spec.name in values}
    return ControllerConfig(**fields)


def load_controller_config(path=None, allow_missing=True):
    """
    Load and validate a controller parameter file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        ROS 2 parameter file; None = the shipped ``config/controller.yaml``.
    allow_missing : bool
        Missing keys take their defaults.

    Returns
    -------
    ControllerConfig

    Raises
    ------
    ControllerConfigError
        Not UTF-8 YAML, not a controller parameter file (no ``controller``
        section, other top-level names), a null, an unknown key, a wrong type
        or an out-of-range value; the message names the file and the key.
    OSError
        The file cannot be read.

    """
    path = DEFAULT_CONFIG_PATH if path is None else os.fspath(path)
    tree = read_parameter_file(path, ControllerConfigError, CONTROLLER_FILE)
    check_known_keys(tree, _SPEC_BY_NAME, path, ControllerConfigError,
                     noun='controller parameter')
    values = flatten_parameters(tree[PARAMETER_PREFIX], PARAMETER_PREFIX)
    try:
        return config_from_parameter_dict(values, allow_missing=allow_missing)
    except ControllerConfigError as exc:
        raise ControllerConfigError('%s: %s' % (path, exc)) from None
