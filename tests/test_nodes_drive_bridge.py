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
The drive bridge, the ``can`` hardware of the controller process, on virtual CAN buses.

The simulated CiA 402 drives (cdpr_hw_can.sim_can_robot) run on their own
threads in real time. The first test plays the controller's loop itself
(``hardware.read`` / ``hardware.write``, sleeping a little between cycles so
that the drives can answer); the second runs the whole controller process with
``hardware: can`` and ``simulate_drives: true`` from the harness's timers. They
check the wiring (boot, homing refusal, homing, torque enable, measurements,
engagement, life cycle, watchdog on /diagnostics), not timing. The bridge starts
unconfigured; the tests drive its life cycle as the user (``ros2 lifecycle
set``, :func:`node_graph.lifecycle_set`) or as the launch's ``autostart:=``
(:func:`node_graph.start_stack`) does.
"""

import time
import uuid

from cdpr_hardware_interface.hardware_interface import DriveMode, JointStateBuffer, ReturnType
from cdpr_hw_can import can_config, homing, sim_can_rig, sim_can_robot
import node_graph
import numpy as np
import pytest
import yaml

PERIOD = 1e-3   # [s]


def _can_yaml(tmp_path):
    document = yaml.safe_load(node_graph.CAN_YAML.read_text())
    values = document['/**']['ros__parameters']
    tag = uuid.uuid4().hex[:8]
    # Heartbeat timeout 1 s: the drives' threads may starve for a while on a loaded CI
    # machine, and this file checks wiring, not timing.
    values.update(interface='virtual', sync_mode='bridge', stale_cycles=1000,
                  heartbeat_producer_ms=20, heartbeat_consumer_factor=50.0,
                  calibration_file=str(tmp_path / 'calibration.json'))
    values['channels'] = ['%s-%s' % (name, tag) for name in values['channels']]
    path = tmp_path / 'can.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


class _Loop:
    """The controller's cycle, played by the test: read, then write (torque, mode)."""

    def __init__(self, hardware):
        self.hardware = hardware
        self.state = JointStateBuffer()
        self.t = 0.0

    def cycles(self, count, torques=None, mode=DriveMode.TORQUE, write=True):
        for _ in range(count):
            self.hardware.read(self.t, PERIOD, self.state)
            if write:
                self.hardware.write(self.t, PERIOD, np.zeros(8) if torques is None else torques,
                                    mode)
            self.t += PERIOD
            time.sleep(2e-4)   # s of wall time for the simulated drives' threads
        return self.state

    def until(self, done, torques, timeout=5.0):
        """Cycle until ``done()``, at least 40 cycles, at most ``timeout`` s of wall time."""
        deadline = time.monotonic() + timeout
        count = 0
        while count < 40 or not done():
            if time.monotonic() > deadline:
                break
            self.cycles(1, torques)
            count += 1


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
            node.destroy_node()
    finally:
        sim.shutdown()


def _events(graph):
    """Publish the bridge's queued events on /diagnostics; every status message so far."""
    graph.advance(1.0)     # one diagnostics_period
    return [status.message for msg in graph.messages('/diagnostics') for status in msg.status]


def _trigger(graph, name):
    from std_srvs.srv import Trigger
    return graph.call_service(name, Trigger.Request())


def test_bridge_boots_refuses_torque_until_homed_then_runs(bench):
    graph, node, plant = bench
    hardware = node.hardware
    loop = _Loop(hardware)
    # Unconfigured until asked: no bus is open, the loop reads nothing valid.
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'
    assert hardware.bridge is None
    assert not loop.cycles(5).valid
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'configure'), \
        [r.message for r in graph.log][-3:]
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
    loop.cycles(60)
    assert not node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
    assert any('refusing to enable torque' in r.message and 'home' in r.message
               for r in graph.log)
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
    # Parked and not homed: no measurement the controller could use.
    assert not loop.cycles(1).valid
    at_homing = np.array(plant.cable_lengths, dtype=float)
    homed = _trigger(graph, '/cdpr/home')
    assert homed.success, homed.message
    assert not loop.cycles(1).valid               # homed, but the drives are parked
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'active'
    hold = np.full(8, -sim_can_rig.TENSION * sim_can_rig.WINCH_RADIUS)   # N m on the cable
    # The drives answer from their own threads: on a loaded machine the enable
    # sequence can take more cycles than on a quiet one.
    loop.until(lambda: hardware.bridge.mode.name == 'ENABLED', hold)
    assert hardware.bridge.mode.name == 'ENABLED'
    state = loop.cycles(1, hold)
    assert state.valid
    # Homed at the home pose: a length is the model's IK there plus how far the (stand-in)
    # winch has moved since homing, in every drive's own direction convention.
    home = homing.home_cable_lengths(hardware.config.home_pose, node.params)
    moved = np.array(plant.cable_lengths, dtype=float) - at_homing
    np.testing.assert_allclose(state.position - home, moved, atol=2e-4)
    np.testing.assert_allclose(state.effort, hold)
    # Deactivate: parked, no longer a valid measurement.
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'deactivate')
    assert not loop.cycles(5, hold).valid
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
    loop.until(lambda: hardware.bridge.mode.name == 'ENABLED', hold)
    assert hardware.bridge.mode.name == 'ENABLED', _events(graph)
    # The loop stops writing: the bridge's watchdog quick-stops the drives and says so.
    loop.cycles(30, write=False)
    assert hardware.bridge.mode.name == 'FAULT'
    assert hardware.write(loop.t, PERIOD, hold, DriveMode.TORQUE) is ReturnType.ERROR
    messages = _events(graph)
    assert any('no drive command' in message for message in messages), messages
    # Clean up: quick stop and buses closed; unconfigured.
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'deactivate')
    assert node_graph.lifecycle_set(graph, 'drive_bridge', 'cleanup')
    assert hardware.bridge is None
    assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'


