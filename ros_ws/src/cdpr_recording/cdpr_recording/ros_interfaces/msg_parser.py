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
Parse ROS 2 interface texts (.msg, .srv, .action) into a small typed form.

The grammar is the one of the ROS 2 interface definition documentation
("About ROS 2 interfaces") and of ``rosidl_adapter.parser``: one field per line
``<type> <name> [<default>]``, constants ``<TYPE> <NAME>=<value>``, comments
after ``#``, ``---`` separating the parts of services and actions. Types are
primitives (``float64``, ``uint8``, ``string<=N`` ...) or ``pkg/Type`` (a bare
``Type`` means the same package), each optionally an array: ``T[N]`` fixed,
``T[<=N]`` bounded, ``T[]`` unbounded.

This is no replacement for rosidl (tests/test_interfaces_rosidl.py runs the
real parser on the same files); it gives the ROS-less harness and the MCAP
writer what they need: field names, types, array kinds, constants, defaults.
"""

from dataclasses import dataclass
import re

#: Primitive types of .msg files and the Python type rclpy uses for them.
PRIMITIVE_TYPES = {
    'bool': bool,
    'byte': bytes,
    'char': int,
    'float32': float,
    'float64': float,
    'int8': int,
    'uint8': int,
    'int16': int,
    'uint16': int,
    'int32': int,
    'uint32': int,
    'int64': int,
    'uint64': int,
    'string': str,
    'wstring': str,
}

#: Inclusive value range of the integer primitives.
INTEGER_RANGES = {
    'char': (0, 255),
    'int8': (-2 ** 7, 2 ** 7 - 1),
    'uint8': (0, 2 ** 8 - 1),
    'int16': (-2 ** 15, 2 ** 15 - 1),
    'uint16': (0, 2 ** 16 - 1),
    'int32': (-2 ** 31, 2 ** 31 - 1),
    'uint32': (0, 2 ** 32 - 1),
    'int64': (-2 ** 63, 2 ** 63 - 1),
    'uint64': (0, 2 ** 64 - 1),
}

#: Array kinds of a field type.
SCALAR = 'scalar'
FIXED = 'fixed'
BOUNDED = 'bounded'
UNBOUNDED = 'unbounded'

SERVICE_SEPARATOR = '---'

_FIELD_NAME = re.compile(r'^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$')
_CONSTANT_NAME = re.compile(r'^[A-Z](?:[A-Z0-9_]*[A-Z0-9])?$')
_PACKAGE_NAME = re.compile(r'^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$')
_TYPE_NAME = re.compile(r'^[A-Z][A-Za-z0-9]*(?:_[A-Z][A-Za-z0-9]*)*$')
_TYPE_TOKEN = re.compile(
    r'^(?P<base>[A-Za-z][A-Za-z0-9_/]*?)'
    r'(?:<=(?P<string_bound>[0-9]+))?'
    r'(?:\[(?P<array>(?:<=)?[0-9]*)\])?$')


class InterfaceError(ValueError):
    """An interface text does not follow the ROS 2 interface grammar."""


@dataclass(frozen=True)
class FieldType:
    """
    Type of one field.

    Attributes
    ----------
    base : str
        Primitive name (``'float64'``) or full message name ``'pkg/msg/Type'``.
    array : str
        One of ``SCALAR``, ``FIXED``, ``BOUNDED``, ``UNBOUNDED``.
    size : int or None
        Length of a fixed array or upper bound of a bounded one.
    string_bound : int or None
        Upper bound of a bounded ``string<=N``.

    """

    base: str
    array: str = SCALAR
    size: int = None
    string_bound: int = None

    @property
    def is_primitive(self):
        """Whether the element type is a primitive (not a nested message)."""
        return self.base in PRIMITIVE_TYPES

    @property
    def is_array(self):
        """Whether the field is an array of any kind."""
        return self.array != SCALAR

    @property
    def element(self):
        """Return the element type (the same type without the array part)."""
        return FieldType(self.base, SCALAR, None, self.string_bound)

    def __str__(self):
        """Spell the type as in a .msg file (nested types as ``pkg/Type``)."""
        text = self.base.replace('/msg/', '/')
        if self.string_bound is not None:
            text += '<=%d' % self.string_bound
        if self.array == FIXED:
            text += '[%d]' % self.size
        elif self.array == BOUNDED:
            text += '[<=%d]' % self.size
        elif self.array == UNBOUNDED:
            text += '[]'
        return text


@dataclass(frozen=True)
class Field:
    """A field: name, field type and the default value (None if not given)."""

    name: str
    field_type: FieldType
    default: object = None


@dataclass(frozen=True)
class Constant:
    """A constant: name, primitive type name and value (Python type as in rclpy)."""

    name: str
    primitive: str
    value: object


@dataclass(frozen=True)
class MessageSpec:
    """A parsed message: package, name, fields and constants in file order."""

    package: str
    name: str
    fields: tuple
    constants: tuple

    @property
    def full_name(self):
        """Return the full type name ``'pkg/msg/Type'``."""
        return '%s/msg/%s' % (self.package, self.name)

    def dependencies(self):
        """Return the full names of the nested message types, in field order."""
        names = []
        for field in self.fields:
            if not field.field_type.is_primitive and field.field_type.base not in names:
                names.append(field.field_type.base)
        return names


@dataclass(frozen=True)
class ServiceSpec:
    """A parsed service: ``request`` and ``response`` message specs."""

    package: str
    name: str
    request: MessageSpec
    response: MessageSpec

    @property
    def full_name(self):
        """Return the full type name ``'pkg/srv/Type'``."""
        return '%s/srv/%s' % (self.package, self.name)


@dataclass(frozen=True)
class ActionSpec:
    """A parsed action: ``goal``, ``result`` and ``feedback`` message specs."""

    package: str
    name: str
    goal: MessageSpec
    result: MessageSpec
    feedback: MessageSpec

    @property
    def full_name(self):
        """Return the full type name ``'pkg/action/Type'``."""
        return '%s/action/%s' % (self.package, self.name)


def split_type_name(type_name, default_kind='msg'):
    """
    Split ``'pkg/msg/Type'`` or ``'pkg/Type'`` into ``(pkg, kind, Type)``.

    Raises
    ------
    InterfaceError
        If the name is not of either form or names an invalid package or type.

    """
    parts = str(type_name).split('/')
    if len(parts) == 2:
        package, name = parts
        kind = default_kind
    elif len(parts) == 3:
        package, kind, name = parts
    else:
        raise InterfaceError(
            "interface type name %r must be 'pkg/Type' or 'pkg/msg|srv|action/Type'"
            % (type_name,))
    if kind not in ('msg', 'srv', 'action'):
        raise InterfaceError(
            'interface kind %r of %r must be msg, srv or action' % (kind, type_name))
    if not _PACKAGE_NAME.match(package):
        raise InterfaceError('invalid package name %r in %r' % (package, type_name))
    if not _TYPE_NAME.match(name):
        raise InterfaceError('invalid type name %r in %r (CamelCase)' % (name, type_name))
    return package, kind, name


def _strip_comment(line):
    """Remove a ``#`` comment that is not inside a quoted string."""
    quote = None
    for index, char in enumerate(line):
        if quote:
            if char == quote:
                quote = None
        elif char in '\'"':
            quote = char
        elif char == '#':
            return line[:index]
    return line


