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
Typed ROS 2 parameters of the nodes, declared from the cores' schemas.

Every node declares the robot parameters (``robot.*``: the flat dict of
:func:`cdpr_kinematics.params.robot_parameter_dict`, one source for all nodes,
loaded from the shipped robot YAML by the launch file) plus its own options
(:class:`OptionSpec`). Each declaration carries a ``ParameterDescriptor`` with
the type, a description with the unit and, for scalars, a
``FloatingPointRange``/``IntegerRange`` from the core's validator. The values
are read back and validated by the core (:func:`params_from_parameter_dict`),
so a parameter of the wrong type (``1`` for a double) or out of range stops
the node at start with :class:`NodeParameterError` naming the key, the type
and the range.

The optional calibration (``robot.calibration.base_anchor_offsets``,
``platform_anchor_offsets``: 24 doubles each; ``length_offsets``: 8) is
declared like every robot parameter, as double arrays of zeros (the nominal
geometry). A calibrated robot file written by ``cdpr calibrate``
(:func:`cdpr_kinematics.params.write_robot_params`) is a complete robot file:
given as the params file instead of the shipped robot YAML (the launch
file's ``config:=``) it sets them. Arrays carry no range in ROS 2; the
core's validation (``|offset| <= 0.05 m``, finite, length) names the key.

rclpy is imported inside the functions (this module is imported by tests that
have no ROS); the node passes itself.
"""

import dataclasses
import math

from cdpr_kinematics import parameter_spec
from cdpr_kinematics import params as robot_params


class NodeParameterError(ValueError):
    """A node parameter has the wrong type or is out of range (message names both)."""


@dataclasses.dataclass(frozen=True)
class OptionSpec(parameter_spec.ParameterSpec):
    """
    One node option (not a robot parameter).

    The schema class :class:`cdpr_kinematics.parameter_spec.ParameterSpec`
    with ``choices``; constructed as ``OptionSpec(name, default, description,
    low, high, choices)``.

    Attributes
    ----------
    name : str
        Parameter name.
    default : bool, int, float, str or list
        Default value; its Python type fixes the ROS parameter type.
    description : str
        Meaning and unit.
    low, high : float, optional
        Inclusive range of a number.
    choices : tuple of str, optional
        Allowed values of a string.

    """

    choices: tuple = ()

    def check(self, value):
        """Return ``value`` if it has the right type and range, else raise NodeParameterError."""
        expected = type(self.default)
        if expected is float and (isinstance(value, bool) or not isinstance(value, float)):
            raise NodeParameterError('parameter %s must be a double (write %r with a decimal '
                                     'point), got %r' % (self.name, self.default, value))
        if expected is not float and not isinstance(value, expected):
            raise NodeParameterError('parameter %s must be of type %s, got %r'
                                     % (self.name, expected.__name__, value))
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value):
                raise NodeParameterError('parameter %s must be finite, got %r'
                                         % (self.name, value))
            if not self.in_range(value):
                raise NodeParameterError('parameter %s = %r is out of range %s'
                                         % (self.name, value, self.interval_text()))
        if self.choices and value not in self.choices:
            raise NodeParameterError('parameter %s = %r is not one of %s'
                                     % (self.name, value, ', '.join(self.choices)))
        return value


def _parameter_type(value):
    from rcl_interfaces.msg import ParameterType
    if isinstance(value, bool):
        return ParameterType.PARAMETER_BOOL
    if isinstance(value, int):
        return ParameterType.PARAMETER_INTEGER
    if isinstance(value, float):
        return ParameterType.PARAMETER_DOUBLE
    if isinstance(value, str):
        return ParameterType.PARAMETER_STRING
    if isinstance(value, (list, tuple)) and value:
        first = value[0]
        if isinstance(first, bool):
            return ParameterType.PARAMETER_BOOL_ARRAY
        if isinstance(first, int):
            return ParameterType.PARAMETER_INTEGER_ARRAY
        if isinstance(first, float):
            return ParameterType.PARAMETER_DOUBLE_ARRAY
        return ParameterType.PARAMETER_STRING_ARRAY
    raise NodeParameterError('cannot declare a parameter with default %r' % (value,))


def descriptor(name, default, description, low=None, high=None, read_only=False):
    """Return a ``rcl_interfaces/ParameterDescriptor`` with type, description and range."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    desc = ParameterDescriptor(name=name, type=_parameter_type(default),
                               description=description, read_only=read_only)
    if low is not None and high is not None and math.isfinite(low) and math.isfinite(high):
        if isinstance(default, float):
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(low), to_value=float(high), step=0.0)]
        elif isinstance(default, int) and not isinstance(default, bool):
            desc.integer_range = [IntegerRange(
                from_value=int(low), to_value=int(high), step=1)]
    return desc


