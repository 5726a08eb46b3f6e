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
"""Tests of the robot parameters: Table 1 defaults, YAML loading, validation."""

import math

from cdpr_kinematics.params import (
    DEFAULT_CONFIG_PATH, load_robot_params, PARAMETER_SCHEMA, params_from_parameter_dict,
    robot_parameter_dict, RobotParams, RobotParamsError)
import numpy as np
import pytest
import yaml


def _write(tmp_path, text):
    path = tmp_path / 'robot.yaml'
    path.write_text(text)
    return path


def _document(**overrides):
    flat = robot_parameter_dict()
    flat.update(overrides)
    tree = {}
    for name, value in flat.items():
        node = tree
        parts = name.split('.')
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return yaml.safe_dump({'/**': {'ros__parameters': tree}})


def test_shipped_file_equals_table_1_in_si_units():
    params = load_robot_params()
    assert params.L_A1 == 1.2 and params.L_A2 == 1.2 and params.L_A3 == 0.8
    assert params.L_B1 == 0.12 and params.L_B2 == 0.12 and params.dL_B == 0.0175
    assert params.eta == 4.25
    assert params.theta10 == pytest.approx(-math.pi / 4)
    assert params.theta20 == pytest.approx(math.pi / 4)
    np.testing.assert_allclose(params.c_p1, [0.0, 0.0, -0.075])
    np.testing.assert_allclose(params.c_ee, [0.0, 0.0, -0.1])
    # kg cm^2 -> kg m^2
    np.testing.assert_allclose(np.diag(params.I_c1), [1.2e-4, 2.5e-4, 4.4e-4])
    np.testing.assert_allclose(np.diag(params.I_c2), [0.5e-4, 0.9e-4, 1.5e-4])
    np.testing.assert_allclose(np.diag(params.I_ce), [0.1e-4, 0.1e-4, 0.2e-4])
    assert params.total_mass == pytest.approx(1.13)
    np.testing.assert_allclose(params.K_c, 0.042)
    np.testing.assert_allclose(params.K_v, 5.3e-4)
    np.testing.assert_allclose(params.f_max, 50.0)
    np.testing.assert_allclose(params.f_min, 0.0)
    defaults = RobotParams()
    for spec in PARAMETER_SCHEMA:
        np.testing.assert_allclose(getattr(params, spec.attr), getattr(defaults, spec.attr))


def test_shipped_file_is_typed_for_rclpy():
    """Every value is a double or a flat list of doubles (rclpy static typing)."""
    with open(DEFAULT_CONFIG_PATH) as stream:
        document = yaml.safe_load(stream)
    assert list(document) == ['/**']
    flat = {}

    def walk(tree, prefix):
        for key, value in tree.items():
            name = prefix + '.' + key if prefix else key
            if isinstance(value, dict):
                walk(value, name)
            else:
                flat[name] = value
    walk(document['/**']['ros__parameters'], '')
    # The calibration is optional and left out (commented) of the shipped nominal file.
    assert set(flat) == {spec.name for spec in PARAMETER_SCHEMA if not spec.optional}
    assert {spec.name for spec in PARAMETER_SCHEMA if spec.optional} == {
        'robot.calibration.base_anchor_offsets', 'robot.calibration.platform_anchor_offsets',
        'robot.calibration.length_offsets'}
    for name, value in flat.items():
        items = value if isinstance(value, list) else [value]
        assert all(type(item) is float for item in items), name


def test_parameter_dict_round_trip():
    changed = RobotParams().replace(m_ee=0.25, c_p2=[0.01, 0.0, -0.07])
    flat = robot_parameter_dict(changed)
    assert all(isinstance(v, float) or all(isinstance(x, float) for x in v)
               for v in flat.values())
    again = params_from_parameter_dict(flat, allow_missing=False)
    for spec in PARAMETER_SCHEMA:
        np.testing.assert_array_equal(getattr(again, spec.attr), getattr(changed, spec.attr))


def test_replace_validates_and_keeps_other_fields():
    base = RobotParams()
    heavy = base.replace(m_p1=1.0)
    assert heavy.m_p1 == 1.0 and base.m_p1 == 0.6 and heavy.L_A1 == base.L_A1
    with pytest.raises(RobotParamsError, match='unknown robot parameter field'):
        base.replace(mass=1.0)
    with pytest.raises(RobotParamsError, match='subplatform_1.mass'):
        base.replace(m_p1=-1.0)


def test_partial_file_takes_defaults_unless_strict(tmp_path):
    path = _write(tmp_path, '/**:\n  ros__parameters:\n    robot:\n      base:\n'
                            '        L_A1: 1.5\n')
    assert load_robot_params(path).L_A1 == 1.5
    with pytest.raises(RobotParamsError, match='missing robot parameter'):
        load_robot_params(path, allow_missing=False)


