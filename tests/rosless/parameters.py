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
Statically typed parameters as rclpy (Jazzy) declares and sets them.

- ``Parameter.Type.from_parameter_value`` infers the type the way rclpy does
  (including its quirk: an empty list is a BYTE_ARRAY);
- ``declare_parameter(name, default, descriptor)`` fixes the type from the
  default; an override of another type (YAML ``kp: 1`` against ``kp: 0.5``)
  raises :class:`InvalidParameterTypeException` at declaration, a value out of
  the descriptor's ``floating_point_range``/``integer_range`` raises
  :class:`InvalidParameterValueException`;
- ``set_parameters`` returns ``SetParametersResult(successful=False, reason)``
  for a wrong type, a read-only parameter, a value out of range or a rejection
  by an on-set callback, and raises :class:`ParameterNotDeclaredException` for
  an undeclared name;
- numeric array overrides read from a params file come back as
  ``array.array`` (``'d'``/``'q'``), as rclpy gives them, not as lists.

Overrides come from ROS 2 params files (``/**: ros__parameters: ...``, node
names with or without namespace, ``/**`` wildcards) or from dicts of the same
shape, and from ``--ros-args -p name:=value --params-file path``.
"""

import array
import enum
import math
import pathlib
import re

import yaml

from . import runtime


class ParameterException(Exception):
    """Base of the parameter exceptions (``rclpy.exceptions``)."""


class ParameterNotDeclaredException(ParameterException):
    """The parameter was not declared."""

    def __init__(self, parameters):
        super().__init__('Invalid access to undeclared parameter(s)', parameters)


class ParameterAlreadyDeclaredException(ParameterException):
    """The parameter was declared before."""

    def __init__(self, parameters):
        super().__init__('Parameter(s) already declared', parameters)


class InvalidParameterException(ParameterException):
    """The parameter name is invalid."""

    def __init__(self, parameter):
        super().__init__('Invalid parameter name', parameter)


class InvalidParameterValueException(ParameterException):
    """The value is rejected (range, callback)."""

    def __init__(self, parameter, value, reason):
        super().__init__('Invalid parameter value (%r) for parameter. Reason: %s'
                         % (value, reason), parameter)


class InvalidParameterTypeException(ParameterException):
    """The value's type differs from the declared type."""

    def __init__(self, desired_parameter, expected_type):
        super().__init__(
            "Trying to set parameter '%s' to '%r' of type '%s', expecting type '%s'"
            % (desired_parameter.name, desired_parameter.value,
               desired_parameter.type_.name, expected_type),
            desired_parameter.name)


class ParameterImmutableException(ParameterException):
    """The parameter is read-only."""

    def __init__(self, parameter):
        super().__init__('Attempted to modify read-only parameter', parameter)


class ParameterUninitializedException(ParameterException):
    """A statically typed parameter without a value was read."""

    def __init__(self, parameter_name):
        super().__init__("The parameter '%s' is not initialized" % parameter_name)


class NoParameterOverrideProvidedException(ParameterException):
    """A parameter declared with a type only has no override."""

    def __init__(self, parameter_name):
        super().__init__("No parameter override provided for '%s' when one was expected"
                         % parameter_name)


def _all(values, kind):
    return all(isinstance(v, kind) for v in values)


class ParameterType(enum.IntEnum):
    """``rclpy.parameter.Parameter.Type``."""

    NOT_SET = 0
    BOOL = 1
    INTEGER = 2
    DOUBLE = 3
    STRING = 4
    BYTE_ARRAY = 5
    BOOL_ARRAY = 6
    INTEGER_ARRAY = 7
    DOUBLE_ARRAY = 8
    STRING_ARRAY = 9

    @classmethod
    def from_parameter_value(cls, value):
        """Infer the type of a Python value exactly as rclpy does."""
        if value is None:
            return cls.NOT_SET
        if isinstance(value, bool):
            return cls.BOOL
        if isinstance(value, int):
            return cls.INTEGER
        if isinstance(value, float):
            return cls.DOUBLE
        if isinstance(value, str):
            return cls.STRING
        if isinstance(value, (list, tuple, array.array)):
            if _all(value, bytes):
                return cls.BYTE_ARRAY  # rclpy: an empty list lands here too
            if _all(value, bool):
                return cls.BOOL_ARRAY
            if _all(value, int):
                return cls.INTEGER_ARRAY
            if _all(value, float):
                return cls.DOUBLE_ARRAY
            if _all(value, str):
                return cls.STRING_ARRAY
        raise TypeError('The given value is not one of the allowed types: %r (%s)'
                        % (value, type(value).__name__))

    def check(self, value):
        """Whether ``value`` is of this type."""
        try:
            return ParameterType.from_parameter_value(value) == self or (
                self.is_array() and isinstance(value, (list, tuple, array.array))
                and len(value) == 0)
        except TypeError:
            return False

    def is_array(self):
        """Whether this is one of the array types."""
        return self >= ParameterType.BYTE_ARRAY


class Parameter:
    """
    A named, typed parameter value (``rclpy.parameter.Parameter``).

    ``Parameter(name, type_=None, value=None)``: the type is inferred from the
    value when not given; a given type must agree with the value.
    """

    Type = ParameterType

    def __init__(self, name, type_=None, value=None):
        if type_ is None:
            type_ = ParameterType.from_parameter_value(value)
        if not isinstance(type_, ParameterType):
            raise TypeError("type must be an instance of '%s'" % repr(ParameterType))
        if value is not None and not type_.check(value):
            raise ValueError("Type '%s' and value '%r' do not agree" % (type_, value))
        self._name = name
        self._type = type_
        self._value = value

    @property
    def name(self):
        """Parameter name."""
        return self._name

    @property
    def type_(self):
        """Parameter type."""
        return self._type

    @property
    def value(self):
        """Return the parameter value, None if not set."""
        return self._value

    def get_parameter_value(self):
        """Return an rcl_interfaces/ParameterValue message."""
        cls = runtime.message_class('rcl_interfaces/msg/ParameterValue')
        msg = cls(type=int(self._type))
        field = {
            ParameterType.BOOL: 'bool_value', ParameterType.INTEGER: 'integer_value',
            ParameterType.DOUBLE: 'double_value', ParameterType.STRING: 'string_value',
            ParameterType.BYTE_ARRAY: 'byte_array_value',
            ParameterType.BOOL_ARRAY: 'bool_array_value',
            ParameterType.INTEGER_ARRAY: 'integer_array_value',
            ParameterType.DOUBLE_ARRAY: 'double_array_value',
            ParameterType.STRING_ARRAY: 'string_array_value',
        }.get(self._type)
        if field is not None:
            value = self._value
            setattr(msg, field, list(value) if self._type.is_array() else value)
        return msg

    def to_parameter_msg(self):
        """Return an rcl_interfaces/Parameter message."""
        cls = runtime.message_class('rcl_interfaces/msg/Parameter')
        return cls(name=self._name, value=self.get_parameter_value())

    def __repr__(self):
        """Show name, type and value."""
        return 'Parameter(%r, %s, %r)' % (self._name, self._type.name, self._value)


def as_rclpy_value(value):
    """Convert a YAML/CLI value as rcl does (numeric arrays -> array.array)."""
    if isinstance(value, list):
        kind = ParameterType.from_parameter_value(value)
        if kind == ParameterType.DOUBLE_ARRAY:
            return array.array('d', value)
        if kind == ParameterType.INTEGER_ARRAY:
            return array.array('q', value)
        return list(value)
    ParameterType.from_parameter_value(value)
    return value


def _flatten(prefix, mapping, out):
    for key, value in mapping.items():
        name = '%s.%s' % (prefix, key) if prefix else str(key)
        if isinstance(value, dict):
            _flatten(name, value, out)
        else:
            out[name] = value


def _node_pattern_matches(pattern, fully_qualified_name):
    """Match a params-file node key ('/**', '/ns/node', 'node', '/**/node')."""
    if pattern in ('/**', '**'):
        return True
    regex = ''
    for token in pattern.strip('/').split('/'):
        if token == '**':
            regex += '(?:/[^/]+)*'
        elif token == '*':
            regex += '/[^/]+'
        else:
            regex += '/' + re.escape(token)
    return re.fullmatch(regex, fully_qualified_name) is not None


def overrides_from_params(document, fully_qualified_name):
    """
    Select the overrides of one node from a params-file document.

    Parameters
    ----------
    document : dict
        Parsed YAML ``{node_pattern: {'ros__parameters': {...}}}``.
    fully_qualified_name : str
        ``'/namespace/node'``.

    Returns
    -------
    dict
        Dotted parameter name -> rclpy-typed value, later patterns winning.

    Raises
    ------
    ValueError
        If the document is not in the params-file shape.

    """
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ValueError('a params file must map node names to {ros__parameters: ...}')
    result = {}
    for pattern, body in document.items():
        if not isinstance(body, dict) or 'ros__parameters' not in body:
            raise ValueError("params file entry %r lacks 'ros__parameters'" % (pattern,))
        if not _node_pattern_matches(str(pattern), fully_qualified_name):
            continue
        flat = {}
        _flatten('', body['ros__parameters'] or {}, flat)
        result.update({k: as_rclpy_value(v) for k, v in flat.items()})
    return result


def load_params_file(path):
    """Read a ROS 2 params file (YAML) into a document dict."""
    text = pathlib.Path(path).read_text(encoding='utf-8')
    return yaml.safe_load(text)


def parse_ros_args(args):
    """
    Parse the ``--ros-args`` part of a command line.

    Returns
    -------
    dict
        ``{'params': {name: value}, 'params_files': [paths], 'remaps': {from: to}}``.

    """
    result = {'params': {}, 'params_files': [], 'remaps': {}}
    if not args:
        return result
    args = list(args)
    in_ros = False
    index = 0
    while index < len(args):
        token = args[index]
        if token == '--ros-args':
            in_ros = True
        elif token == '--':
            in_ros = False
        elif in_ros and token in ('-p', '--param', '--params-file', '-r', '--remap'):
            if index + 1 >= len(args):
                raise ValueError('%s needs an argument' % token)
            argument = args[index + 1]
            index += 1
            if token == '--params-file':
                result['params_files'].append(argument)
            elif ':=' not in argument:
                raise ValueError('%s argument %r must be name:=value' % (token, argument))
            else:
                name, value = argument.split(':=', 1)
                if token in ('-p', '--param'):
                    result['params'][name] = as_rclpy_value(yaml.safe_load(value))
                else:
                    result['remaps'][name] = value
        index += 1
    return result


def _in_range(value, lo, hi, step):
    low, high = min(lo, hi), max(lo, hi)
    if value < low and not math.isclose(value, low, rel_tol=1e-12, abs_tol=1e-12):
        return False
    if value > high and not math.isclose(value, high, rel_tol=1e-12, abs_tol=1e-12):
        return False
    if step == 0 or math.isclose(value, high) or math.isclose(value, low):
        return True
    steps = round((value - low) / step)
    return math.isclose(low + steps * step, value, rel_tol=1e-9, abs_tol=1e-12)


def check_against_descriptor(parameter, descriptor, check_read_only):
    """
    Apply the rules of rclpy's ``Node._apply_descriptor``.

    Returns
    -------
    (bool, str)
        Success and the reason of a failure. A reason starting with
        'Wrong parameter type' is a type error.

    """
    if check_read_only and descriptor.read_only:
        return False, 'Trying to set a read-only parameter: %s.' % parameter.name
    if descriptor.dynamic_typing:
        descriptor.type = int(parameter.type_)
    elif parameter.type_ != ParameterType.NOT_SET and int(parameter.type_) != descriptor.type:
        if not (ParameterType(descriptor.type).is_array() and parameter.type_.is_array()
                and len(parameter.value) == 0):
            return False, ("Wrong parameter type, expected '%s' got '%s'"
                           % (ParameterType(descriptor.type), parameter.type_))
    if parameter.type_ == ParameterType.INTEGER and descriptor.integer_range:
        bound = descriptor.integer_range[0]
        if not _in_range(parameter.value, bound.from_value, bound.to_value, bound.step):
            return False, ('Parameter %s out of range. Min: %d, Max: %d, value: %d'
                           % (parameter.name, bound.from_value, bound.to_value,
                              parameter.value))
    if parameter.type_ == ParameterType.DOUBLE and descriptor.floating_point_range:
        bound = descriptor.floating_point_range[0]
        value = parameter.value
        if math.isnan(value) or not _in_range(value, bound.from_value, bound.to_value,
                                              bound.step):
            return False, ('Parameter %s out of range. Min: %r, Max: %r, value: %r'
                           % (parameter.name, bound.from_value, bound.to_value, value))
    return True, ''
