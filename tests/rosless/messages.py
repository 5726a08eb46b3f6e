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
Typed message classes generated from the real .msg/.srv/.action texts.

The classes behave like rosidl_generator_py's with ``ROS_PYTHON_CHECK_FIELDS=1``:

- ``__slots__``: setting an unknown attribute raises AttributeError, an unknown
  constructor keyword raises :class:`FieldCheckError` (rclpy: AssertionError);
- every assignment is type checked (:class:`FieldCheckError`, which is an
  AssertionError like rclpy's and also a TypeError/ValueError):
  float32/float64 take Python ``float`` only (not int), integers take ``int``
  in the type's range, bool takes ``bool``, string takes ``str`` (bounded
  strings checked), byte takes a length-1 ``bytes``, nested fields take an
  instance of exactly that message class;
- fixed numeric arrays (``float64[8]``) are stored as numpy arrays: a numpy
  array of that dtype and size is taken as is, any other sequence must have the
  exact length and typed elements;
- numeric sequences (``float64[]``, ``uint8[<=4]``) are stored as
  ``array.array``: an array.array of the right typecode is taken, or a
  list/tuple of typed elements; a numpy array is refused, as rclpy's check
  refuses it (it is not a ``collections.abc.Sequence``): use ``.tolist()``;
- sequences of strings, bools, bytes and nested messages are lists;
- bounded sequences check the bound.

One deliberate difference, stricter than rclpy: with ``strict_numpy_scalars``
(the default) a numpy scalar (``numpy.float64``, a float subclass that rclpy
lets through) is refused in a scalar field, so that node code converts with
``float()`` at the boundary and never ships numpy types inside messages.

:func:`check_message` re-checks a whole message (the harness calls it at
publish time), which catches lists mutated after assignment.
"""

import array
import collections.abc
import math
import re

from cdpr_recording.ros_interfaces.msg_parser import (BOUNDED, Field, FieldType, FIXED,
                                                      INTEGER_RANGES, MessageSpec, PRIMITIVE_TYPES,
                                                      SCALAR, split_type_name)
import numpy

_FLOAT_MAX = {'float32': 3.4028234663852886e+38, 'float64': 1.7976931348623157e+308}
_TYPECODES = {
    'float32': 'f', 'float64': 'd', 'int8': 'b', 'uint8': 'B', 'char': 'B',
    'int16': 'h', 'uint16': 'H', 'int32': 'i', 'uint32': 'I', 'int64': 'q', 'uint64': 'Q',
}
_DTYPES = {
    'float32': numpy.float32, 'float64': numpy.float64, 'int8': numpy.int8,
    'uint8': numpy.uint8, 'char': numpy.uint8, 'int16': numpy.int16, 'uint16': numpy.uint16,
    'int32': numpy.int32, 'uint32': numpy.uint32, 'int64': numpy.int64, 'uint64': numpy.uint64,
}
_IDL_NAMES = {
    'bool': 'boolean', 'byte': 'octet', 'char': 'uint8', 'float32': 'float',
    'float64': 'double', 'string': 'string', 'wstring': 'wstring',
}


class FieldCheckError(AssertionError, TypeError, ValueError):
    """A value does not fit its message field (rclpy raises AssertionError)."""


def _snake(name):
    """Convert a CamelCase name to snake_case, as rosidl names the modules."""
    return re.sub(r'(?<!^)(?=[A-Z])', '_', name).lower()


def _is_sequence(value):
    """Mirror rclpy's accepted containers: Sequence/Set/UserList, not str."""
    return (isinstance(value, (collections.abc.Sequence, collections.abc.Set,
                               collections.UserList))
            and not isinstance(value, (str, collections.UserString)))