def _run(graph, seconds):
    for _ in range(int(round(seconds / PERIOD))):
        graph.advance(PERIOD)
        time.sleep(2e-4)


def _run_until(graph, done, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        _run(graph, 0.02)
    return done()


def _can_process_parameters(tmp_path):
    return node_graph.shipped_parameters({'/**': {'ros__parameters': {
        'hardware': 'can', 'simulate_drives': True,
        'calibration_file': str(tmp_path / 'calibration.json')}}})


def test_controller_process_on_simulated_can_drives(rosless_graph_factory, tmp_path):
    """hardware: can + simulate_drives: the controller engages only once torque is on."""
    with rosless_graph_factory(parameters=_can_process_parameters(tmp_path),
                               init=True, history_depth=50) as graph:
        # As `ros2 launch ... sim:=false can_interface:=virtual autostart:=configure`.
        nodes = node_graph.start_stack(graph, names=('controller',), autostart='configure')
        controller, bridge = nodes['controller'], nodes['drive_bridge']
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
        _run(graph, 0.1)
        assert controller.controller.state.name == 'IDLE'      # parked: nothing to hold
        assert _trigger(graph, '/cdpr/home').success
        _run(graph, 0.1)
        # Homed but inactive: still no torque, whatever the loop computes.
        assert controller.controller.state.name == 'IDLE'
        assert not bridge.hardware.active
        np.testing.assert_array_equal(controller.control.samples.effort, 0.0)
        assert node_graph.lifecycle_set(graph, 'drive_bridge', 'activate')
        assert _run_until(graph, lambda: controller.controller.state.name == 'HOLDING')
        assert bridge.hardware.bridge.mode.name == 'ENABLED'
        # The loop holds the simulated robot where it was homed.
        plant = bridge.hardware.simulator.plant
        start = plant.true_pose.copy()
        _run(graph, 0.3)
        assert np.linalg.norm(plant.true_pose[:3] - start[:3]) < 2e-3
        # Deactivated under the controller: no feedback, it faults and holds; nothing falls.
        assert node_graph.lifecycle_set(graph, 'drive_bridge', 'deactivate')
        _run(graph, 0.1)
        assert controller.controller.state.name == 'FAULT'
        assert controller.controller.fault.name == 'FEEDBACK_TIMEOUT'
        assert np.linalg.norm(plant.true_pose[:3] - start[:3]) < 2e-3
        reset = _trigger(graph, '/cdpr/reset')
        assert not reset.success and 'no valid measurement' in reset.message
        controller.destroy_node()


def test_autostart_stays_unconfigured_without_the_launch_argument(rosless_graph_factory,
                                                                  tmp_path):
    """The launch's default (autostart:=false): buses closed until ros2 lifecycle set."""
    with rosless_graph_factory(parameters=_can_process_parameters(tmp_path),
                               init=True) as graph:
        nodes = node_graph.start_stack(graph, names=('controller',))
        controller, bridge = nodes['controller'], nodes['drive_bridge']
        _run(graph, 0.05)
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'unconfigured'
        assert bridge.hardware.bridge is None
        assert controller.controller.state.name == 'IDLE'
        assert node_graph.lifecycle_set(graph, 'drive_bridge', 'configure')
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
        controller.destroy_node()


def test_autostart_true_activates_only_with_a_homing(rosless_graph_factory, tmp_path):
    """autostart:=true: configure, then activate, which the bridge refuses until homed."""
    with rosless_graph_factory(parameters=_can_process_parameters(tmp_path),
                               init=True) as graph:
        nodes = node_graph.start_stack(graph, names=('controller',), autostart='true')
        controller = nodes['controller']
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'inactive'
        assert any('refusing to enable torque' in r.message for r in graph.log)
        _run(graph, 0.1)                       # the drives' feedback, read by the loop
        assert _trigger(graph, '/cdpr/home').success
        controller.destroy_node()
    assert (tmp_path / 'calibration.json').is_file()
    # The next start with the same homing file: configured and activated, holding.
    with rosless_graph_factory(parameters=_can_process_parameters(tmp_path),
                               init=True) as graph:
        nodes = node_graph.start_stack(graph, names=('controller',), autostart='true')
        controller, bridge = nodes['controller'], nodes['drive_bridge']
        assert node_graph.lifecycle_state(graph, 'drive_bridge') == 'active'
        assert _run_until(graph, lambda: controller.controller.state.name == 'HOLDING')
        assert bridge.hardware.bridge.mode.name == 'ENABLED'
        controller.destroy_node()