def _declare(node, name, default, desc):
    """Declare one parameter; turn rclpy's type/range exceptions into NodeParameterError."""
    from rclpy import exceptions
    try:
        value = node.declare_parameter(name, default, desc).value
    except exceptions.InvalidParameterTypeException as error:
        raise NodeParameterError(
            'parameter %s has the wrong type (expected %s like %r): %s'
            % (name, type(default).__name__, default, error)) from None
    except exceptions.InvalidParameterValueException as error:
        raise NodeParameterError('parameter %s is out of range (%s): %s'
                                 % (name, desc.description, error)) from None
    if isinstance(default, list) and not isinstance(value, list):
        value = list(value)  # rclpy returns array parameters as array.array / tuples
    return value


def declare_parameter_dict(node, defaults, describe, read_only=True):
    """
    Declare a flat ``{dotted_name: default}`` dict; return the declared values.

    Parameters
    ----------
    node : rclpy.node.Node
        The node; overrides come from its parameter files.
    defaults : dict
        Dotted names to default values (their types fix the parameter types).
    describe : callable
        ``describe(name) -> (description, low, high)``; ``low``/``high`` None
        when the parameter has no scalar range.
    read_only : bool
        Declare read-only (model parameters are not changed at run time).

    Returns
    -------
    dict
        ``{dotted_name: value}`` as declared (overrides applied).

    """
    values = {}
    for name, default in defaults.items():
        text, low, high = describe(name)
        values[name] = _declare(node, name, default,
                                descriptor(name, default, text, low, high, read_only))
    return values


def declare_robot_parameters(node):
    """
    Declare every ``robot.*`` parameter on ``node`` and return the validated model.

    Parameters
    ----------
    node : rclpy.node.Node
        The node; overrides come from its parameter files (the robot YAML).

    Returns
    -------
    RobotParams
        Built by the core's validation from the declared values.

    Raises
    ------
    NodeParameterError
        Wrong type or out-of-range value, with the key and the allowed range.

    """
    specs = {spec.name: spec for spec in robot_params.PARAMETER_SCHEMA}

    def describe(name):
        spec = specs.get(name)
        if spec is None:
            return 'robot parameter', None, None
        text = '%s [%s], allowed %s' % (spec.description, spec.unit or '-', spec.range_text())
        if spec.kind == 'scalar':
            return text, spec.low, spec.high
        return text, None, None

    values = declare_parameter_dict(node, robot_params.robot_parameter_dict(), describe)
    try:
        return robot_params.params_from_parameter_dict(values, allow_missing=False)
    except robot_params.RobotParamsError as error:
        raise NodeParameterError('robot parameters: %s' % error) from None


def declare_options(node, specs):
    """
    Declare a node's options and return ``{name: value}`` after validation.

    Raises
    ------
    NodeParameterError
        Wrong type, out of range, or not one of the choices.

    """
    values = {}
    for spec in specs:
        text = spec.description
        if spec.choices:
            text += ' (one of: %s)' % ', '.join(spec.choices)
        elif spec.low is not None:
            text += ' (range %s)' % spec.interval_text()
        value = _declare(node, spec.name, spec.default,
                         descriptor(spec.name, spec.default, text, spec.low, spec.high))
        values[spec.name] = spec.check(value)
    return values
