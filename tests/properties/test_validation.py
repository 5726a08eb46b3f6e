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
"""Properties of the shared validation layer (cdpr_kinematics.validation)."""

import math

from cdpr_kinematics.validation import (as_batch, finite_result, integer, ModelInputError,
                                        real, real_array)
from hypothesis import given, strategies as st
import numpy as np
import pytest
from strategies import bad_real, bad_vector, finite_floats, not_a_number


class _BoundaryError(ValueError):
    pass


@given(bad_real())
def test_real_refuses_what_is_not_a_finite_number_with_the_boundary_error(value):
    with pytest.raises(_BoundaryError, match='speed'):
        real('speed', value, _BoundaryError)


@given(finite_floats)
def test_real_returns_finite_numbers_unchanged_and_checks_the_range(value):
    assert real('x', value) == value
    if value < 0.0:
        with pytest.raises(ValueError, match=r'x = .* is outside \[0, inf\)'):
            real('x', value, low=0.0)
    if value >= 1.0:
        with pytest.raises(ValueError, match=r'outside \(-inf, 1\)'):
            real('x', value, high=1.0, high_open=True)


def test_real_takes_integers_and_numpy_scalars_but_not_bools():
    assert real('n', 3) == 3.0 and real('n', np.float32(0.5)) == 0.5
    assert real('n', np.array(2.0)) == 2.0
    for value in (True, np.bool_(False), 10 ** 400):
        with pytest.raises(ValueError):
            real('n', value)


@given(st.one_of(not_a_number(), finite_floats, st.integers(-5, 5)))
def test_integer_refuses_floats_bools_and_text(value):
    if isinstance(value, int) and not isinstance(value, bool):
        assert integer('count', value, low=-5, high=5) == value
    else:
        with pytest.raises(ValueError, match='count must be an integer'):
            integer('count', value)


@given(bad_vector(3))
def test_real_array_refuses_bad_vectors(value):
    with pytest.raises(_BoundaryError, match='pose'):
        real_array('pose', value, shape=(3,), error=_BoundaryError)


@given(st.lists(finite_floats, min_size=3, max_size=3))
def test_real_array_returns_good_vectors_as_floats(value):
    array = real_array('pose', value, shape=(3,))
    assert array.dtype == float and array.tolist() == value


def test_real_array_refuses_object_bool_and_text_arrays():
    for value in (np.array([1.0, 'a'], dtype=object), np.array([True, False]),
                  np.array(['1', '2']), [1.0, None], [[1.0], [1.0, 2.0]], [2 ** 1100],
                  [0.1, True], ((0.0,), (np.bool_(True),))):
        with pytest.raises(ValueError):
            real_array('v', value)


def test_as_batch_keeps_the_model_error_and_the_batch_shapes():
    assert as_batch('q', np.zeros((4, 5)), (5,)).shape == (4, 5)
    with pytest.raises(ModelInputError, match=r'q must have shape \(5,\)'):
        as_batch('q', np.zeros((4, 5)), (5,), allow_batch=False)
    with pytest.raises(ModelInputError):
        as_batch('q', ['0'] * 5, (5,))


def test_finite_result_names_the_output():
    assert finite_result('lengths', [1.0, 2.0]) == [1.0, 2.0]
    with pytest.raises(ValueError, match='lengths is not finite'):
        finite_result('lengths', [1.0, math.inf])
