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
"""Input checks shared by the model modules: shapes and finiteness of arrays."""

import numpy as np


class ModelInputError(ValueError):
    """An array given to the model has the wrong shape or non-finite values."""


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
        Wrong shape, not numeric, NaN or infinite entries.

    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ModelInputError('%s must be a numeric array of shape (..., %s), got %r'
                              % (name, ', '.join(map(str, tail)), value)) from error
    n = len(tail)
    if array.shape[array.ndim - n:] != tuple(tail) or array.ndim < n or (
            not allow_batch and array.ndim != n):
        expected = '(%s)' % ', '.join(map(str, tail)) if not allow_batch else \
            '(..., %s)' % ', '.join(map(str, tail))
        raise ModelInputError('%s must have shape %s, got %s'
                              % (name, expected, array.shape))
    if not np.isfinite(array).all():
        raise ModelInputError('%s contains NaN or infinite values: %s' % (name, array))
    return array
