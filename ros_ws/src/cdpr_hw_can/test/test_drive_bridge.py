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
"""The drive bridge against 8 simulated CiA 402 drives on virtual CAN buses."""

import dataclasses
import time

import can
from cdpr_hardware_interface.hardware_interface import DriveMode
from cdpr_hw_can import busload, cia402, drive_bridge, homing, nmt, objects as od, sim_can_rig
from cdpr_hw_can.drive_bridge import BridgeMode
from cdpr_hw_can.events import EventKind, Severity
import numpy as np
import pytest

State = cia402.State


@pytest.fixture
def rig(tmp_path):
    """Bridge and simulated drives, booted, homed and enabled."""
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path))
    try:
        rig.boot_home_enable()
        rig.bridge.drain_events()
        yield rig
    finally:
        rig.close()


def kinds(events):
    """Return the set of event kinds."""
    return {event.kind for event in events}


def assert_safe(rig, cycles=5):
    """Run a few cycles and check every reachable drive has stopped producing torque."""
    rig.cycle(rig.hold_torque(), count=cycles)
    assert rig.bridge.mode is BridgeMode.FAULT
    for k, sim in enumerate(rig.sim.drives):
        if rig.sim.config.drives[k].bus not in rig.sim.bus_off and not sim.silent:
            assert not sim.torque_enabled, (k, sim.state)


def recover(rig):
    """Fault reset, re-enable; check torque control is back."""
    rig.bridge.fault_reset()
    rig.cycle(count=10)
    assert rig.bridge.mode is BridgeMode.DISABLED, rig.bridge.states
    rig.bridge.enable()
    rig.cycle(rig.hold_torque(), count=6)
    assert rig.bridge.mode is BridgeMode.ENABLED
    assert all(sim.torque_enabled for sim in rig.sim.drives)


def test_boot_configures_cst_mode_pdos_and_heartbeat(rig):
    for sim, drive in zip(rig.sim.drives, rig.config.drives):
        assert sim.values[(od.OD_MODES_OF_OPERATION, 0)] == od.MODE_CYCLIC_SYNC_TORQUE
        assert sim.values[(od.OD_COMMUNICATION_CYCLE_PERIOD, 0)] == 1000   # us
        assert sim.values[(od.OD_INTERPOLATION_TIME_PERIOD, 1)] == 1
        assert sim.values[(od.OD_INTERPOLATION_TIME_PERIOD, 2)] == -3
        assert sim.values[(od.OD_PRODUCER_HEARTBEAT_TIME, 0)] == 20
        assert sim.values[(od.OD_TPDO_MAPPING, 1)] == 0x60410010
        assert sim.values[(od.OD_TPDO_MAPPING, 2)] == 0x60640020
        assert sim.values[(od.OD_TPDO_MAPPING + 1, 1)] == 0x606C0020
        assert sim.values[(od.OD_RPDO_MAPPING, 1)] == 0x60400010
        assert sim.values[(od.OD_RPDO_MAPPING, 2)] == 0x60710010
        # Unused PDOs stay invalid (no bus load).
        assert sim.values[(od.OD_TPDO_COMMUNICATION + 2, 1)] & od.PDO_COB_ID_INVALID
        # 0x6072 max torque covers the clamp: 2.5 N m / 1.27 N m = 1969 per mille.
        assert sim.values[(od.OD_MAX_TORQUE, 0)] == int(np.ceil(2.5 / 1.27 * 1000))
        assert sim.torque_enabled


def test_torque_commands_with_position_feedback(rig):
    """1 kHz cycles: a PD on cable length through the bridge moves every winch 5 mm."""
    plant, bridge = rig.plant, rig.bridge
    # Bumpless enable: the holding torque went out with the enable command, so the
    # winches never ran free (free fall for 1 ms would be 2.5 rad/s).
    assert np.all(np.abs(plant.motor_velocities) < 0.05)
    start = plant.cable_lengths.copy()
    target = start + 0.005
    kp, kd = 60.0, 1.5      # [N m / m], [N m s / m] on the winch torque

    def control(fb):
        return rig.hold_torque() + kp * (target - fb.lengths) - kd * fb.velocities

    for _ in range(400):
        fb = rig.cycle(control)
        # Feedback read before this cycle's write = plant state sampled at the
        # previous SYNC, two plant steps ago: within ~2 steps of motion (3 allowed
        # for the acceleration) plus encoder quantisation.
        lag = np.abs(plant.motor_velocities) * WINCH_STEP + 2.0 * LENGTH_PER_COUNT
        assert np.all(np.abs(fb.lengths - plant.cable_lengths) <= lag + 1e-9)
    assert np.all(np.abs(plant.cable_lengths - target) < 2e-4)
    # Velocity feedback in m/s, from 0x606C increments per second.
    assert np.allclose(fb.velocities, 0.0, atol=5e-3)
    assert bridge.counters['malformed'] == 0 and bridge.counters['stale'] == 0
    # The drives applied the commanded torque (per mille quantisation 1.27 mN m).
    assert np.allclose(rig.sim.applied_torques, control(bridge.read()), atol=2e-3)