def parse_field_type(token, package, where=''):
    """
    Parse a type token such as ``float64[8]``, ``string<=4``, ``Point[]``.

    Parameters
    ----------
    token : str
        The type as written in the file.
    package : str
        Package of the file, for bare nested type names.
    where : str
        Location for error messages.

    """
    match = _TYPE_TOKEN.match(token)
    if match is None:
        raise InterfaceError('%sinvalid type %r' % (where, token))
    base = match.group('base')
    string_bound = match.group('string_bound')
    if string_bound is not None and base not in ('string', 'wstring'):
        raise InterfaceError('%sonly string types take a bound <=N, not %r' % (where, token))
    if base not in PRIMITIVE_TYPES:
        parts = base.split('/')
        if len(parts) == 1:
            nested_package, name = package, parts[0]
        elif len(parts) == 2:
            nested_package, name = parts
        elif len(parts) == 3 and parts[1] == 'msg':
            nested_package, name = parts[0], parts[2]
        else:
            raise InterfaceError('%sinvalid nested type %r' % (where, token))
        if not _PACKAGE_NAME.match(nested_package) or not _TYPE_NAME.match(name):
            raise InterfaceError('%sinvalid nested type %r' % (where, token))
        base = '%s/msg/%s' % (nested_package, name)
    array_text = match.group('array')
    if array_text is None:
        array, size = SCALAR, None
    elif array_text == '':
        array, size = UNBOUNDED, None
    elif array_text.startswith('<='):
        if array_text == '<=':
            raise InterfaceError('%sbounded array %r needs a bound' % (where, token))
        array, size = BOUNDED, int(array_text[2:])
    else:
        array, size = FIXED, int(array_text)
    if size is not None and size <= 0:
        raise InterfaceError('%sarray size of %r must be positive' % (where, token))
    return FieldType(base, array, size,
                     None if string_bound is None else int(string_bound))


def parse_primitive_value(type_name, text, where=''):
    """
    Convert the text of a constant or default value of a primitive type.

    Returns the Python value rclpy gives it: bool, int (range-checked), float,
    str, or a length-1 bytes object for ``byte``.
    """
    text = text.strip()
    if type_name == 'bool':
        lowered = text.lower()
        if lowered in ('true', '1'):
            return True
        if lowered in ('false', '0'):
            return False
        raise InterfaceError('%sbool value %r must be true/false/1/0' % (where, text))
    if type_name in ('string', 'wstring'):
        if len(text) >= 2 and text[0] == text[-1] and text[0] in '\'"':
            return text[1:-1]
        return text
    if type_name in ('float32', 'float64'):
        try:
            return float(text)
        except ValueError:
            raise InterfaceError('%s%s value %r is not a number' % (where, type_name, text))
    try:
        value = int(text, 0)
    except ValueError:
        raise InterfaceError('%s%s value %r is not an integer' % (where, type_name, text))
    if type_name == 'byte':
        if not 0 <= value <= 255:
            raise InterfaceError('%sbyte value %d outside [0, 255]' % (where, value))
        return bytes([value])
    lo, hi = INTEGER_RANGES[type_name]
    if not lo <= value <= hi:
        raise InterfaceError(
            '%s%s value %d outside [%d, %d]' % (where, type_name, value, lo, hi))
    return value