class _Checker:
    """Type checks of one message factory (holds the strictness option)."""

    def __init__(self, factory, strict_numpy_scalars):
        self.factory = factory
        self.strict_numpy_scalars = strict_numpy_scalars

    def element(self, field_type, value, where, scalar):
        """Check one scalar or array element; return the value to store."""
        base = field_type.base
        if base not in PRIMITIVE_TYPES:
            cls = self.factory.message_class(base)
            if not isinstance(value, cls):
                raise FieldCheckError('%s must be of type %s, got %s'
                                      % (where, _pretty(base), type(value).__name__))
            return value
        if base == 'bool':
            if not isinstance(value, bool):
                raise FieldCheckError('%s must be of type bool, got %s'
                                      % (where, type(value).__name__))
            return value
        if base in ('float32', 'float64'):
            if not isinstance(value, float) or (
                    scalar and self.strict_numpy_scalars and isinstance(value, numpy.generic)):
                raise FieldCheckError(
                    '%s must be of type float (a Python float; %s given%s)'
                    % (where, type(value).__name__,
                       ', convert with float()' if isinstance(
                           value, (int, numpy.generic)) else ''))
            limit = _FLOAT_MAX[base]
            if (value < -limit or value > limit) and not math.isinf(value):
                raise FieldCheckError('%s must be a %s in [%g, %g], got %r'
                                      % (where, base, -limit, limit, value))
            return value
        if base in INTEGER_RANGES:
            if not isinstance(value, int) or isinstance(value, numpy.generic):
                raise FieldCheckError('%s must be of type int (%s), got %s'
                                      % (where, base, type(value).__name__))
            lo, hi = INTEGER_RANGES[base]
            if not lo <= value <= hi:
                raise FieldCheckError('%s must be an integer in [%d, %d] (%s), got %d'
                                      % (where, lo, hi, base, value))
            return value
        if base == 'byte':
            if not isinstance(value, bytes) or len(value) != 1:
                raise FieldCheckError('%s must be of type bytes of length 1 (byte), got %r'
                                      % (where, value))
            return value
        if not isinstance(value, str):
            raise FieldCheckError('%s must be of type str, got %s'
                                  % (where, type(value).__name__))
        if field_type.string_bound is not None and len(value) > field_type.string_bound:
            raise FieldCheckError('%s must be a string of at most %d characters, got %d'
                                  % (where, field_type.string_bound, len(value)))
        return value

    def value(self, field_type, value, where):
        """Check a field value; return the object to store (rclpy's storage types)."""
        if field_type.array == SCALAR:
            return self.element(field_type, value, where, scalar=True)
        numeric = field_type.base in _TYPECODES
        if field_type.array == FIXED and numeric:
            if isinstance(value, numpy.ndarray):
                dtype = numpy.dtype(_DTYPES[field_type.base])
                if value.dtype != dtype:
                    raise FieldCheckError('%s numpy.ndarray must have the dtype %s, got %s'
                                          % (where, dtype, value.dtype))
                if value.ndim != 1 or value.size != field_type.size:
                    raise FieldCheckError('%s numpy.ndarray must have the shape (%d,), got %s'
                                          % (where, field_type.size, value.shape))
                return value
            items = self._items(field_type, value, where)
            return numpy.array(items, dtype=_DTYPES[field_type.base])
        if numeric:
            typecode = _TYPECODES[field_type.base]
            if isinstance(value, array.array):
                if value.typecode != typecode:
                    raise FieldCheckError(
                        "%s array.array must have the type code of '%s', got '%s'"
                        % (where, typecode, value.typecode))
                self._check_length(field_type, len(value), where)
                return value
            if isinstance(value, numpy.ndarray):
                raise FieldCheckError(
                    '%s must be a set or sequence (%s); a numpy.ndarray is not one '
                    '(rclpy with ROS_PYTHON_CHECK_FIELDS=1 refuses it): pass .tolist() '
                    "or array.array('%s', ...)" % (where, field_type, typecode))
            return array.array(typecode, self._items(field_type, value, where))
        return list(self._items(field_type, value, where))

    def _check_length(self, field_type, length, where):
        if field_type.array == FIXED and length != field_type.size:
            raise FieldCheckError('%s must have exactly %d elements (%s), got %d'
                                  % (where, field_type.size, field_type, length))
        if field_type.array == BOUNDED and length > field_type.size:
            raise FieldCheckError('%s must have at most %d elements (%s), got %d'
                                  % (where, field_type.size, field_type, length))

    def _items(self, field_type, value, where):
        if not _is_sequence(value):
            raise FieldCheckError('%s must be a set or sequence (%s), got %s'
                                  % (where, field_type, type(value).__name__))
        items = list(value)
        self._check_length(field_type, len(items), where)
        element = field_type.element
        for index, item in enumerate(items):
            self.element(element, item, '%s[%d]' % (where, index), scalar=False)
        return items


def _pretty(full_name):
    return full_name.replace('/msg/', '/')