WINCH_STEP = 3e-3 * sim_can_rig.WINCH_RADIUS       # three periods, in m per (rad/s)
LENGTH_PER_COUNT = 2 * np.pi * sim_can_rig.WINCH_RADIUS / 131072


def test_emcy_fault_quick_stops_and_fault_reset_recovers(rig):
    rig.sim.inject_emcy(2, code=0x2310, register=0x03)
    rig.cycle(rig.hold_torque(), count=2)
    events = rig.bridge.drain_events()
    emcy = [e for e in events if e.kind is EventKind.EMCY]
    assert emcy and emcy[0].joint == 'cable_3' and emcy[0].code == 0x2310
    assert 'over-current' in emcy[0].message and emcy[0].severity is Severity.ERROR
    assert EventKind.DRIVE_FAULT in kinds(events)
    assert_safe(rig)
    assert rig.bridge.states[2] is State.FAULT
    with pytest.raises(drive_bridge.BridgeError, match='fault_reset'):
        rig.bridge.enable()
    recover(rig)
    assert EventKind.FAULT_CLEARED in kinds(rig.bridge.drain_events())


def test_emcy_is_followed_by_a_read_of_the_error_register(rig):
    """Issue 13: one SDO upload of 0x1001 after the EMCY; its bits named in an event."""
    rig.sim.inject_emcy(4, code=0x4310, register=0x09)
    rig.cycle(rig.hold_torque(), count=3)
    events = [e for e in rig.bridge.drain_events() if e.kind is EventKind.ERROR_REGISTER]
    assert [(e.joint, e.code, e.severity) for e in events] == [
        ('cable_13', 0x09, Severity.WARN)]
    assert events[0].message == ('error register 0x1001 = 0x09 (generic, temperature), '
                                 'as the EMCY said')
    assert rig.bridge.counters['unknown'] == 0
    # A register that disagrees with the EMCY's is reported as such.
    rig.bridge.supervision.on_emcy(0, bytes((0x10, 0x23, 0x03, 0, 0, 0, 0, 0)))
    rig.sim.drives[0].values[(od.OD_ERROR_REGISTER, 0)] = 0x01
    rig.cycle(count=3)
    events = [e for e in rig.bridge.drain_events() if e.kind is EventKind.ERROR_REGISTER]
    assert [e.message for e in events] == [
        'error register 0x1001 = 0x01 (generic), the EMCY said 0x03']
    # An SDO response nobody asked for is not decoded.
    rig.bridge.supervision.on_sdo_response(0, None, can.Message(data=bytes(8)), 0.0)
    assert rig.bridge.counters['unknown'] == 1


def test_lost_heartbeat_is_a_fault(rig):
    rig.sim.lose_heartbeat(5)
    timeout = rig.config.heartbeat_timeout
    for _ in range(int(3 * timeout / rig.config.period)):
        rig.cycle(rig.hold_torque())
        if rig.bridge.mode is BridgeMode.FAULT:
            break
    events = [e for e in rig.bridge.drain_events() if e.kind is EventKind.HEARTBEAT_LOST]
    assert events and events[0].joint == 'cable_23' and events[0].severity is Severity.ERROR
    assert_safe(rig)
    with pytest.raises(drive_bridge.BridgeError):
        rig.bridge.enable()
    rig.sim.drives[5].heartbeat_enabled = True
    rig.cycle(count=int(2 * rig.config.heartbeat_producer_ms))
    recover(rig)


