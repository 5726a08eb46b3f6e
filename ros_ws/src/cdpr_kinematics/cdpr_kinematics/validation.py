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
The validation layer of every boundary: type, shape, finiteness and range.

Each boundary of the stack (the command line, the library's entry points, the
configuration and trajectory files, ROS messages, CAN and serial frames) checks
what comes in with these functions and raises *its own* documented error (a
``ValueError`` subclass passed as ``error``), with the name of the field in the
message. What they refuse, on purpose:

- ``bool`` where a number belongs (``True`` is not 1.0 m), ``None``, strings and
  bytes (``'1.5'`` is not a number either: a file or a message that holds text
  there is wrong, and numpy would silently convert it), dicts, sets, objects;
- ragged nested lists, object arrays, complex numbers;
- NaN and +-inf, unless ``finite=False``;
- values outside ``[low, high]`` (or the open interval, per side).

:func:`finite_result` checks an *output*: finite input can overflow (a pose of
1e200 m gives infinite cable lengths), and a boundary must not print or publish
``inf`` as an answer.

No rclpy, no hidden state: pure functions of their arguments.
"""

import math
import numbers

import numpy as np


class ModelInputError(ValueError):
    """An array given to the model has the wrong shape, type or non-finite values."""


def _describe(value):
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + '...'


def real(name, value, error=ValueError, low=None, high=None, low_open=False,
         high_open=False, finite=True):
    """
    Return ``value`` as a float after checking it is a real number in range.

    Parameters
    ----------
    name : str
        Name of the field, used in the error message.
    value : object
        The input: a Python or numpy real number (0-d numeric arrays too).
    error : type
        Exception class raised (a ``ValueError`` subclass of the boundary).
    low, high : float, optional
        Allowed range (inclusive unless ``low_open`` / ``high_open``).
    low_open, high_open : bool
        If True, the bound itself is outside the range.
    finite : bool
        If True, NaN and +-inf are refused.

    Returns
    -------
    float

    Raises
    ------
    error
        Not a real number (bool, None, str, containers ...), not finite, or out
        of range.

    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise error('%s must be a number, got %s (%s)'
                    % (name, _describe(value), type(value).__name__))
    try:
        number = float(value)
    except (OverflowError, TypeError, ValueError):   # e.g. an int beyond float range
        raise error('%s = %s is not representable as a float'
                    % (name, _describe(value))) from None
    if finite and not math.isfinite(number):
        raise error('%s must be finite, got %r' % (name, number))
    if low is not None and (number <= low if low_open else number < low) or (
            high is not None and (number >= high if high_open else number > high)):
        raise error('%s = %r is outside %s%s, %s%s' % (
            name, number, '(' if low_open or low is None else '[',
            '-inf' if low is None else '%g' % low, 'inf' if high is None else '%g' % high,
            ')' if high_open or high is None else ']'))
    return number