@pytest.mark.parametrize('text, match', [
    ('/**: [unclosed', 'invalid YAML'),
    ('just a string', 'ROS 2 parameter file'),
    ('/**:\n  parameters: {}\n', 'ros__parameters'),
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A9: 1.0\n',
     'unknown robot parameter'),
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1: 1\n', 'integer'),
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1: -1.0\n',
     r'robot.base.L_A1 = -1.0 is out of range: allowed \(0, 100\] m'),
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1: .nan\n', 'not finite'),
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1: wide\n', 'not a number'),
    ('/**:\n  ros__parameters:\n    robot:\n      gravity: [0.0, -9.81]\n',
     'list of 3 numbers'),
])
def test_invalid_files_name_the_problem(tmp_path, text, match):
    with pytest.raises(RobotParamsError, match=match):
        load_robot_params(_write(tmp_path, text))


@pytest.mark.parametrize('name, value, match', [
    ('robot.subplatform_1.inertia', [1e-4, 1e-4, 1e-4, 5e-4, 0.0, 0.0], 'not an inertia'),
    ('robot.cables.f_min', [60.0] * 8, 'f_min'),
    ('robot.platform.dL_B', 0.2, 'dL_B'),
    ('robot.platform.theta_min', 3.0, 'theta_min'),
    ('robot.drive.winch_radius', [0.0] * 8, 'winch_radius'),
    ('robot.cables.l_max', [0.01] * 8, 'l_min'),
])
def test_invalid_values_and_relations(tmp_path, name, value, match):
    with pytest.raises(RobotParamsError, match=match):
        load_robot_params(_write(tmp_path, _document(**{name: value})))


def test_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        load_robot_params(tmp_path / 'nope.yaml')


def test_arrays_are_read_only():
    params = RobotParams()
    with pytest.raises(ValueError):
        params.r_w[0] = 1.0


# ------------------------------------------------ bad files never load defaults (issue 12)

CAN_YAML = DEFAULT_CONFIG_PATH.replace(
    'cdpr_kinematics/cdpr_kinematics/config/robot.yaml', 'cdpr_hw_can/cdpr_hw_can/config/can.yaml')


@pytest.mark.parametrize('text, match', [
    ('/**:\n  ros__parameters:\n    robot:\n      base:\n        L_A1:\n',
     'robot.base.L_A1 is null'),
    ('/**:\n  ros__parameters:\n    robot: null\n', 'robot is null'),
    ('/**:\n  ros__parameters:\n    robot: 5\n', "'robot' must be a section"),
    ('/**:\n  ros__parameters:\n    robot: {}\n    controller: {rate: 1.0}\n',
     "unknown top-level parameter.*'controller'"),
    ('/**:\n  ros__parameters:\n    robot:\n      gravity: [[0.0], [1.0, 2.0], 3.0]\n',
     r'robot.gravity\[0\] is a list'),
    ('/**:\n  ros__parameters:\n    robot:\n      drive:\n        winch_radius: {a: 0.1}\n',
     'robot.drive.winch_radius must be a value'),
    ('/**:\n  ros__parameters:\n    robot:\n      base: 1.0\n', 'robot.base must be a section'),
])
def test_nulls_and_non_mappings_are_refused_not_defaulted(tmp_path, text, match):
    path = _write(tmp_path, text)
    with pytest.raises(RobotParamsError, match=match) as info:
        load_robot_params(path)
    assert str(path) in str(info.value)


def test_a_can_file_given_as_robot_parameters_is_refused():
    with pytest.raises(RobotParamsError, match=r"is not a robot parameter file: no 'robot' "
                                               r'section; it looks like a CAN configuration'):
        load_robot_params(CAN_YAML)


def test_binary_and_utf16_robot_files_name_the_file(tmp_path):
    path = tmp_path / 'robot.yaml'
    for data in (_document().encode('utf-16'), bytes(range(256))):
        path.write_bytes(data)
        with pytest.raises(RobotParamsError, match='not a UTF-8 text file') as info:
            load_robot_params(path)
        assert str(path) in str(info.value)


@pytest.mark.parametrize('value', [
    [[0.0], [1.0, 2.0], 3.0], [[0.0, 1.0], [2.0]], [0.0, 'a', 1.0], [0.0, None, -9.81],
    [True, 0.0, -9.81], {'x': 0.0}, 'down', None])
def test_ragged_or_non_numeric_vectors_raise_the_documented_error(value):
    if value is None:      # None in Python is the field's default
        assert RobotParams(g=value).g.tolist() == [0.0, 0.0, -9.81]
        with pytest.raises(RobotParamsError, match='robot.gravity is null'):
            params_from_parameter_dict({'robot.gravity': None})
        return
    with pytest.raises(RobotParamsError, match='robot.gravity'):
        RobotParams(g=value)
    with pytest.raises(RobotParamsError, match='robot.subplatform_1.inertia'):
        RobotParams(I_c1=[value] * 3)
