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
Properties of the command line: random argv for every ``cdpr`` subcommand, in-process.

``cli.main(argv)`` returns 0, 1 or 2, or argparse exits with 0 (help) or 2
(usage error); a failure prints a message and never a traceback. Subcommands
that would start heavy work (``sim``, ``workspace``, ``can sim-drives``) get a
missing configuration file, so that only the parsing and the early validation
run. Negative numbers with exponents are values (``--pose -1e-3 ...``).
"""

import sys

from cdpr_bringup import cli
from hypothesis import given, settings, strategies as st
from strategies import finite_floats

MISSING = '/nonexistent/cdpr_property_test.yaml'

numbers = st.one_of(
    finite_floats.map(repr), finite_floats.map(lambda x: '%e' % x),
    st.sampled_from(['-1e-3', '-2.5E+2', '1e200', '-1e308', 'nan', '-inf', 'inf', '0', '-0',
                     '12', '1.5708', '3.0', '-.5']))
tokens = st.one_of(numbers, st.text(max_size=6), st.sampled_from(['-', '--', '-e', '--x']))

#: Subcommand, its options, and the fixed tail that stops heavy work early.
COMMANDS = {
    ('ik',): (['--pose', '--mm', '--deg', '--json'], []),
    ('model',): (['--pose', '--vel', '--acc', '--mm', '--deg', '--json'], []),
    ('fk',): (['--lengths', '--no-refine', '--candidates', '--json'], []),
    ('workspace',): (['--box', '--directions', '--accuracy', '--step', '--psi', '--theta',
                      '--centre', '--clearance', '--f-min', '--f-max', '--grid', '--slices',
                      '--slice-spacing', '--scenario'], ['--robot', MISSING]),
    ('sim', 'circle'): (['--duration', '--seed', '--mismatch'], ['--sim-config', MISSING]),
    ('sim', 'goal'): (['--duration', '--seed', '--mm', '--deg'], ['--sim-config', MISSING]),
    ('can', 'busload'): (['--rate', '--ceiling', '--json'], []),
    ('can', 'sim-drives'): (['--duration', '--interface'], ['--config', MISSING]),
    ('goal',): (['--duration', '--timeout', '--max-linear-velocity', '--max-angular-velocity',
                 '--mm', '--deg', '--no-wait'], []),
    ('report',): (['--json', '--no-plots'], []),
}


def _run(argv, capsys):
    """Run ``cdpr argv`` in-process; return (status, stderr); fail on any exception."""
    try:
        status = cli.main(argv)
    except SystemExit as exc:           # argparse: usage error (2) or --help (0)
        status = exc.code
    captured = capsys.readouterr()
    assert status in (0, 1, 2), (argv, status, captured.err)
    assert 'Traceback' not in captured.err, (argv, captured.err)
    if status == 2:
        assert 'error' in captured.err or 'usage' in captured.out, (argv, captured)
    return status, captured


@st.composite
def argvs(draw, command):
    options, tail = COMMANDS[command]
    words = draw(st.lists(st.one_of(st.sampled_from(options), tokens), max_size=14))
    positional = draw(st.lists(numbers, max_size=6))
    return list(command) + positional + words + tail


@settings(max_examples=40)
@given(data=st.data(), command=st.sampled_from(sorted(COMMANDS)))
def test_random_argv_never_escapes(data, command, capsys, monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, 'rclpy', None)   # cdpr goal: no ROS, exit 2
    argv = data.draw(argvs(command))
    if command == ('report',):
        path = tmp_path / 'bag.mcap'
        path.write_bytes(data.draw(st.binary(max_size=64)))
        argv = ['report', str(path)] + argv[1:]
    _run(argv, capsys)


@settings(max_examples=30)
@given(pose=st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3),
       psi=st.floats(-0.3, 0.3), theta=st.floats(1.2, 1.9))
def test_negative_numbers_with_exponents_parse(pose, psi, theta, capsys):
    argv = ['ik', '--pose'] + ['%.6e' % v for v in pose + [psi, theta]] + ['--json']
    status, captured = _run(argv, capsys)
    assert status == 0, captured.err


@settings(max_examples=30)
@given(value=finite_floats)
def test_any_finite_number_is_a_value_of_an_option(value, capsys):
    status, captured = _run(['ik', '--pose', '%e' % value, '0', '0', '0', '1.5708'], capsys)
    assert 'expected 5 arguments' not in captured.err
    assert status in (0, 2) and ('inf' not in captured.out)