def test_bus_off_stops_every_drive_and_recovers_after_restart(rig):
    rig.sim.inject_bus_off('can1')
    rig.cycle(rig.hold_torque(), count=3)
    events = rig.bridge.drain_events()
    bus_off = [e for e in events if e.kind is EventKind.BUS_OFF]
    assert bus_off and bus_off[0].bus == 'can1'
    assert_safe(rig)
    with pytest.raises(drive_bridge.BridgeError, match='restart'):
        rig.bridge.fault_reset()
    rig.sim.recover_bus('can1')
    rig.cycle(count=2)
    events = rig.bridge.drain_events()
    assert EventKind.BUS_RECOVERED in kinds(events)
    assert any(e.kind is EventKind.EMCY and e.code == 0x8140 for e in events)
    recover(rig)


def test_dropped_and_short_frames_are_counted_never_fatal(rig):
    rig.sim.drop_tpdos(1, 4)
    rig.sim.wrong_pdo_length(4, 3)
    before = rig.bridge.counters['missed_tpdo']
    rig.cycle(rig.hold_torque(), count=10)
    assert rig.bridge.mode is BridgeMode.ENABLED
    assert rig.bridge.counters['malformed'] == 3
    assert rig.bridge.counters['missed_tpdo'] > before
    events = rig.bridge.drain_events()
    malformed = [e for e in events if e.kind is EventKind.MALFORMED_FRAME]
    # Throttled: one event for the three frames, with the lengths in the message.
    assert len(malformed) == 1 and 'needs 6' in malformed[0].message
    assert malformed[0].joint == 'cable_13'
    # Garbage on the bus: unknown ids, a remote frame, an EMCY of the wrong length.
    bus = rig.sim.buses['can0']
    bus.send(can.Message(arbitration_id=0x123, data=b'\x01', is_extended_id=False))
    bus.send(can.Message(arbitration_id=0x181, is_remote_frame=True, is_extended_id=False))
    bus.send(can.Message(arbitration_id=0x081, data=b'\x10', is_extended_id=False))
    bus.send(can.Message(arbitration_id=0x701, data=b'\x33', is_extended_id=False))
    # The IMU's TPDO (node 32 on can3) is known: not 'unknown'.
    rig.sim.buses['can3'].send(can.Message(arbitration_id=0x1A0, data=bytes(8),
                                           is_extended_id=False))
    rig.cycle(rig.hold_torque(), count=2)
    assert rig.bridge.mode is BridgeMode.ENABLED
    assert rig.bridge.counters['unknown'] == 2
    assert rig.bridge.counters['foreign'] == 1
    assert rig.bridge.counters['malformed'] == 5


def test_stale_and_out_of_order_frames_are_ignored(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path, stale_cycles=3)
    buses = {name: sim_can_rig.ScriptedBus() for name in config.bus_names}
    now = [1000.0]
    bridge = drive_bridge.DriveBridge(config, np.full(8, 0.03), buses,
                                      wall_clock=lambda: now[0])

    def tpdo1(position, timestamp):
        return can.Message(arbitration_id=0x181, data=pdo_bytes(position),
                           is_extended_id=False, timestamp=timestamp)

    def pdo_bytes(position):
        return cia402.statusword_for_state(State.OPERATION_ENABLED).to_bytes(2, 'little') + \
            int(position).to_bytes(4, 'little', signed=True)

    buses['can0'].incoming = [tpdo1(100, 999.9995)]
    bridge.read()
    assert bridge.feedback.counts[0] == 100
    # Older than the previous frame: out of order.  Newer, but 10 periods old: stale.
    now[0] = 1000.01
    buses['can0'].incoming = [tpdo1(200, 999.9990), tpdo1(300, 1000.0)]
    bridge.read()
    assert bridge.feedback.counts[0] == 100
    assert bridge.counters['out_of_order'] == 1 and bridge.counters['stale'] == 1
    assert not bridge.feedback.fresh[0]
    events = bridge.drain_events()
    assert {EventKind.OUT_OF_ORDER_FRAME, EventKind.STALE_FRAME} <= kinds(events)
    # Fresh again.
    buses['can0'].incoming = [tpdo1(400, now[0])]
    bridge.read()
    assert bridge.feedback.counts[0] == 400 and bridge.feedback.fresh[0]
    # Before boot nothing is sent, whatever the command.
    bridge.write(np.zeros(8))
    assert all(not bus.sent for bus in buses.values())