def _default_value(factory, field):
    """Fresh default of a field, the way rclpy initialises it."""
    field_type = field.field_type
    if field.default is not None:
        if field_type.is_array:
            return factory.checker.value(field_type, list(field.default), field.name)
        return field.default
    if field_type.array == SCALAR:
        if not field_type.is_primitive:
            return factory.message_class(field_type.base)()
        return {'bool': False, 'byte': b'\x00', 'string': '', 'wstring': '',
                'float32': 0.0, 'float64': 0.0}.get(field_type.base, 0)
    if field_type.array == FIXED:
        if field_type.base in _DTYPES:
            return numpy.zeros(field_type.size, dtype=_DTYPES[field_type.base])
        element = Field(field.name, field_type.element)
        return [_default_value(factory, element) for _ in range(field_type.size)]
    if field_type.base in _TYPECODES:
        return array.array(_TYPECODES[field_type.base])
    return []


def _idl_type(field_type):
    base = field_type.base
    text = _IDL_NAMES.get(base, base if base in _TYPECODES else _pretty(base))
    if field_type.string_bound is not None:
        text = '%s<%d>' % (text, field_type.string_bound)
    if field_type.array == FIXED:
        return '%s[%d]' % (text, field_type.size)
    if field_type.array == BOUNDED:
        return 'sequence<%s, %d>' % (text, field_type.size)
    if field_type.array != SCALAR:
        return 'sequence<%s>' % text
    return text


def _copy_value(value):
    if isinstance(value, numpy.ndarray):
        return value.copy()
    if isinstance(value, array.array):
        return array.array(value.typecode, value)
    if isinstance(value, list):
        return [_copy_value(v) for v in value]
    if isinstance(value, RosMessage):
        return value.copy()
    return value


def _equal(a, b):
    if isinstance(a, numpy.ndarray) or isinstance(b, numpy.ndarray):
        return numpy.array_equal(numpy.asarray(a), numpy.asarray(b))
    if isinstance(a, array.array) and isinstance(b, array.array):
        return a.typecode == b.typecode and a == b
    return a == b


class RosMessage:
    """Base class of the generated messages (fields live in ``__slots__``)."""

    __slots__ = ()
    _spec = None
    _factory = None
    _type_name = ''

    def __init__(self, **kwargs):
        unknown = [k for k in kwargs if '_' + k not in self.__slots__]
        if unknown:
            raise FieldCheckError('Invalid arguments passed to constructor of %s: %s'
                                  % (self._type_name, ', '.join(sorted(unknown))))
        for field in self._spec.fields:
            if field.name in kwargs:
                setattr(self, field.name, kwargs[field.name])
            else:
                object.__setattr__(self, '_' + field.name,
                                   _default_value(self._factory, field))

    @classmethod
    def get_fields_and_field_types(cls):
        """Return ``{field: idl type}`` like rclpy's generated classes."""
        return {f.name: _idl_type(f.field_type) for f in cls._spec.fields}

    def copy(self):
        """Return a deep copy, which is what a subscriber in another process receives."""
        other = self.__class__.__new__(self.__class__)
        for slot in self.__slots__:
            object.__setattr__(other, slot, _copy_value(object.__getattribute__(self, slot)))
        return other

    def __deepcopy__(self, memo):
        """Support copy.deepcopy through :meth:`copy`."""
        return self.copy()

    def __eq__(self, other):
        """Compare field by field, as rclpy does."""
        if not isinstance(other, self.__class__):
            return False
        return all(_equal(getattr(self, f.name), getattr(other, f.name))
                   for f in self._spec.fields)

    __hash__ = None

    def __repr__(self):
        """Show the type and fields like rclpy."""
        args = ', '.join('%s=%r' % (f.name, getattr(self, f.name)) for f in self._spec.fields)
        return '%s.%s(%s)' % (self.__class__.__module__, self.__class__.__name__, args)


def check_message(message, where=None):
    """
    Re-check every field of a message recursively (publish-time check).

    Raises
    ------
    FieldCheckError
        Naming the field path, the expected type and what was found.

    """
    if not isinstance(message, RosMessage):
        raise FieldCheckError('%s is not a generated message (%s)'
                              % (where or 'message', type(message).__name__))
    where = where or message._type_name
    checker = message._factory.checker
    for field in message._spec.fields:
        path = '%s.%s' % (where, field.name)
        value = object.__getattribute__(message, '_' + field.name)
        checker.value(field.field_type, value, path)
        field_type = field.field_type
        if field_type.base not in PRIMITIVE_TYPES:
            values = value if field_type.array != SCALAR else [value]
            for index, item in enumerate(values):
                check_message(item, path + ('[%d]' % index if field_type.is_array else ''))


def _make_property(field, type_name):
    slot = '_' + field.name
    where = '%s.%s' % (type_name, field.name)

    def getter(self):
        return object.__getattribute__(self, slot)

    def setter(self, value):
        object.__setattr__(self, slot, self._factory.checker.value(field.field_type, value, where))

    return property(getter, setter, doc='%s (%s)' % (field.name, field.field_type))


