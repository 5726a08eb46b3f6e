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
"""Tests of the one parameter-schema class and of the three schemas built on it."""

import math

from cdpr_common.ros_parameters import NodeParameterError, OptionSpec
from cdpr_control import controller_config
from cdpr_kinematics import params
from cdpr_kinematics.parameter_spec import ParameterSpec
import pytest


def test_the_three_schemas_share_the_one_class():
    for spec in (*params.PARAMETER_SCHEMA, *controller_config.SCHEMA):
        assert isinstance(spec, ParameterSpec)
    assert issubclass(OptionSpec, ParameterSpec)
    # The node files write OptionSpec(name, default, description, low, high, choices).
    option = OptionSpec('rate', 10.0, 'a rate [Hz]', 1.0, 100.0)
    assert (option.name, option.default, option.description, option.low, option.high,
            option.choices) == ('rate', 10.0, 'a rate [Hz]', 1.0, 100.0, ())
    assert OptionSpec('loop', 'thread', 'd', None, None, ('thread', 'timer')).choices == (
        'thread', 'timer')


@pytest.mark.parametrize('low_open, high_open, text, inside', [
    (False, False, '[0, 1] m', (0.0, 0.5, 1.0)),
    (True, False, '(0, 1] m', (0.5, 1.0)),
    (False, True, '[0, 1) m', (0.0, 0.5)),
    (True, True, '(0, 1) m', (0.5,)),
])
def test_interval_bounds_and_text(low_open, high_open, text, inside):
    spec = ParameterSpec('x', 0.5, 'a length', 0.0, 1.0, unit='m', low_open=low_open,
                         high_open=high_open)
    assert spec.range_text() == text
    for value in (-1.0, 0.0, 0.5, 1.0, 2.0, math.nan):
        assert spec.in_range(value) is (value in inside)


def test_unbounded_sides():
    spec = ParameterSpec('x', high=3.0)
    assert spec.in_range(-1e300) and spec.in_range(3.0) and not spec.in_range(3.5)
    assert not spec.in_range(math.nan)
    assert spec.interval_text() == '[-inf, 3]'
    assert ParameterSpec('y').in_range(math.inf)


def test_one_sided_option_names_its_bound():
    """An option with one bound used to crash formatting None with %g."""
    option = OptionSpec('timeout', 1.0, 'a time [s]', 0.0)
    assert option.check(5.0) == 5.0
    with pytest.raises(NodeParameterError, match=r'out of range \[0, inf\]'):
        option.check(-1.0)


def test_the_messages_of_the_schemas_are_unchanged():
    with pytest.raises(NodeParameterError,
                       match=r'^parameter rate = 200.0 is out of range \[1, 100\]$'):
        OptionSpec('rate', 10.0, 'd', 1.0, 100.0).check(200.0)
    spec = next(s for s in params.PARAMETER_SCHEMA if s.name == 'robot.base.L_A1')
    assert spec.range_text() == '(0, 100] m'
    with pytest.raises(params.RobotParamsError,
                       match=r'robot.base.L_A1 = 0.0 is out of range: allowed \(0, 100\] m'):
        params._check_number(spec, 0.0, spec.name)
    rate = next(s for s in controller_config.SCHEMA if s.name == 'controller.rate')
    with pytest.raises(controller_config.ControllerConfigError,
                       match=r'controller.rate = 5.0: out of range, allowed \[10, 10000\] Hz'):
        rate.convert(5.0)