def test_rpdo_bytes_on_the_wire(tmp_path):
    """Exact RPDO1 bytes: controlword 0x000F, target torque in per mille, signs applied."""
    config = sim_can_rig.virtual_config(tmp_path)
    buses = {name: sim_can_rig.ScriptedBus() for name in config.bus_names}
    bridge = drive_bridge.DriveBridge(config, np.full(8, 0.03), buses)
    bridge.mode = BridgeMode.ENABLED      # as after boot() and enable()
    bridge.write(np.array([0.127, 0.127, -1.27, 0.0, 0.0, 0.0, 0.0, 2.5]))
    sent = buses['can0'].sent
    # node 1 (+1): 0.127 N m / 1.27 N m = 100 per mille; node 2 (sign -1): -100.
    assert sent[0] == (0x201, bytes([0x0F, 0x00, 0x64, 0x00]))
    assert sent[1] == (0x202, bytes([0x0F, 0x00, 0x9C, 0xFF]))
    assert sent[2] == (0x080, b'')          # SYNC after the RPDOs
    assert buses['can1'].sent[0] == (0x203, bytes([0x0F, 0x00, 0x18, 0xFC]))   # -1000
    # node 8, sign -1: 2.5 N m -> -1969 per mille.
    assert buses['can3'].sent[1] == (0x208, (0x000F).to_bytes(2, 'little')
                                     + (-1969).to_bytes(2, 'little', signed=True))


def test_watchdog_quick_stops_without_commands(rig):
    for _ in range(rig.config.watchdog_cycles + 1):
        rig.bridge.read()
    assert EventKind.WATCHDOG in kinds(rig.bridge.drain_events())
    assert_safe(rig)
    recover(rig)


def test_bad_torque_command_quick_stops_and_clamp_limits(rig):
    rig.cycle(np.full(8, 100.0), count=1)
    rig.cycle(np.full(8, 100.0), count=1)
    assert np.allclose(rig.sim.applied_torques, 2.5, atol=2e-3)   # torque_limit_nm
    assert rig.bridge.counters['clamped'] == 2
    torques = rig.hold_torque()
    torques[3] = np.nan
    rig.bridge.write(torques)
    events = rig.bridge.drain_events()
    assert EventKind.TORQUE_CLAMPED in kinds(events)
    assert EventKind.BAD_COMMAND in kinds(events)
    assert_safe(rig)
    rig.bridge.fault_reset()
    rig.cycle(count=5)
    rig.bridge.enable()
    rig.cycle(rig.hold_torque(), count=5)
    rig.bridge.write(np.zeros(3))
    assert EventKind.BAD_COMMAND in kinds(rig.bridge.drain_events())


def test_drive_reboot_drops_calibration(rig):
    rig.sim.drives[0].power_on()
    rig.cycle(rig.hold_torque(), count=3)
    events = rig.bridge.drain_events()
    assert EventKind.DRIVE_REBOOTED in kinds(events)
    assert EventKind.CALIBRATION_INVALID in kinds(events)
    assert rig.bridge.calibration is None
    assert np.all(np.isnan(rig.bridge.read().lengths))
    rig.bridge.fault_reset()
    rig.cycle(count=5)
    with pytest.raises(homing.CalibrationError, match='home'):
        rig.bridge.enable()
    rig.bridge.home(rig.plant.cable_lengths)
    with pytest.raises(drive_bridge.BridgeError, match='boot'):
        rig.bridge.enable()     # the rebooted drive is PRE-OPERATIONAL, unmapped
    # Recovery: boot again (NMT + SDO configuration), home, enable.
    rig.bridge.boot()
    rig.cycle(count=3)
    rig.bridge.home(rig.plant.cable_lengths)
    rig.bridge.enable()
    rig.cycle(rig.hold_torque(), count=6)
    assert rig.bridge.mode is BridgeMode.ENABLED
    assert all(sim.torque_enabled for sim in rig.sim.drives)


