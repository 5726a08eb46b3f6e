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
"""Tests of the controller configuration (ROS 2 parameter file, typed, range-checked)."""

from cdpr_control.controller_config import (
    AntiWindup, config_from_parameter_dict, ControllerConfig, ControllerConfigError,
    default_controller_parameter_dict, DerivativeOn, EStopMode, load_controller_config,
    SCHEMA)
import pytest
import yaml


def test_shipped_file_loads_completely_and_matches_the_schema():
    config = load_controller_config(allow_missing=False)
    assert config.rate == 1000.0 and config.period == pytest.approx(1e-3)
    assert isinstance(config.derivative_on, DerivativeOn)
    assert isinstance(config.anti_windup, AntiWindup)
    assert isinstance(config.estop_mode, EStopMode)


def test_parameter_dict_round_trip_and_ros_types():
    config = ControllerConfig(kp=250.0, estop_mode=EStopMode.ZERO)
    values = config.to_parameter_dict()
    assert set(values) == {spec.name for spec in SCHEMA}
    for spec in SCHEMA:
        value = values[spec.name]
        expected = {'double': float, 'integer': int, 'bool': bool}.get(spec.kind, str)
        assert type(value) is expected, spec.name
    assert config_from_parameter_dict(values, allow_missing=False) == config
    assert default_controller_parameter_dict()['controller.pid.kp'] == ControllerConfig().kp


def _write(tmp_path, section):
    path = tmp_path / 'controller.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'controller': section}}}))
    return path


def test_int_for_a_double_is_an_error_like_rclpy(tmp_path):
    with pytest.raises(ControllerConfigError, match=r'controller\.pid\.kp.*double'):
        load_controller_config(_write(tmp_path, {'pid': {'kp': 100}}))


@pytest.mark.parametrize('section, match', [
    ({'pid': {'kp': -1.0}}, 'out of range'),
    ({'rate': float('nan')}, 'out of range'),
    ({'pid': {'anti_windup': 'clamp'}}, 'one of'),
    ({'safety': {'feedback_timeout_periods': 2.5}}, 'integer'),
    ({'feedforward': {'tensions': 'yes'}}, 'bool'),
    ({'pid': {'kq': 1.0}}, 'unknown'),
    ({'limits': {'torque_max': 0.0}}, 'out of range'),
])
def test_bad_values_name_the_key_and_the_range(tmp_path, section, match):
    with pytest.raises(ControllerConfigError, match=match):
        load_controller_config(_write(tmp_path, section))


def test_missing_keys_take_defaults_or_fail_when_required(tmp_path):
    path = _write(tmp_path, {'pid': {'kp': 50.0}})
    assert load_controller_config(path).kp == 50.0
    with pytest.raises(ControllerConfigError, match='missing'):
        load_controller_config(path, allow_missing=False)


def test_not_a_parameter_file(tmp_path):
    path = tmp_path / 'x.yaml'
    path.write_text('controller: {rate: 1000.0}\n')
    with pytest.raises(ControllerConfigError, match='ros__parameters'):
        load_controller_config(path)
    with pytest.raises(ControllerConfigError):
        ControllerConfig(torque_max=-1.0)


# ------------------------------------------------ bad files never load defaults (issue 12)

def _write_text(tmp_path, text):
    path = tmp_path / 'controller.yaml'
    path.write_text(text)
    return path


@pytest.mark.parametrize('text, match', [
    ('/**:\n  ros__parameters:\n    controller:\n      pid:\n        kp:\n',
     'controller.pid.kp is null'),
    ('/**:\n  ros__parameters:\n    controller: null\n', 'controller is null'),
    ('/**:\n  ros__parameters:\n    controller: 5\n', "'controller' must be a section"),
    ('/**:\n  ros__parameters:\n    controller:\n      pid: 5.0\n',
     'controller.pid must be a section'),
    ('/**:\n  ros__parameters:\n    controller:\n      rate: {hz: 1.0}\n',
     'controller.rate must be a value'),
    ('/**:\n  ros__parameters:\n    controller:\n      pid:\n        kp: [1.0]\n',
     r'controller.pid.kp = \[1.0\]: must be a double in'),
    ('/**:\n  ros__parameters:\n    controller: {}\n    robot: {}\n',
     "unknown top-level parameter.*'robot'"),
    ('/**:\n  ros__parameters:\n    robot:\n      base: {L_A1: 1.0}\n',
     "is not a controller parameter file: no 'controller' section; it looks like a robot"),
])
def test_nulls_wrong_sections_and_other_kinds_are_refused(tmp_path, text, match):
    path = _write_text(tmp_path, text)
    with pytest.raises(ControllerConfigError, match=match) as info:
        load_controller_config(path)
    assert str(path) in str(info.value)


def test_a_binary_controller_file_names_the_file(tmp_path):
    path = tmp_path / 'controller.yaml'
    path.write_bytes('/**:\n  ros__parameters:\n    controller: {}\n'.encode('utf-16'))
    with pytest.raises(ControllerConfigError, match='UTF-16') as info:
        load_controller_config(path)
    assert str(path) in str(info.value)
