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
Hypothesis strategies of bad input, shared by the property tests of every boundary.

``not_a_number()``: what a file, a message or a caller can put where a real number
belongs (None, bools, text, bytes, containers, objects, complex). ``bad_real()``:
those plus NaN, +-inf and numbers too large for the model. ``bad_vector(n)``:
ragged, wrong-length, text-holding or non-finite vectors where ``n`` reals belong.
``any_value()``: everything a YAML file can hold, nested.
"""

import math

from hypothesis import strategies as st

#: Finite floats of every size (also 1e200: finite input that overflows a model).
finite_floats = st.floats(allow_nan=False, allow_infinity=False)
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])


def not_a_number(containers=True):
    """Values that are not real numbers: None, bool, str, bytes, objects (containers)."""
    scalars = st.one_of(
        st.none(), st.booleans(), st.text(max_size=8), st.binary(max_size=8),
        st.complex_numbers(allow_nan=False, max_magnitude=10.0).filter(lambda z: z.imag),
        st.just(object()), st.just('1.0'))
    if not containers:
        return scalars
    return st.one_of(scalars, st.lists(st.floats(), max_size=3), st.just(['1.0']),
                     st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


def bad_real():
    """Anything that must be refused where a finite real number belongs."""
    return st.one_of(not_a_number(), non_finite)


def bad_vector(n):
    """Anything that must be refused where a vector of ``n`` finite reals belongs."""
    element = st.one_of(finite_floats.filter(lambda x: abs(x) < 1e3),
                        not_a_number(containers=False), non_finite)
    wrong_length = st.integers(0, 2 * n + 1).filter(lambda k: k != n)
    return st.one_of(
        not_a_number(containers=False), non_finite, st.dictionaries(st.text(max_size=3),
                                                                    st.integers(), max_size=2),
        wrong_length.flatmap(lambda k: st.lists(
            finite_floats.filter(lambda x: abs(x) < 1e3), min_size=k, max_size=k)),
        st.lists(element, min_size=n, max_size=n).filter(
            lambda items: any(not isinstance(x, float) or not math.isfinite(x)
                              for x in items)),
        st.lists(st.lists(st.floats(), min_size=1, max_size=3), min_size=n, max_size=n),
    )


def any_value():
    """Every value a YAML document can hold, nested a little."""
    scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                        st.text(max_size=6))
    return st.recursive(scalars, lambda children: st.one_of(
        st.lists(children, max_size=3),
        st.dictionaries(st.text(max_size=4), children, max_size=3)), max_leaves=6)