def test_hold_and_quick_stop_commands(rig):
    rig.cycle(rig.hold_torque(), count=3, mode=DriveMode.HOLD)
    assert all(s is State.SWITCHED_ON for s in rig.bridge.states)
    assert rig.bridge.mode is BridgeMode.ENABLED
    rig.cycle(rig.hold_torque(), count=3)
    assert all(s is State.OPERATION_ENABLED for s in rig.bridge.states)
    rig.cycle(rig.hold_torque(), count=3, mode=DriveMode.QUICK_STOP)
    assert all(s is State.QUICK_STOP_ACTIVE for s in rig.bridge.states)
    assert EventKind.QUICK_STOP in kinds(rig.bridge.drain_events())


def test_enable_refused_without_calibration_and_calibration_reloaded(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path)
    rig = sim_can_rig.Rig(config)
    try:
        rig.bridge.boot()
        rig.cycle(count=60)
        with pytest.raises(homing.CalibrationError, match='home service'):
            rig.bridge.enable()
        assert np.all(np.isnan(rig.bridge.read().lengths))
        lengths = rig.plant.cable_lengths.copy()
        rig.bridge.home(lengths)
        fb = rig.cycle(count=2)
        assert np.allclose(fb.lengths, rig.plant.cable_lengths, atol=3 * LENGTH_PER_COUNT)
        # A new bridge (restart of the PC side, drives still powered) reloads the file.
        again = drive_bridge.DriveBridge(config, np.full(8, sim_can_rig.WINCH_RADIUS),
                                         rig.bridge_buses)
        assert again.calibration == rig.bridge.calibration
    finally:
        rig.close()


def test_homing_refused_while_moving(tmp_path):
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path))
    try:
        rig.bridge.boot()
        rig.cycle(count=3)
        rig.plant.push(np.full(8, 2.0))     # someone pushes the platform
        rig.cycle(count=3)                  # the TPDO of the step after the push is read
        with pytest.raises(drive_bridge.BridgeError, match='at rest'):
            rig.bridge.home(rig.plant.cable_lengths)
        # The holding brakes stop the winches; then homing works.
        rig.cycle(count=60)
        assert rig.bridge.home(rig.plant.cable_lengths).timestamp
    finally:
        rig.close()


def test_bus_load_refusal_names_what_fits(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path)
    crowded = config.replace(drives=tuple(
        d.__class__(**{**d.__dict__, 'bus': 'can0'}) for d in config.drives))
    with pytest.raises(busload.BusLoadError, match='at most 2 drive') as info:
        drive_bridge.DriveBridge(crowded, np.full(8, 0.03), {})
    assert 'can0 (8 drives' in str(info.value)


def test_boot_fails_clearly_without_drives(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path, sdo_timeout=0.05)
    buses = drive_bridge.open_buses(config)
    try:
        bridge = drive_bridge.DriveBridge(config, np.full(8, 0.03), buses)
        with pytest.raises(drive_bridge.DriveBootError, match='node 1'):
            bridge.boot()
        with pytest.raises(drive_bridge.BridgeError, match='boot'):
            bridge.enable()
    finally:
        for bus in buses.values():
            bus.shutdown()


@pytest.mark.parametrize('options, wrong', [
    ({'product_code': 0x12345678}, 'product code 0x1018:2 0x12345678, expected 0x0CD9402A'),
    ({'vendor_id': 0x0000009A, 'revision': 0x00020000},
     'vendor id 0x1018:1 0x0000009A, expected 0x00000000, revision number 0x1018:3 '
     '0x00020000, expected 0x00010000'),
])
def test_a_node_of_another_identity_is_never_configured(tmp_path, options, wrong):
    """Issue 13: drive 6 (node 6 on can2) answers another identity: no bus starts."""
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path), drive_options={5: options})
    try:
        with pytest.raises(drive_bridge.DriveBootError) as error:
            rig.bridge.boot()
        assert str(error.value) == (
            'drive cable_23 (node 6 on can2) is not the configured drive (%s; EDS '
            'cdpr_sim_drive.eds): not configured, not started' % wrong)
        assert rig.bridge.mode is BridgeMode.UNCONFIGURED
        with pytest.raises(drive_bridge.BridgeError, match='boot'):
            rig.bridge.enable()
        rig.cycle(count=3)
        for sim in rig.sim.drives:
            assert sim.nmt_state is nmt.NmtState.PRE_OPERATIONAL and not sim.torque_enabled
            assert sim.values[(od.OD_MODES_OF_OPERATION, 0)] == 0     # never configured
            assert sim.rpdo_count == 0
    finally:
        rig.close()


