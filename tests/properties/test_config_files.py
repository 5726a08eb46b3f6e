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
Properties of the configuration and trajectory file loaders (issue 12, class 6).

Every loader reads its file through ``cdpr_kinematics.parameter_file`` and its
values through ``cdpr_kinematics.validation``. Whatever the file holds (random
YAML trees, random bytes, UTF-16, a shipped file with one key made null, bad or
unknown, a file of another kind), the loader either returns its configuration or
raises its own documented error, never a raw ``TypeError``/``KeyError``/
``UnicodeDecodeError``; the message names the file and, for a bad key, the key.
A good file loads unchanged.
"""

import copy
import functools
import pathlib

from cdpr_bringup.hardware_detect import configured_can_interfaces, HardwareDetectError
from cdpr_control.controller_config import ControllerConfigError, load_controller_config
from cdpr_hw_can.can_config import CanConfigError, load_can_config
from cdpr_kinematics.parameter_file import flatten_parameters
from cdpr_kinematics.params import load_robot_params, RobotParams, RobotParamsError
from cdpr_kinematics.workspace.config import load_workspace_config
from cdpr_kinematics.workspace.errors import WorkspaceError
from cdpr_planning.trajectory_file import read_trajectory_samples, TrajectoryFileError
from cdpr_simulation.simulation_config import load_simulation_config, SimulationConfigError
from hypothesis import given, strategies as st
import numpy as np
import pytest
from strategies import any_value
import yaml

SRC = pathlib.Path(__file__).resolve().parents[2] / 'ros_ws' / 'src'
SHIPPED = {
    'robot': SRC / 'cdpr_kinematics' / 'cdpr_kinematics' / 'config' / 'robot.yaml',
    'controller': SRC / 'cdpr_control' / 'cdpr_control' / 'config' / 'controller.yaml',
    'simulation': SRC / 'cdpr_simulation' / 'cdpr_simulation' / 'config' / 'simulation.yaml',
    'can': SRC / 'cdpr_hw_can' / 'cdpr_hw_can' / 'config' / 'can.yaml',
    'workspace': SRC / 'cdpr_kinematics' / 'cdpr_kinematics' / 'config' / 'workspace.yaml',
}
#: Other shipped parameter files that no loader of this kind reads.
OTHER_FILES = {
    'imu': SRC / 'cdpr_hw_can' / 'cdpr_hw_can' / 'config' / 'imu.yaml',
    'nodes': SRC / 'cdpr_bringup' / 'config' / 'nodes.yaml',
}
#: Loader and documented error of each kind of file.
LOADERS = {
    'robot': (load_robot_params, RobotParamsError),
    'controller': (load_controller_config, ControllerConfigError),
    'simulation': (load_simulation_config, SimulationConfigError),
    'can': (load_can_config, CanConfigError),
    'workspace': (load_workspace_config, WorkspaceError),
    'hardware_detect': (configured_can_interfaces, HardwareDetectError),
}
#: Top-level names under ros__parameters a random tree is put under (to get deep).
SECTIONS = ('robot', 'controller', 'plant', 'mismatch', 'offline', 'workspace', 'drives',
            'imu', 'channels')


def _loaded_or_documented(kind, path, key=None):
    """Run loader ``kind`` on ``path``: it loads, or raises its error naming file (and key)."""
    loader, error = LOADERS[kind]
    try:
        return loader(path)
    except error as exc:            # anything else propagates: the property fails
        message = str(exc)
        assert str(path) in message, (kind, message)
        if key is not None:
            assert key in message, (kind, key, message)
        return exc


_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)


def _write_tree(path, parameters):
    path.write_text(yaml.dump({'/**': {'ros__parameters': parameters}}, Dumper=_DUMPER))


@functools.lru_cache(maxsize=None)
def _shipped_parameters(kind):
    return yaml.safe_load(SHIPPED[kind].read_text())['/**']['ros__parameters']


def _parameters(kind):
    return copy.deepcopy(_shipped_parameters(kind))


def _set(tree, dotted, value):
    """Return a deep copy of ``tree`` with ``dotted`` (``a.b[2]`` for list items) set."""
    tree = copy.deepcopy(tree)
    *parents, last = dotted.split('.')
    node = tree
    for part in parents:
        node = node[part]
    if last.endswith(']'):
        name, index = last[:-1].split('[')
        node[name][int(index)] = value
    else:
        node[last] = value
    return tree


def _leaves(kind):
    """Every dotted leaf of a shipped file, also one element of each list."""
    names = []
    for name, value in flatten_parameters(_parameters(kind)).items():
        names.append(name)
        if isinstance(value, list) and value:
            names.append('%s[%d]' % (name, len(value) - 1))
    return names


LEAVES = [(kind, name) for kind in SHIPPED for name in _leaves(kind)]


def _leaf_value(kind, dotted):
    flat = flatten_parameters(_shipped_parameters(kind))
    if dotted.endswith(']'):
        name, index = dotted[:-1].split('[')
        return flat[name][int(index)]
    return flat[dotted]


def _wrong_type(original):
    """Values of another type than ``original``, each refused where it belongs."""
    non_finite = st.sampled_from([float('nan'), float('inf'), -float('inf')])
    text = st.text(max_size=5)
    containers = st.one_of(st.dictionaries(st.text('abc', min_size=1, max_size=2),
                                           st.floats(0, 1), min_size=1, max_size=2),
                           st.just([None]), st.just([[1.0]]), st.just(['a', 1.0]))
    if isinstance(original, bool):
        return st.one_of(st.integers(), st.floats(), text, containers)
    if isinstance(original, int):
        return st.one_of(st.booleans(), st.floats(), text, containers)
    if isinstance(original, float):
        return st.one_of(st.booleans(), text, non_finite, st.lists(st.floats(), max_size=3),
                         containers)
    if isinstance(original, str):
        return st.one_of(st.booleans(), st.integers(), st.floats(), containers)
    return st.one_of(st.booleans(), st.floats(), text, containers.filter(
        lambda value: not isinstance(value, dict) or original and isinstance(original[0], str)))


# ---------------------------------------------------------------- shipped files

@pytest.mark.parametrize('kind', sorted(SHIPPED))
def test_every_shipped_file_loads_and_loads_unchanged_after_a_round_trip(tmp_path, kind):
    loader, _ = LOADERS[kind]
    shipped = loader(SHIPPED[kind])
    path = tmp_path / 'copy.yaml'
    _write_tree(path, _parameters(kind))
    again = loader(path)
    if kind == 'robot':
        assert again.to_parameter_dict() == shipped.to_parameter_dict()
    elif kind == 'simulation':
        assert again.offline == shipped.offline and again.presets == shipped.presets
    elif kind == 'workspace':
        assert again.scenarios.keys() == shipped.scenarios.keys()
        np.testing.assert_array_equal(again.f_max, shipped.f_max)
    else:
        assert again == shipped
    if kind == 'can':
        assert configured_can_interfaces(path) == tuple(shipped.channels.values())


@pytest.mark.parametrize('kind, other', [
    (kind, other) for kind in LOADERS for other in list(SHIPPED) + list(OTHER_FILES)
    if other != kind and not (kind == 'hardware_detect' and other == 'can')])
def test_a_file_of_another_kind_is_refused_naming_the_file_and_the_kind(kind, other):
    path = SHIPPED.get(other) or OTHER_FILES[other]
    loader, error = LOADERS[kind]
    with pytest.raises(error) as info:
        loader(path)
    message = str(info.value)
    assert str(path) in message
    assert 'is not a' in message or 'expected' in message or 'names no CAN interface' in message


@pytest.mark.parametrize('kind, dotted', LEAVES)
def test_a_null_anywhere_in_a_shipped_file_is_refused_naming_the_key(tmp_path, kind, dotted):
    path = tmp_path / ('%s.yaml' % kind)
    _write_tree(path, _set(_parameters(kind), dotted, None))
    result = _loaded_or_documented(kind, path, key=dotted)
    assert isinstance(result, ValueError), 'a null %s loaded' % dotted
    assert 'null' in str(result)


@given(data=st.data())
def test_a_value_of_the_wrong_type_is_refused_naming_the_file_and_the_key(tmp_path, data):
    kind, dotted = data.draw(st.sampled_from(LEAVES))
    value = data.draw(_wrong_type(_leaf_value(kind, dotted)))
    path = tmp_path / ('%s.yaml' % kind)
    _write_tree(path, _set(_parameters(kind), dotted, value))
    key = dotted.split('.')[-1].split('[')[0]
    result = _loaded_or_documented(kind, path, key=key)
    assert isinstance(result, ValueError), '%s = %r loaded' % (dotted, value)


@given(data=st.data())
def test_an_unknown_key_is_refused_naming_it(tmp_path, data):
    kind = data.draw(st.sampled_from(sorted(SHIPPED)))
    parameters = _parameters(kind)
    sections = [''] + sorted({name.rsplit('.', 1)[0] for name in flatten_parameters(parameters)
                              if '.' in name})
    where = data.draw(st.sampled_from(sections))
    new = data.draw(st.text('abcxyz_', min_size=1, max_size=6))
    node = parameters
    for part in where.split('.') if where else []:
        node = node[part]
    if new in node:
        return
    dotted = '%s.%s' % (where, new) if where else new
    path = tmp_path / ('%s.yaml' % kind)
    _write_tree(path, _set(parameters, dotted, 1.0))
    result = _loaded_or_documented(kind, path, key=new)
    assert isinstance(result, ValueError), 'unknown key %s loaded' % dotted


@given(watchdog=st.integers(1, 10 ** 6), gear=st.floats(0.1, 1000.0),
       rate=st.floats(1e-3, 2e4))
def test_a_good_can_file_loads_its_values_unchanged(tmp_path, watchdog, gear, rate):
    parameters = _parameters('can')
    parameters['watchdog_cycles'] = watchdog
    parameters['rate_hz'] = rate
    parameters['drives']['gear_ratios'][2] = gear
    path = tmp_path / 'can.yaml'
    _write_tree(path, parameters)
    config = load_can_config(path)
    assert config.watchdog_cycles == watchdog and config.rate_hz == rate
    assert config.drives[2].gear_ratio == gear


@given(mass=st.floats(0.01, 1000.0),
       radius=st.lists(st.floats(1e-3, 1.0), min_size=8, max_size=8))
def test_a_good_robot_file_loads_its_values_unchanged(tmp_path, mass, radius):
    path = tmp_path / 'robot.yaml'
    _write_tree(path, {'robot': {'subplatform_1': {'mass': mass},
                                 'drive': {'winch_radius': radius}}})
    params = load_robot_params(path)
    assert params.m_p1 == mass and params.r_w.tolist() == radius
    assert params.L_A1 == RobotParams().L_A1


# ---------------------------------------------------------------- random files

@given(tree=any_value(), section=st.sampled_from(SECTIONS + ('',)))
def test_random_parameter_trees_give_only_the_documented_error(tmp_path, tree, section):
    path = tmp_path / 'random.yaml'
    _write_tree(path, {section: tree} if section else tree)
    for kind in LOADERS:
        _loaded_or_documented(kind, path)


#: Every node of the shipped files: leaves, list elements and sections.
NODES = LEAVES + sorted({(kind, name.rsplit('.', 1)[0]) for kind, name in LEAVES
                         if '.' in name and not name.endswith(']')})


@given(data=st.data(), tree=any_value())
def test_a_random_tree_anywhere_in_a_shipped_file_gives_only_the_documented_error(
        tmp_path, data, tree):
    kind, dotted = data.draw(st.sampled_from(NODES))
    path = tmp_path / ('%s.yaml' % kind)
    _write_tree(path, _set(_parameters(kind), dotted, tree))
    _loaded_or_documented(kind, path)


@given(document=any_value())
def test_random_yaml_documents_give_only_the_documented_error(tmp_path, document):
    path = tmp_path / 'random.yaml'
    path.write_text(yaml.safe_dump(document))
    for kind in LOADERS:
        _loaded_or_documented(kind, path)


@given(data=st.one_of(st.binary(max_size=64),
                      st.text(max_size=20).map(lambda text: text.encode('utf-16')),
                      st.just(SHIPPED['can'].read_text().encode('utf-16')),
                      st.just(b'\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR')))
def test_random_bytes_and_utf16_give_the_documented_error_naming_the_file(tmp_path, data):
    path = tmp_path / 'bytes.yaml'
    path.write_bytes(data)
    for kind in LOADERS:
        result = _loaded_or_documented(kind, path)
        if data.startswith((b'\xff\xfe', b'\xfe\xff')) and len(data) > 2:
            assert 'UTF-16' in str(result)


# ---------------------------------------------------------------- trajectory files

GOOD_ROWS = [[0.0, 0.0, 0.0, 0.1, 0.0, 1.5], [2.0, 0.01, 0.0, 0.1, 0.0, 1.5],
             [4.0, 0.02, 0.0, 0.1, 0.0, 1.5]]


def _trajectory_loaded_or_documented(path, where=None):
    try:
        return read_trajectory_samples(path)
    except TrajectoryFileError as exc:
        assert str(path) in str(exc), str(exc)
        if where is not None:
            assert where in str(exc), (where, str(exc))
        return exc


@given(document=any_value())
def test_random_yaml_trajectories_give_only_the_documented_error(tmp_path, document):
    path = tmp_path / 'random.yaml'
    path.write_text(yaml.safe_dump(document))
    _trajectory_loaded_or_documented(path)
    path.write_text(yaml.safe_dump({'points': document}))
    _trajectory_loaded_or_documented(path)


@given(data=st.one_of(st.binary(max_size=64),
                      st.text(max_size=20).map(lambda text: text.encode('utf-16'))),
       suffix=st.sampled_from(['.csv', '.yaml']))
def test_random_bytes_as_a_trajectory_give_the_documented_error(tmp_path, data, suffix):
    path = tmp_path / ('bytes' + suffix)
    path.write_bytes(data)
    _trajectory_loaded_or_documented(path)


@given(row=st.integers(0, 2), column=st.integers(0, 5),
       value=st.one_of(st.none(), st.booleans(), st.text(max_size=4),
                       st.sampled_from([float('nan'), float('inf')]),
                       st.lists(st.floats(0, 1), min_size=1, max_size=2)))
def test_a_bad_sample_in_a_yaml_trajectory_is_refused_naming_the_file(tmp_path, row, column,
                                                                      value):
    rows = [list(r) for r in GOOD_ROWS]
    rows[row][column] = value
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'points': rows}))
    result = _trajectory_loaded_or_documented(path, where='points')
    assert isinstance(result, TrajectoryFileError)


@given(row=st.integers(0, 2), column=st.integers(0, 5),
       cell=st.one_of(st.text(',"\nabc', max_size=3),
                      st.sampled_from(['nan', 'inf', '1e999', ''])))
def test_a_bad_cell_in_a_csv_trajectory_is_refused_naming_the_file(tmp_path, row, column,
                                                                   cell):
    lines = ['t,x,y,z,psi,theta'] + [','.join(repr(v) for v in r) for r in GOOD_ROWS]
    cells = lines[row + 1].split(',')
    cells[column] = cell
    lines[row + 1] = ','.join(cells)
    path = tmp_path / 'bad.csv'
    path.write_text('\n'.join(lines) + '\n')
    result = _trajectory_loaded_or_documented(path)
    assert isinstance(result, TrajectoryFileError), lines


# ---------------------------------------------------------------- plain regressions

@pytest.mark.parametrize('text, match', [
    ('/**:\n  ros__parameters:\n    robot: {base: {L_A1: 1.0}}\n',
     "is not a CAN configuration: it has the section 'robot'"),
    ('/**:\n  ros__parameters:\n    interface: 5\n    channels: [can0]\n', 'interface must be'),
    ('/**:\n  ros__parameters:\n    channels: [can0, 5]\n', 'channels mixes integer, string'),
    ('/**:\n  ros__parameters:\n    channels: [0, 5]\n', 'channels must name CAN interfaces'),
    ('/**:\n  ros__parameters:\n    channels: [can0, null]\n', r'channels\[1\] is null'),
])
def test_hardware_detect_refuses_other_kinds_bad_names_and_nulls(tmp_path, text, match):
    path = tmp_path / 'can.yaml'
    path.write_text(text)
    with pytest.raises(HardwareDetectError, match=match) as info:
        configured_can_interfaces(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize('dotted, value, match', [
    ('workspace.hull', 5, 'workspace.hull must be a section'),
    ('workspace.hull.steps', 0.02, 'unknown parameter workspace.hull.steps'),
    ('workspace.cables.f_min', [float('nan')] * 8, 'workspace.cables.f_min contains NaN'),
    ('workspace.hull.directions', 10 ** 9, r'workspace.hull.directions = 1000000000 is outsid'),
    ('workspace.scenarios.scenario_2.description', 2, 'description must be a string'),
    ('workspace.scenarios.extra', {'description': 'x'}, 'not listed in'),
])
def test_workspace_files_name_the_file_and_the_key(tmp_path, dotted, value, match):
    path = tmp_path / 'workspace.yaml'
    _write_tree(path, _set(_parameters('workspace'), dotted, value))
    with pytest.raises(WorkspaceError, match=match) as info:
        load_workspace_config(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize('document, match', [
    ({'points': [[0.0, True, 0.0, 0.1, 0.0, 1.5]] + GOOD_ROWS[1:]},
     r'points\[0\]\[1\] = True is not a number'),
    ({'points': GOOD_ROWS, 'units': None}, '"units" must map'),
    ({'points': GOOD_ROWS, 'units': {'length': ['mm']}}, r"unit \['mm'\] of column"),
    ({'points': GOOD_ROWS, 'speed': 1.0}, r'unknown key\(s\) speed'),
    ({'points': [GOOD_ROWS[0], GOOD_ROWS[1][:3], GOOD_ROWS[2]]}, 'regular array'),
    ({'points': GOOD_ROWS[:1] + [[2.0, float('nan'), 0.0, 0.1, 0.0, 1.5]]},
     'points row 1 is not finite'),
])
def test_yaml_trajectories_name_the_file_and_the_row_or_key(tmp_path, document, match):
    path = tmp_path / 'trajectory.yaml'
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(TrajectoryFileError, match=match) as info:
        read_trajectory_samples(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize('data, match', [
    ('t,x,y,z,psi,theta\n0,0,0,0.1,0,1.5\n# comment\n2,0,0,0.1,0,nan\n'.encode(),
     'line 4: theta not finite'),
    ('t,x,y,z,psi,theta\n0,0,0,0.1,0,1.5\n2,0,0,0.1,0\n'.encode(), 'line 3 has 5 values'),
    ('t,x,y,z,psi,theta\n0,0,0,0.1,0,1.5\n'.encode('utf-16'), 'not a UTF-8 text file'),
    (b't,x,y,z,psi,theta\n0,0,0,0.1,0,1.5\x00\n', 'NUL'),
    ('t,x,y,z,psi,theta\n0,0,0,0.1,0,1.5\n2,"0,0,0.1,0,1.5\n'.encode(), 'line 3'),
])
def test_csv_trajectories_name_the_file_and_the_line(tmp_path, data, match):
    path = tmp_path / 'trajectory.csv'
    path.write_bytes(data)
    with pytest.raises(TrajectoryFileError, match=match) as info:
        read_trajectory_samples(path)
    assert str(path) in str(info.value)
