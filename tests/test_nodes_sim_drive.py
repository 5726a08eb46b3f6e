# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
The simulated drive node holds the winches on its brakes outside MODE_TORQUE.

Before the first command, on MODE_HOLD / MODE_QUICK_STOP / MODE_DISABLED and
when the commands stop (watchdog), the node steps its plant with
:meth:`cdpr_control.simulated_robot.SimulatedRobot.hold_step`, the same brake
as the offline stack: the encoder lengths stay, the cables stay taut.
"""

from cdpr_kinematics import names
import node_graph
import numpy as np
import pytest


def _command(node, sequence, mode, torque):
    from cdpr_control import control_conversions
    return control_conversions.drive_command_msg(node.get_clock().now().to_msg(), sequence,
                                                 mode, torque)


def _lengths(graph):
    return np.array(graph.last('/' + names.TOPIC_JOINT_STATES).position)


@pytest.mark.parametrize('mode', ['MODE_HOLD', 'MODE_QUICK_STOP', 'MODE_DISABLED', 'watchdog'])
def test_drive_node_brakes_outside_torque_mode(rosless_graph_factory, mode):
    from cdpr_kinematics.ros_graph import qos_profile
    rng = np.random.default_rng(5)
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True,
                               history_depth=20) as graph:
        from cdpr_msgs.msg import DriveCommand
        drive = node_graph.node_class('sim_drive')()
        robot = drive.robot
        graph.advance(0.05)                       # no command yet: braked
        assert robot.braked
        start = _lengths(graph)
        # Torque mode: the motors move under a torque off the holding one.
        hold = robot.holding_torques
        for k in range(50):
            graph.publish_message('/' + names.TOPIC_DRIVE_COMMAND, _command(
                drive, k, DriveCommand.MODE_TORQUE, hold + rng.normal(0.0, 0.05, 8)),
                qos=qos_profile('stream'))
            graph.advance(1e-3)
        assert not robot.braked
        assert np.abs(_lengths(graph) - start).max() > 0.0
        if mode != 'watchdog':
            graph.publish_message('/' + names.TOPIC_DRIVE_COMMAND, _command(
                drive, 50, getattr(DriveCommand, mode), np.zeros(8)),
                qos=qos_profile('stream'))
        graph.advance(0.05)      # > command_timeout: the watchdog brakes as well
        assert robot.braked
        held = _lengths(graph)
        position = robot.true_pose[:3]
        graph.advance(0.5)
        np.testing.assert_array_equal(_lengths(graph), held)
        assert np.linalg.norm(robot.true_pose[:3] - position) < 1e-3      # m over 0.5 s
        assert robot.actuated_tensions.min() > 0.0
