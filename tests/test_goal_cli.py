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
"""``cdpr goal``: argument handling without ROS, and goals sent under the harness."""

import argparse
import math

from cdpr_bringup import cli, goal_cli
from cdpr_common import names
import node_graph
import pytest


def _args(*argv):
    parser = argparse.ArgumentParser()
    goal_cli.register(parser.add_subparsers(dest='command'))
    return parser.parse_args(['goal'] + [str(a) for a in argv])


def test_units_are_converted_to_si():
    values = goal_cli.goal_values(_args(100, -50, 20, 10, 90, '--mm', '--deg',
                                        '--duration', 2.5, '--max-linear-velocity', 200))
    assert values['pose'] == pytest.approx((0.1, -0.05, 0.02, math.radians(10), math.pi / 2))
    assert values['duration'] == 2.5
    assert values['max_linear_velocity'] == pytest.approx(0.2)
    assert all(isinstance(v, float) for v in values['pose'])


@pytest.mark.parametrize('argv, match', [
    (('nan', 0, 0, 0, 1.5), 'argument x:'),
    ((0, 0, 'inf', 0, 1.5), 'argument z:'),
    ((0, 0, 0, 'abc', 1.5), 'argument psi:'),
    ((0, 0, 0, 0, 1.5, '--duration', -1), 'argument --duration:'),
    ((0, 0, 0, 0, 1.5, '--duration', '-1e-3'), 'argument --duration:'),
    ((0, 0, 0, 0, 1.5, '--max-linear-velocity', 'inf'), 'argument --max-linear-velocity:'),
    ((0, 0, 0, 0, 1.5, '--timeout', 0), 'argument --timeout:'),
])
def test_bad_numbers_are_refused_by_the_parser_naming_the_argument(argv, match, capsys):
    with pytest.raises(SystemExit) as exc:
        _args(*argv)
    assert exc.value.code == 2 and match in capsys.readouterr().err


@pytest.mark.parametrize('field, value, match', [
    ('x', float('nan'), 'X'), ('z', float('inf'), 'Z'), ('psi', 'abc', 'PSI'),
    ('theta', True, 'THETA'), ('duration', -1.0, 'duration'),
    ('max_angular_velocity', None, 'max-angular-velocity'), ('timeout', 0.0, 'timeout'),
])
def test_goal_values_refuse_bad_fields_before_any_ros(field, value, match):
    args = _args(0, 0, 0, 0, 1.5)
    setattr(args, field, value)
    with pytest.raises(goal_cli.GoalArgumentError, match=match):
        goal_cli.goal_values(args)


def test_negative_numbers_with_exponents_are_coordinates():
    values = goal_cli.goal_values(_args('-1e-3', '-2.5E-2', '-0', '-1e-1', '1.5'))
    assert values['pose'] == pytest.approx((-1e-3, -2.5e-2, 0.0, -0.1, 1.5))


def test_without_ros_the_command_says_what_to_do(capsys):
    # No rclpy on this machine (and the harness is not installed here).
    assert cli.main(['goal', '0.1', '0', '0', '0', '1.5708']) == goal_cli.EXIT_USAGE
    err = capsys.readouterr().err
    assert 'source /opt/ros/jazzy/setup.bash' in err and 'docker' in err
    # Bad numbers are refused by the parser (usage and one error line), exit 2 too.
    with pytest.raises(SystemExit) as exc:
        cli.main(['goal', 'nan', '0', '0', '0', '1.5'])
    assert exc.value.code == 2
    assert 'argument x: value must be finite' in capsys.readouterr().err


def _run(graph, *argv):
    import rclpy
    return goal_cli.run_goal(_args(*argv), rclpy_module=rclpy,
                             spin_once=lambda: graph.advance(0.01),
                             clock=lambda: graph.now_ns * 1e-9)


@pytest.fixture
def stack(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        node_graph.start_stack(graph)
        graph.advance(0.2)
        yield graph


def test_rejected_goal_exits_1_with_the_reason(stack, capsys):
    assert _run(stack, 5.0, 0.0, 0.0, 0.0, 1.5708) == goal_cli.EXIT_FAILED
    out = capsys.readouterr().out
    assert 'rejected (outside_workspace)' in out and 'outside the base' in out
    (goal,) = stack.messages('/' + names.TOPIC_POSE_GOAL)
    assert goal.goal_id.startswith('cli_') and goal.pose.x == 5.0
    assert goal.header.frame_id == names.FRAME_BASE


def test_goal_rejected_for_its_angle_prints_the_feasible_phi_interval(stack, capsys):
    assert _run(stack, 0.1, 0.05, 0.1, 0.0, 3.1) == goal_cli.EXIT_FAILED
    out = capsys.readouterr().out
    assert 'rejected (out_of_range)' in out and 'theta 3.1 rad outside' in out
    assert 'feasible at rest at P = [0.1, 0.05, 0.1] m with psi = 0 rad: phi in [' in out


def test_goal_succeeds_and_exits_0(stack, capsys):
    assert _run(stack, 20, 0, 10, 0, 90, '--mm', '--deg', '--duration', 1.0) == 0
    out = capsys.readouterr().out
    assert 'succeeded' in out
    pose = stack.last('/' + names.TOPIC_POSE).pose
    assert abs(pose.x - 0.02) < 2e-3 and abs(pose.z - 0.01) < 2e-3


def test_no_wait_returns_after_sending(stack, capsys):
    assert _run(stack, 0.0, 0.0, 0.0, 0.0, 1.5708, '--no-wait') == goal_cli.EXIT_SUCCEEDED
    assert 'sent goal cli_' in capsys.readouterr().out
    assert stack.messages('/' + names.TOPIC_GOAL_STATUS)


def test_no_planner_times_out(rosless_graph_factory, capsys):
    with rosless_graph_factory(init=True) as graph:
        assert _run(graph, 0.0, 0.0, 0.0, 0.0, 1.5, '--timeout', 1.0) == goal_cli.EXIT_TIMEOUT
        assert 'no planner subscribed' in capsys.readouterr().err