def _parse_default(field_type, text, where):
    """Parse the default value of a field (primitive scalars and arrays only)."""
    if not field_type.is_primitive:
        raise InterfaceError('%snested message fields take no default' % where)
    if not field_type.is_array:
        return parse_primitive_value(field_type.base, text, where)
    text = text.strip()
    if not (text.startswith('[') and text.endswith(']')):
        raise InterfaceError('%sarray default %r must be written [a, b, ...]' % (where, text))
    body = text[1:-1].strip()
    items = body.split(',') if body else []
    values = tuple(parse_primitive_value(field_type.base, item, where) for item in items)
    if field_type.array == FIXED and len(values) != field_type.size:
        raise InterfaceError('%sdefault has %d elements, the array %d'
                             % (where, len(values), field_type.size))
    if field_type.array == BOUNDED and len(values) > field_type.size:
        raise InterfaceError('%sdefault has %d elements, the bound is %d'
                             % (where, len(values), field_type.size))
    return values


def parse_message_string(package, name, text):
    """
    Parse the text of a .msg file (or one part of a .srv/.action).

    Parameters
    ----------
    package : str
        Package the message belongs to.
    name : str
        Type name (CamelCase, may carry ``_Request`` etc. suffixes).
    text : str
        The definition text.

    Returns
    -------
    MessageSpec

    Raises
    ------
    InterfaceError
        On any line that breaks the grammar, duplicate names or bad values.

    """
    fields = []
    constants = []
    seen = set()
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).strip()
        if not line:
            continue
        where = '%s/%s line %d: ' % (package, name, number)
        parts = line.split(None, 1)
        if len(parts) != 2:
            raise InterfaceError('%sexpected "<type> <name>", got %r' % (where, line))
        type_token, rest = parts
        if '=' in rest:  # rosidl_adapter's rule: any '=' after the type makes a constant
            const_name, value_text = rest.split('=', 1)
            const_name = const_name.strip()
            if not _CONSTANT_NAME.match(const_name):
                raise InterfaceError('%sconstant name %r must be UPPER_CASE'
                                     % (where, const_name))
            if type_token not in PRIMITIVE_TYPES:
                raise InterfaceError('%sconstant %s must have a primitive type, not %r'
                                     % (where, const_name, type_token))
            if const_name in seen:
                raise InterfaceError('%sduplicate name %r' % (where, const_name))
            seen.add(const_name)
            constants.append(Constant(
                const_name, type_token, parse_primitive_value(type_token, value_text, where)))
            continue
        field_type = parse_field_type(type_token, package, where)
        pieces = rest.split(None, 1)
        field_name = pieces[0]
        if not _FIELD_NAME.match(field_name):
            raise InterfaceError('%sfield name %r must be lower_snake_case' % (where, field_name))
        if field_name in seen:
            raise InterfaceError('%sduplicate name %r' % (where, field_name))
        seen.add(field_name)
        default = None
        if len(pieces) == 2:
            default = _parse_default(field_type, pieces[1], where)
        fields.append(Field(field_name, field_type, default))
    return MessageSpec(package, name, tuple(fields), tuple(constants))


def _split_parts(text, count, what):
    """Split a service/action text at lines consisting of ``---``."""
    parts = [[]]
    for line in text.splitlines():
        if line.strip() == SERVICE_SEPARATOR:
            parts.append([])
        else:
            parts[-1].append(line)
    if len(parts) != count:
        raise InterfaceError('%s must have %d parts separated by %r lines, found %d'
                             % (what, count, SERVICE_SEPARATOR, len(parts)))
    return ['\n'.join(part) for part in parts]


def parse_service_string(package, name, text):
    """Parse a .srv text into a ServiceSpec (``<name>_Request``/``_Response``)."""
    request, response = _split_parts(text, 2, 'service %s/%s' % (package, name))
    return ServiceSpec(package, name,
                       parse_message_string(package, name + '_Request', request),
                       parse_message_string(package, name + '_Response', response))


def parse_action_string(package, name, text):
    """Parse a .action text into an ActionSpec (``_Goal``/``_Result``/``_Feedback``)."""
    goal, result, feedback = _split_parts(text, 3, 'action %s/%s' % (package, name))
    return ActionSpec(package, name,
                      parse_message_string(package, name + '_Goal', goal),
                      parse_message_string(package, name + '_Result', result),
                      parse_message_string(package, name + '_Feedback', feedback))
