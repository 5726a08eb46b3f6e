# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
The drive bridge node against eight simulated CiA 402 drives on virtual CAN buses.

The simulated drives (cdpr_hw_can.sim_can_robot, a stand-in winch plant) run on
their own threads in real time; the node's CAN cycle runs from the harness's
timer (``loop: timer``). Between cycles the test sleeps a little so the
simulated drives can answer: this checks the node's wiring (boot, homing
refusal, homing, torque enable, joint states, watchdog on /diagnostics), not
timing.
"""

import time
import uuid

from cdpr_hw_can import can_config, sim_can_rig, sim_can_robot
from cdpr_kinematics import names
import node_graph
import numpy as np
import pytest
import yaml


def _can_yaml(tmp_path):
    document = yaml.safe_load(node_graph.CAN_YAML.read_text())
    values = document['/**']['ros__parameters']
    tag = uuid.uuid4().hex[:8]
    values.update(interface='virtual', sync_mode='bridge', stale_cycles=1000,
                  heartbeat_producer_ms=20, heartbeat_consumer_factor=10.0,
                  calibration_file=str(tmp_path / 'calibration.json'))
    values['channels'] = ['%s-%s' % (name, tag) for name in values['channels']]
    path = tmp_path / 'can.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def _cycles(graph, count, command=None):
    for _ in range(count):
        if command is not None:
            graph.publish_message('/' + names.TOPIC_DRIVE_COMMAND, command())
        graph.advance(0.001)
        time.sleep(2e-4)   # s of wall time for the simulated drives' threads


def _cycles_until(graph, done, command, timeout=5.0):
    """Cycle until ``done()``, for at least 40 cycles and at most ``timeout`` s of wall time."""
    deadline = time.monotonic() + timeout
    cycles = 0
    while cycles < 40 or not done():
        if time.monotonic() > deadline:
            break
        _cycles(graph, 1, command)
        cycles += 1


@pytest.fixture
def bench(rosless_graph_factory, tmp_path):
    path = _can_yaml(tmp_path)
    config = can_config.load_can_config(path)
    plant = sim_can_rig.make_plant()
    sim = sim_can_robot.SimCanRobot(config, plant, sim_can_robot.open_sim_buses(config))
    sim.start()
    overrides = {'drive_bridge': {'ros__parameters': {'can_config': str(path)}}}
    try:
        with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                                   init=True) as graph:
            node = node_graph.node_class('drive_bridge')()
            yield graph, node, plant
    finally:
        sim.shutdown()


def _trigger(graph, name):
    from std_srvs.srv import Trigger
    return graph.call_service(name, Trigger.Request())


def test_bridge_boots_refuses_torque_until_homed_then_runs(bench):
    from cdpr_msgs.msg import DriveCommand
    graph, node, plant = bench
    state = node_graph.lifecycle_state(graph, 'drive_bridge')
    assert state == 'inactive', [r.message for r in graph.log][-3:]
    _cycles(graph, 60)
    assert not node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
    assert any('refusing to enable torque' in r.message and 'home' in r.message
               for r in graph.log)
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
    # No joint states before homing: the cable lengths are unknown.
    assert not graph.topic('/' + names.TOPIC_JOINT_STATES).history
    at_homing = np.array(plant.cable_lengths, dtype=float)
    homed = _trigger(graph, '/cdpr/home')
    assert homed.success, homed.message
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'active'
    hold = -sim_can_rig.TENSION * sim_can_rig.WINCH_RADIUS   # N m balancing the cable

    def command():
        return DriveCommand(mode=DriveCommand.MODE_TORQUE, torque=[hold] * 8)

    # The drives answer from their own threads: on a loaded machine the enable
    # sequence can take more cycles of simulated time than on a quiet one.
    _cycles_until(graph, lambda: node.bridge.mode.name == 'ENABLED', command)
    assert node.bridge.mode.name == 'ENABLED'
    state = graph.last('/' + names.TOPIC_JOINT_STATES)
    assert list(state.name) == list(names.JOINT_NAMES)
    # Homed at the home pose: a length is the model's IK there plus how far the (stand-in)
    # winch has moved since homing, in every drive's own direction convention.
    from cdpr_hw_can import homing
    home = homing.home_cable_lengths(node.can_config.home_pose, node.params)
    moved = np.array(plant.cable_lengths, dtype=float) - at_homing
    np.testing.assert_allclose(np.array(state.position) - home, moved, atol=2e-4)
    np.testing.assert_allclose(state.effort, [hold] * 8)
    # Commands stop: the bridge's watchdog quick-stops the drives and says so.
    _cycles(graph, 30)
    assert node.bridge.mode.name == 'FAULT'
    graph.advance(1.0)
    diagnostics = [status for msg in graph.messages('/diagnostics') for status in msg.status]
    assert any('no drive command' in status.message for status in diagnostics)