def test_a_device_type_other_than_the_eds_is_refused(tmp_path):
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path))
    try:
        rig.sim.drives[0].values[(od.OD_DEVICE_TYPE, 0)] = 0x00000191     # a CiA 401 I/O
        with pytest.raises(drive_bridge.DriveBootError,
                           match=r'^drive cable_1 \(node 1 on can0\) is not the configured '
                                 r'drive \(device type 0x1000 0x00000191, expected '
                                 r'0x00020192; EDS'):
            rig.bridge.boot()
    finally:
        rig.close()


def test_boot_reads_the_eds_named_in_the_configuration(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path)
    broken = tmp_path / 'broken.eds'
    broken.write_text('[1000]\nObjectType=0x7\n', encoding='utf-8')
    drives = list(config.drives)
    drives[3] = dataclasses.replace(drives[3], eds=str(broken))
    rig = sim_can_rig.Rig(config.replace(drives=tuple(drives)))
    try:
        with pytest.raises(drive_bridge.DriveBootError,
                           match=r"drive cable_4 \(node 4\): EDS file '.*broken.eds' is not "
                                 r'valid'):
            rig.bridge.boot()
        assert rig.bridge.mode is BridgeMode.UNCONFIGURED
    finally:
        rig.close()


def test_interpolation_period_encoding():
    assert drive_bridge.interpolation_period(1e-3) == (1, -3)
    assert drive_bridge.interpolation_period(2.5e-4) == (25, -5)
    assert drive_bridge.interpolation_period(0.004) == (4, -3)
    with pytest.raises(ValueError, match='mantissa'):
        drive_bridge.interpolation_period(1.0 / 3.0)


def test_error_passive_warns_without_stopping(rig):
    for status in (0x10, 0x40):      # rx error passive, then back to error active
        rig.sim.buses['can2'].send(can.Message(
            arbitration_id=0x004, is_error_frame=True, is_extended_id=False,
            data=bytes([0, status, 0, 0, 0, 0, 0, 0])))
        rig.cycle(rig.hold_torque(), count=2)
    events = rig.bridge.drain_events()
    passive = [e for e in events if e.kind is EventKind.BUS_ERROR_PASSIVE]
    assert passive and passive[0].bus == 'can2' and passive[0].severity is Severity.WARN
    assert EventKind.BUS_RECOVERED in kinds(events)
    assert rig.bridge.mode is BridgeMode.ENABLED


def test_fault_reset_gives_up_after_retries(tmp_path):
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path, enable_timeout=0.02,
                                                     fault_reset_retries=2))
    try:
        rig.boot_home_enable()
        rig.sim.drives[6].stuck_fault = True
        rig.sim.inject_emcy(6, code=0x7305, register=0x01)
        rig.cycle(rig.hold_torque(), count=3)
        rig.bridge.fault_reset()
        for _ in range(200):
            rig.cycle(count=1)
            if rig.bridge.mode is not BridgeMode.RESETTING:
                break
        events = rig.bridge.drain_events()
        failed = [e for e in events if e.kind is EventKind.FAULT_RESET_FAILED]
        assert failed and failed[0].joint == 'cable_33' and '2 reset attempts' in \
            failed[0].message
        assert any('encoder' in e.message for e in events if e.kind is EventKind.EMCY)
        assert rig.bridge.mode is BridgeMode.FAULT
        # Once the cause is gone, a new reset succeeds.
        rig.sim.drives[6].stuck_fault = False
        recover(rig)
    finally:
        rig.close()


def test_enable_times_out_when_a_drive_does_not_follow(tmp_path):
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path, enable_timeout=0.02))
    try:
        rig.bridge.boot()
        rig.cycle(count=5)
        rig.bridge.home(rig.plant.cable_lengths)
        rig.sim.silence(0)      # drive 1 stops answering after homing
        rig.bridge.enable()
        for _ in range(100):
            rig.cycle(count=1)
            if rig.bridge.mode is not BridgeMode.ENABLING:
                break
        assert rig.bridge.mode is BridgeMode.DISABLED
        timed_out = [e for e in rig.bridge.drain_events() if e.kind is EventKind.DISABLED]
        assert timed_out and 'enable timed out' in timed_out[0].message
        assert "['cable_1']" in timed_out[0].message
        assert not rig.sim.drives[1].torque_enabled     # parked again (shutdown)
    finally:
        rig.close()