class _Namespace:
    """Container class of services and actions (``Trigger.Request`` ...)."""


class MessageFactory:
    """
    Generate and cache message, service and action classes.

    Parameters
    ----------
    library : cdpr_recording.ros_interfaces.InterfaceLibrary
        Where the definitions come from.
    strict_numpy_scalars : bool
        Refuse numpy scalars in scalar fields (stricter than rclpy, see module doc).

    """

    def __init__(self, library, strict_numpy_scalars=True):
        self.library = library
        self.checker = _Checker(self, strict_numpy_scalars)
        self._classes = {}
        self._extra_specs = {}

    def _spec(self, full_name):
        if full_name in self._extra_specs:
            return self._extra_specs[full_name]
        return self.library.message(full_name)

    def message_class(self, type_name):
        """Return the class of ``'pkg/msg/Type'`` (or ``'pkg/Type'``)."""
        cls = self._classes.get(type_name)
        if cls is not None:
            return cls
        package, kind, name = split_type_name(type_name)
        full_name = '%s/msg/%s' % (package, name)
        if full_name not in self._classes:
            self._classes[full_name] = self._build(self._spec(full_name), package + '.msg')
        self._classes[type_name] = self._classes[full_name]
        return self._classes[full_name]

    def _build(self, spec, module):
        type_name = spec.full_name
        namespace = {
            '__slots__': tuple('_' + f.name for f in spec.fields),
            '__module__': module,
            '__qualname__': spec.name,
            '__doc__': 'Message %s (generated by the ROS-less harness).' % _pretty(type_name),
            '_spec': spec,
            '_factory': self,
            '_type_name': _pretty(type_name),
        }
        for field in spec.fields:
            namespace[field.name] = _make_property(field, _pretty(type_name))
        for constant in spec.constants:
            namespace[constant.name] = constant.value
        return type(spec.name, (RosMessage,), namespace)

    def service_class(self, type_name):
        """Return the service class with ``Request`` and ``Response`` members."""
        package, _, name = split_type_name(type_name)
        full_name = '%s/srv/%s' % (package, name)
        if full_name not in self._classes:
            spec = self.library.spec(full_name)
            request = self._register(spec.request, package + '.srv')
            response = self._register(spec.response, package + '.srv')
            self._classes[full_name] = type(name, (_Namespace,), {
                '__module__': package + '.srv', 'Request': request, 'Response': response,
                '_type_name': '%s/srv/%s' % (package, name), '_kind': 'srv',
                '__doc__': 'Service %s/%s (generated by the ROS-less harness).' % (
                    package, name)})
        return self._classes[full_name]

    def _register(self, spec, module):
        full_name = '%s/msg/%s' % (spec.package, spec.name)
        self._extra_specs[full_name] = spec
        if full_name not in self._classes:
            self._classes[full_name] = self._build(spec, module)
        return self._classes[full_name]

    def action_class(self, type_name):
        """Return the action class with ``Goal``, ``Result``, ``Feedback`` members."""
        package, _, name = split_type_name(type_name)
        full_name = '%s/action/%s' % (package, name)
        if full_name not in self._classes:
            spec = self.library.spec(full_name)
            goal = self._register(spec.goal, package + '.action')
            result = self._register(spec.result, package + '.action')
            feedback = self._register(spec.feedback, package + '.action')
            uuid = FieldType('unique_identifier_msgs/msg/UUID')
            feedback_message = self._register(MessageSpec(package, name + '_FeedbackMessage', (
                Field('goal_id', uuid),
                Field('feedback', FieldType('%s/msg/%s_Feedback' % (package, name)))), ()),
                package + '.action')
            result_response = self._register(MessageSpec(
                package, name + '_GetResult_Response', (
                    Field('status', FieldType('int8')),
                    Field('result', FieldType('%s/msg/%s_Result' % (package, name)))), ()),
                package + '.action')
            self._classes[full_name] = type(name, (_Namespace,), {
                '__module__': package + '.action', 'Goal': goal, 'Result': result,
                'Feedback': feedback, 'FeedbackMessage': feedback_message,
                'GetResultResponse': result_response,
                '_type_name': '%s/action/%s' % (package, name), '_kind': 'action',
                '__doc__': 'Action %s/%s (generated by the ROS-less harness).' % (
                    package, name)})
        return self._classes[full_name]

    def module_name_of(self, name):
        """Return rosidl's private module name of a type (``_joint_state``)."""
        return '_' + _snake(name)