def integer(name, value, error=ValueError, low=None, high=None):
    """
    Return ``value`` as an int after checking it is an integer in ``[low, high]``.

    Raises
    ------
    error
        A bool, a float (also 3.0: a count or an id is written as an integer),
        anything not integral, or out of range.

    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise error('%s must be an integer, got %s (%s)'
                    % (name, _describe(value), type(value).__name__))
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise error('%s = %d is outside [%s, %s]' % (
            name, number, '-inf' if low is None else low, 'inf' if high is None else high))
    return number


def _first_non_number(name, value):
    """Return ``(where, item)`` of the first bool or non-number in nested lists, or None."""
    stack = [(name, value)]
    while stack:
        where, item = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend(reversed([('%s[%d]' % (where, k), v) for k, v in enumerate(item)]))
        elif isinstance(item, np.ndarray) and item.ndim:
            continue        # the dtype of an array is checked below
        elif isinstance(item, (bool, np.bool_)) or not isinstance(
                item[()] if isinstance(item, np.ndarray) else item, numbers.Real):
            return where, item
    return None


def real_array(name, value, shape=None, tail=None, error=ValueError, finite=True,
               low=None, high=None):
    """
    Return ``value`` as a float array after checking type, shape and values.

    Parameters
    ----------
    name : str
        Name of the field, used in the error message.
    value : array_like
        Real numbers: a numpy array of a real or integer dtype, or (nested)
        lists/tuples of real numbers.
    shape : tuple of int, optional
        Required exact shape.
    tail : tuple of int, optional
        Required trailing shape (any leading batch dimensions).
    error : type
        Exception class raised.
    finite : bool
        If True, NaN and +-inf are refused.
    low, high : float, optional
        Inclusive range of every element.

    Returns
    -------
    numpy.ndarray
        ``float64``, of the checked shape (``value`` itself if it already was).

    Raises
    ------
    error
        Strings, bools, None, dicts, objects or complex numbers anywhere (the
        first one named by its index, ``points[3][2] = True``); a ragged
        nesting; the wrong shape; non-finite or out-of-range elements.

    """
    if isinstance(value, (str, bytes, dict, set)) or value is None:
        raise error('%s must be an array of numbers, got %s'
                    % (name, _describe(value)))
    if isinstance(value, (list, tuple)):
        # Named per element (``points[3][2] = True``); numpy would also make
        # (0.1, True) the float array (0.1, 1.0).
        bad = _first_non_number(name, value)
        if bad is not None:
            raise error('%s = %s is not a number' % (bad[0], _describe(bad[1])))
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):   # ragged nesting (numpy >= 1.24)
        raise error('%s must be a regular array of numbers, got %s'
                    % (name, _describe(value))) from None
    if raw.dtype.kind == 'O':
        # Lists of Python numbers larger than int64, or mixed objects: check each.
        flat = raw.ravel()
        for item in flat:
            real('%s element' % name, item, error, finite=False)
    elif raw.dtype.kind not in 'iuf':
        raise error('%s must hold real numbers, got dtype %s: %s'
                    % (name, raw.dtype, _describe(value)))
    try:
        array = np.asarray(raw, dtype=float)
    except (OverflowError, TypeError, ValueError):
        raise error('%s holds values not representable as floats' % name) from None
    if shape is not None and array.shape != tuple(shape):
        raise error('%s must have shape %s, got %s' % (name, tuple(shape), array.shape))
    if tail is not None:
        n = len(tail)
        if array.ndim < n or array.shape[array.ndim - n:] != tuple(tail):
            raise error('%s must have shape (..., %s), got %s'
                        % (name, ', '.join(map(str, tail)), array.shape))
    if finite and not np.isfinite(array).all():
        raise error('%s contains NaN or infinite values: %s' % (name, _describe(array)))
    if low is not None and (array < low).any() or high is not None and (array > high).any():
        raise error('%s has elements outside [%s, %s]: %s' % (
            name, '-inf' if low is None else '%g' % low, 'inf' if high is None else '%g' % high,
            _describe(array)))
    return array


#: Up to this many elements an output is summed in Python (cheaper than numpy's calls).
_SMALL_OUTPUT = 64


def finite_result(name, value, error=ValueError):
    """
    Return ``value`` unchanged after checking that every element is finite.

    For outputs: finite inputs can overflow (Eq. 1 of a pose of 1e200 m). Cheap on
    the model's hot paths: a sum, which is finite if every element is; the exact
    element check runs only when it is not (a sum of finite values can overflow).

    Raises
    ------
    error
        Some element is NaN or infinite.

    """
    if isinstance(value, np.ndarray):
        total = sum(value.ravel().tolist()) if value.size <= _SMALL_OUTPUT else value.sum()
    else:
        try:
            total = sum(value)          # a flat list of floats (the single-pose paths)
        except TypeError:               # a scalar or a nesting: the exact check decides
            total = math.nan
    if not math.isfinite(total):
        array = np.asarray(value, dtype=float)
        if not np.isfinite(array).all():
            raise error('%s is not finite (the input is too large for the model): %s'
                        % (name, _describe(array)))
    return value


def as_batch(name, value, tail, allow_batch=True):
    """
    Return ``value`` as a float array whose trailing shape is ``tail``.

    Parameters
    ----------
    name : str
        Name of the argument, used in the error message.
    value : array_like
        Input, shape ``(..., *tail)``.
    tail : tuple of int
        Required trailing shape.
    allow_batch : bool
        If False, the shape must be exactly ``tail``.

    Raises
    ------
    ModelInputError
        Wrong shape, not numeric (strings, bools, None, ragged), NaN or infinite.

    """
    if allow_batch:
        return real_array(name, value, tail=tail, error=ModelInputError)
    return real_array(name, value, shape=tail, error=ModelInputError)