def test_random_frames_never_crash_the_bridge(rig):
    rng = np.random.default_rng(13)
    bus = rig.sim.buses['can0']
    for _ in range(300):
        cob = int(rng.choice([0x181, 0x281, 0x081, 0x701, 0x581, int(rng.integers(0, 0x800))]))
        data = bytes(rng.integers(0, 256, int(rng.integers(0, 9))).astype(np.uint8))
        bus.send(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
    rig.cycle(rig.hold_torque(), count=3)
    # Garbage statuswords, EMCYs and heartbeats may fault the bridge; it must stay
    # consistent: a known mode, every reachable drive either enabled or stopped.
    assert rig.bridge.mode in (BridgeMode.ENABLED, BridgeMode.FAULT)
    assert rig.bridge.counters['malformed'] > 0
    if rig.bridge.mode is BridgeMode.FAULT:
        assert_safe(rig)


def test_periodic_sync_runs_without_writes_and_stops_at_shutdown(tmp_path):
    config = sim_can_rig.virtual_config(tmp_path, sync_mode='periodic')
    rig = sim_can_rig.Rig(config)
    spy = can.Bus(interface='virtual', channel=config.channels['can0'],
                  receive_own_messages=False)
    try:
        rig.bridge.boot()
        start = rig.sim.cycles
        assert rig.sim.wait_cycles(start + 20, timeout=5.0)   # SYNC from send_periodic
        rig.bridge.shutdown()

        def syncs(window):
            count, deadline = 0, time.monotonic() + window
            while time.monotonic() < deadline:
                msg = spy.recv(0.01)
                count += msg is not None and msg.arbitration_id == 0x080
            return count

        syncs(0.05)                 # drain what was sent before the stop
        assert syncs(0.1) == 0
    finally:
        spy.shutdown()
        rig.close()


def test_fault_reset_without_heartbeat_fails_with_a_reason(tmp_path):
    rig = sim_can_rig.Rig(sim_can_rig.virtual_config(tmp_path, enable_timeout=0.02,
                                                     fault_reset_retries=2))
    try:
        rig.boot_home_enable()
        rig.sim.silence(4)
        for _ in range(400):
            rig.cycle(rig.hold_torque())
            if rig.bridge.mode is BridgeMode.FAULT:
                break
        assert EventKind.HEARTBEAT_LOST in kinds(rig.bridge.drain_events())
        rig.bridge.fault_reset()
        for _ in range(100):
            rig.cycle()
            if rig.bridge.mode is not BridgeMode.RESETTING:
                break
        failed = [e for e in rig.bridge.drain_events()
                  if e.kind is EventKind.FAULT_RESET_FAILED]
        assert failed and "no heartbeat from ['cable_13']" in failed[0].message
        assert rig.bridge.mode is BridgeMode.FAULT
    finally:
        rig.close()


def scripted_bridge(tmp_path, now, **changes):
    """Return (bridge, buses) on scripted buses, the wall clock read from ``now[0]``."""
    config = sim_can_rig.virtual_config(tmp_path, **changes)
    buses = {name: sim_can_rig.ScriptedBus() for name in config.bus_names}
    bridge = drive_bridge.DriveBridge(config, np.full(8, 0.03), buses,
                                      wall_clock=lambda: now[0])
    return bridge, buses


def tpdo1_frame(position, timestamp, cob=0x181, extended=False):
    """Return a TPDO1 of drive node 1 (OPERATION_ENABLED, ``position`` increments)."""
    data = cia402.statusword_for_state(State.OPERATION_ENABLED).to_bytes(2, 'little') + \
        int(position).to_bytes(4, 'little', signed=True)
    return can.Message(arbitration_id=cob, data=data, is_extended_id=extended,
                       timestamp=timestamp)


def test_a_future_stamp_costs_that_frame_only(tmp_path):
    """Issue 12: a TPDO stamped 2 s ahead made every later good frame 'out of order'."""
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    buses['can0'].incoming = [tpdo1_frame(100, 1000.0)]
    bridge.read()
    now[0] = 1000.001
    buses['can0'].incoming = [tpdo1_frame(666, 1002.001)]
    bridge.read()
    assert bridge.feedback.counts[0] == 100 and not bridge.feedback.fresh[0]
    assert bridge.counters['bad_stamp'] == 1
    assert EventKind.BAD_STAMP in kinds(bridge.drain_events())
    for step in range(1, 4):
        now[0] = 1000.001 + 1e-3 * step
        buses['can0'].incoming = [tpdo1_frame(100 + step, now[0])]
        bridge.read()
        assert bridge.feedback.counts[0] == 100 + step and bridge.feedback.fresh[0]
    assert bridge.counters['out_of_order'] == 0


@pytest.mark.parametrize('stamp', [float('nan'), float('inf'), -float('inf')])
def test_non_finite_stamps_are_refused_one_by_one(tmp_path, stamp):
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    buses['can0'].incoming = [tpdo1_frame(1, stamp), tpdo1_frame(2, 1000.0),
                              tpdo1_frame(3, stamp)]
    bridge.read()
    assert bridge.feedback.counts[0] == 2 and bridge.feedback.fresh[0]
    refused = ('bad_stamp', 'stale', 'out_of_order')
    assert sum(bridge.counters[name] for name in refused) == 2
    now[0] = 1000.001
    buses['can0'].incoming = [tpdo1_frame(4, now[0])]
    bridge.read()
    assert bridge.feedback.counts[0] == 4


def test_a_clock_step_back_resynchronises_the_order_check(tmp_path):
    """Wall clock and stamps step back 10 s: the frames after the step are decoded."""
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    buses['can0'].incoming = [tpdo1_frame(100, 1000.0)]
    bridge.read()
    now[0] = 990.001
    # A frame in flight (old time base) and one stamped after the step.
    buses['can0'].incoming = [tpdo1_frame(101, 1000.0005), tpdo1_frame(102, 990.0008)]
    bridge.read()
    assert bridge.feedback.counts[0] == 102 and bridge.feedback.fresh[0]
    assert bridge.counters['bad_stamp'] == 1 and bridge.counters['clock_steps'] == 1
    assert bridge.counters['out_of_order'] == 0
    assert EventKind.CLOCK_STEP in kinds(bridge.drain_events())
    now[0] = 990.002
    buses['can0'].incoming = [tpdo1_frame(103, 990.0018)]
    bridge.read()
    assert bridge.feedback.counts[0] == 103 and bridge.counters['clock_steps'] == 1


def test_a_clock_step_forward_costs_the_frames_in_flight(tmp_path):
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    buses['can0'].incoming = [tpdo1_frame(100, 1000.0)]
    bridge.read()
    now[0] = 1010.0
    buses['can0'].incoming = [tpdo1_frame(101, 1000.0005), tpdo1_frame(102, 1009.9999)]
    bridge.read()
    assert bridge.feedback.counts[0] == 102
    assert bridge.counters['stale'] == 1 and bridge.counters['out_of_order'] == 0


def test_a_wrong_wall_clock_stops_the_feedback(tmp_path):
    """A frozen wall clock refuses every later TPDO: no fresh feedback (controller times out)."""
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    for step in range(5):
        buses['can0'].incoming = [tpdo1_frame(step, 1000.0 + 0.02 * (step + 1))]
        bridge.read()
        assert not bridge.feedback.fresh[0]
    assert bridge.counters['bad_stamp'] == 5 and bridge.feedback.counts[0] == 0


def test_extended_frame_with_a_tpdo_id_is_not_decoded(tmp_path):
    """Issue 12: a 29-bit frame 0x181 was decoded as drive 1's TPDO1."""
    now = [1000.0]
    bridge, buses = scripted_bridge(tmp_path, now)
    bridge.drain_events()           # no calibration yet
    buses['can0'].incoming = [
        tpdo1_frame(7, 1000.0, extended=True),
        can.Message(arbitration_id=0x701, data=b'\x00', is_extended_id=True, timestamp=1000.0),
        can.Message(arbitration_id=0x081, data=bytes(8), is_extended_id=True,
                    timestamp=1000.0),
    ]
    bridge.read()
    assert bridge.feedback.counts[0] == 0 and not bridge.feedback.fresh[0]
    assert bridge.counters['extended'] == 3 and bridge.counters['unknown'] == 0
    assert not bridge.drain_events()
    buses['can0'].incoming = [tpdo1_frame(8, 1000.0)]
    bridge.read()
    assert bridge.feedback.counts[0] == 8
