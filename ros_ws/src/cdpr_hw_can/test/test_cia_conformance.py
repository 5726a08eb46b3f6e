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
CiA 301 / 402 conformance of the simulated drives, with the upstream ``canopen`` client.

No code of the bridge: ``canopen.Network`` on python-can virtual channels,
``BaseNode402`` with the object dictionary of the shipped EDS, its SDO client,
NMT master, PDO maps, EMCY consumer and SYNC producer drive the simulated
drives of :class:`cdpr_hw_can.sim_can_robot.SimCanRobot`.  Every frame on the
bus is recorded: the checks are on abort codes, states and frames.
"""

import struct
import threading
import time

import can
import canopen
from canopen.profiles.p402 import BaseNode402
from cdpr_hw_can import cia402
from cdpr_hw_can import eds
from cdpr_hw_can import objects as od
from cdpr_hw_can import sim_can_rig
from cdpr_hw_can import sim_can_robot
import pytest

State = cia402.State
SDO_TIMEOUT = 0.2
SETTLE = 0.05       # [s] for frames that must not come


class Recorder(can.Listener):
    """Every frame the master's bus receives: (arbitration id, data bytes)."""

    def __init__(self):
        """Start with no frame."""
        self.frames = []
        self._lock = threading.Lock()

    def on_message_received(self, msg):
        """Record one frame."""
        with self._lock:
            self.frames.append((msg.arbitration_id, bytes(msg.data)))

    def take(self, cob=None):
        """Return and forget the frames recorded so far (of COB-ID ``cob`` if given)."""
        with self._lock:
            frames, self.frames = self.frames, []
        return [f for f in frames if cob is None or f[0] == cob]


class Bench:
    """Simulated drives on 4 virtual buses, one canopen master per bus."""

    def __init__(self, tmp_path, **drive_options):
        self.config = sim_can_rig.virtual_config(tmp_path)
        self.sim = sim_can_robot.SimCanRobot(
            self.config, sim_can_rig.make_plant(),
            sim_can_robot.open_sim_buses(self.config))
        self.sim.start()
        self.networks, self.recorders, self.nodes = {}, {}, {}
        for bus_name in self.config.bus_names:
            network = canopen.Network()
            network.NOTIFIER_CYCLE = 0.01
            recorder = Recorder()
            network.listeners.append(recorder)
            network.connect(interface='virtual', channel=self.config.channels[bus_name],
                            receive_own_messages=False)
            self.networks[bus_name], self.recorders[bus_name] = network, recorder
        for k, drive in enumerate(self.config.drives):
            node = BaseNode402(drive.node_id,
                               canopen.objectdictionary.import_od(eds.SIM_DRIVE_EDS,
                                                                  drive.node_id))
            node.sdo.RESPONSE_TIMEOUT = SDO_TIMEOUT
            node.sdo.MAX_RETRIES = 1     # one request, then a client abort
            self.networks[drive.bus].add_node(node)
            self.nodes[k] = node

    def close(self):
        """Stop the masters and the simulator."""
        for network in self.networks.values():
            network.sync.stop()
            for node in network.values():
                node.pdo.stop()
            network.disconnect()
        self.sim.shutdown()


@pytest.fixture
def bench(tmp_path):
    """Bench with the master of can0 (nodes 1, 2) as ``bench.network``."""
    bench = Bench(tmp_path)
    bench.network = bench.networks['can0']
    bench.recorder = bench.recorders['can0']
    bench.node = bench.nodes[0]
    bench.drive = bench.sim.drives[0]
    try:
        yield bench
    finally:
        bench.close()


def abort_code(call):
    """Return the SDO abort code ``call()`` fails with."""
    with pytest.raises(canopen.SdoAbortedError) as error:
        call()
    return error.value.code


def abort_frame(node_id, index, subindex, code):
    """Return the frame of the server's SDO abort transfer (CiA 301 §7.2.4.3.17)."""
    return (od.COB_SDO_TX + node_id, struct.pack('<BHBI', 0x80, index, subindex, code))


def wait_for(predicate, timeout=1.0):
    """Poll ``predicate`` until true; return its last value."""
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.002)
    return predicate()


def emcy_seen(node, code, timeout=1.0):
    """Return the first EMCY of ``code`` in the consumer's log (waiting for it)."""
    wait_for(lambda: any(e.code == code for e in node.emcy.log), timeout)
    return next((e for e in node.emcy.log if e.code == code), None)


def u32(value):
    """Return the 4 little-endian bytes of an u32."""
    return struct.pack('<I', value)


# ------------------------------------------------------------------ NMT, heartbeat
def test_boot_up_heartbeat_and_nmt_states(bench):
    node, recorder = bench.node, bench.recorder
    node.nmt.state = 'RESET COMMUNICATION'
    node.nmt.wait_for_bootup(1.0)
    assert (0x701, b'\x00') in recorder.take(0x701)
    assert [f for f in recorder.take() if f[0] == 0x702] == []   # node 2 not reset
    node.sdo['Producer heartbeat time'].raw = 10
    assert node.nmt.wait_for_heartbeat(0.5) == 'PRE-OPERATIONAL'
    for command, state, byte in (('OPERATIONAL', 'OPERATIONAL', 0x05),
                                 ('STOPPED', 'STOPPED', 0x04),
                                 ('PRE-OPERATIONAL', 'PRE-OPERATIONAL', 0x7F)):
        node.nmt.state = command
        assert wait_for(lambda: node.nmt.wait_for_heartbeat(0.5) == state)
        assert recorder.take(0x701)[-1] == (0x701, bytes((byte,)))


def test_sdo_is_not_answered_in_stopped(bench):
    """In NMT STOPPED (CiA 301 §7.3.2.2.4.4) only NMT is answered; the heartbeat goes on."""
    node, recorder = bench.node, bench.recorder
    node.sdo['Producer heartbeat time'].raw = 10
    node.nmt.state = 'STOPPED'
    assert wait_for(lambda: node.nmt.wait_for_heartbeat(0.5) == 'STOPPED')
    recorder.take()
    with pytest.raises(canopen.SdoCommunicationError):
        node.sdo.upload(od.OD_DEVICE_TYPE, 0)
    with pytest.raises(canopen.SdoCommunicationError):
        node.sdo.download(od.OD_PRODUCER_HEARTBEAT_TIME, 0, struct.pack('<H', 50))
    assert recorder.take(0x581) == []
    assert bench.drive.values[(od.OD_PRODUCER_HEARTBEAT_TIME, 0)] == 10
    # SYNC and EMCY neither.
    bench.network.sync.transmit()
    bench.drive.inject_fault(0x2310, 0x03)
    time.sleep(SETTLE)
    assert recorder.take(0x81) == [] and recorder.take(0x181) == []
    node.nmt.state = 'PRE-OPERATIONAL'
    assert wait_for(lambda: node.nmt.wait_for_heartbeat(0.5) == 'PRE-OPERATIONAL')
    assert node.sdo['Device type'].raw == 0x00020192


def test_reset_communication_and_reset_node_restore_the_defaults(bench):
    """Defaults (CiA 301 §7.3.2.2.4.2): reset communication 0x1000..0x1FFF, reset node all."""
    node = bench.node
    node.sdo['Producer heartbeat time'].raw = 50
    node.tpdo[4].clear()
    node.tpdo[4].add_variable(od.OD_STATUSWORD)
    node.tpdo[4].cob_id = 0x481
    node.tpdo[4].trans_type = 1
    node.tpdo[4].save()
    node.sdo['Modes of operation'].raw = od.MODE_CYCLIC_SYNC_TORQUE
    node.sdo['Max torque'].raw = 1000
    assert node.sdo[0x1A03][0].raw == 1
    node.nmt.state = 'RESET COMMUNICATION'
    node.nmt.wait_for_bootup(1.0)
    assert node.sdo['Producer heartbeat time'].raw == 0
    assert node.sdo[0x1A03][0].raw == 0
    assert node.sdo[0x1A03][1].raw == 0
    assert node.sdo[0x1803][1].raw == 0x80000481
    assert node.sdo['Modes of operation'].raw == od.MODE_CYCLIC_SYNC_TORQUE   # application
    assert node.sdo['Max torque'].raw == 1000
    node.sdo['Producer heartbeat time'].raw = 50
    node.nmt.state = 'RESET'
    node.nmt.wait_for_bootup(1.0)
    assert node.sdo['Producer heartbeat time'].raw == 0
    assert node.sdo['Modes of operation'].raw == 0
    assert node.sdo['Max torque'].raw == 3000


# ------------------------------------------------------------------ SDO
def test_identity_device_type_and_supported_drive_modes(bench):
    node = bench.node
    info = node.object_dictionary.device_information
    assert node.sdo['Device type'].raw == 0x00020192            # CiA 402 servo drive
    assert node.sdo[0x1018][0].raw == 4
    assert node.sdo[0x1018]['Vendor-ID'].raw == info.vendor_number == sim_drive_vendor()
    assert node.sdo[0x1018]['Product code'].raw == info.product_number == 0x0CD9402A
    assert node.sdo[0x1018]['Revision number'].raw == info.revision_number == 0x00010000
    assert node.sdo[0x1018]['Serial number'].raw == 1
    assert node.sdo['Supported drive modes'].raw == 0x00000380   # CSP, CSV, CST
    node.op_mode = 'CYCLIC SYNCHRONOUS TORQUE'
    assert node.sdo['Modes of operation display'].raw == od.MODE_CYCLIC_SYNC_TORQUE
    assert node.op_mode == 'CYCLIC SYNCHRONOUS TORQUE'
    with pytest.raises(TypeError, match='not suppported'):
        node.op_mode = 'PROFILED TORQUE'
    assert abort_code(lambda: node.sdo.download(od.OD_MODES_OF_OPERATION, 0,
                                                b'\x04')) == 0x06090030
    assert node.op_mode == 'CYCLIC SYNCHRONOUS TORQUE'


def sim_drive_vendor():
    """Return the vendor id the simulated drive answers (EDS default)."""
    return eds.entries(eds.SIM_DRIVE_EDS, 1)[(od.OD_IDENTITY, 1)].default


@pytest.mark.parametrize('request_, code', [
    (('upload', 0x2000, 0), 0x06020000),                 # object does not exist
    (('upload', 0x1018, 5), 0x06090011),                 # sub-index does not exist
    (('upload', 0x6041, 1), 0x06090011),
    (('download', 0x1018, 7, u32(0)), 0x06090011),
    (('download', 0x6041, 0, b'\x00\x00'), 0x06010002),  # read-only
    (('download', 0x1018, 1, u32(0)), 0x06010002),
    (('download', 0x6040, 0, u32(0)), 0x06070010),       # length mismatch
    (('download', 0x6060, 0, b'\x01'), 0x06090030),      # unsupported mode
])
def test_sdo_abort_codes_and_frames(bench, request_, code):
    node, recorder = bench.node, bench.recorder
    method, index, subindex = request_[:3]
    recorder.take()
    assert abort_code(lambda: getattr(node.sdo, method)(*request_[1:])) == code
    assert recorder.take(0x581) == [abort_frame(1, index, subindex, code)]


def test_a_client_abort_is_not_answered(bench):
    recorder = bench.recorder
    recorder.take()
    bench.network.send_message(0x601, struct.pack('<BHBI', 0x80, 0x1000, 0, 0x05040000))
    time.sleep(SETTLE)
    assert recorder.take(0x581) == []
    assert bench.node.sdo['Device type'].raw == 0x00020192


# ------------------------------------------------------------------ EMCY, 0x1001
def test_error_register_follows_the_emcy_and_clears_on_fault_reset(bench):
    node = bench.node
    node.state = 'OPERATION ENABLED'
    node.emcy.reset()
    bench.sim.inject_emcy(0, code=0x2310, register=0x03)
    error = emcy_seen(node, 0x2310)
    assert (error.code, error.register, error.data) == (0x2310, 0x03, bytes(5))
    assert node.sdo['Error register'].raw == 0x03
    assert node.sdo['Error code'].raw == 0x2310
    assert node.state == 'FAULT' and node.is_faulted()
    assert [e.code for e in node.emcy.active] == [0x2310]
    node.controlword = 0x0000
    node.controlword = 0x0080                                # rising edge of bit 7
    reset = emcy_seen(node, 0x0000)
    assert (reset.code, reset.register) == (0x0000, 0x00)
    assert node.emcy.active == []
    assert node.sdo['Error register'].raw == 0
    assert node.sdo['Error code'].raw == 0
    assert node.state == 'SWITCH ON DISABLED'


def test_a_stuck_fault_is_not_reset(bench):
    node = bench.node
    bench.drive.stuck_fault = True
    bench.sim.inject_emcy(0, code=0x7305, register=0x01)
    assert emcy_seen(node, 0x7305).register == 0x01
    node.controlword = 0x0000
    node.controlword = 0x0080
    assert node.state == 'FAULT'
    assert node.sdo['Error register'].raw == 0x01


# ------------------------------------------------------------------ PDO mapping
def write_mapping(node, index, entries, count):
    """Write a mapping the CiA 301 way: sub 0 = 0, the entries, sub 0 = count."""
    node.sdo.download(index, 0, b'\x00')
    for sub, entry in enumerate(entries, start=1):
        node.sdo.download(index, sub, u32(entry))
    node.sdo.download(index, 0, bytes((count,)))


def test_pdo_mapping_validation(bench):
    """Mapping checks (CiA 301 §7.4.7.1, Table 22): 0x06040041, 0x06040042, 0x06040043."""
    node, recorder = bench.node, bench.recorder
    position, status = 0x60640020, 0x60410010
    # A TPDO of 3 x 32 = 96 bits: refused when sub-index 0 enables it.
    with pytest.raises(canopen.SdoAbortedError) as error:
        write_mapping(node, 0x1A03, [position, position, position], 3)
    assert error.value.code == 0x06040042
    assert recorder.take(0x581)[-1] == abort_frame(1, 0x1A03, 0, 0x06040042)
    assert node.sdo[0x1A03][0].raw == 0
    # canopen's PDO map says the same.
    node.tpdo[4].clear()
    for _ in range(3):
        node.tpdo[4].add_variable(od.OD_POSITION_ACTUAL_VALUE)
    node.tpdo[4].cob_id = 0x481
    assert abort_code(node.tpdo[4].save) == 0x06040042
    # More than 4 objects.
    assert abort_code(lambda: node.sdo.download(0x1A02, 0, b'\x05')) == 0x06040042
    # The read-only statusword in an RPDO, a wrong length, an unknown object.
    for entry in (status, 0x60400020, 0x20000010):
        assert abort_code(lambda: node.sdo.download(0x1600, 1, u32(entry))) == 0x06040041
        assert recorder.take(0x581)[-1] == abort_frame(1, 0x1600, 1, 0x06040041)
    # Sub-index 0 = 2 with entry 2 empty.
    with pytest.raises(canopen.SdoAbortedError) as error:
        write_mapping(node, 0x1A02, [status, 0], 2)
    assert error.value.code == 0x06040043
    assert node.sdo[0x1A02][0].raw == 0
    # Emptying an entry that sub-index 0 still counts.
    write_mapping(node, 0x1A02, [status, position], 2)
    assert abort_code(lambda: node.sdo.download(0x1A02, 2, u32(0))) == 0x06040043
    assert node.sdo[0x1A02][2].raw == position
    # 64 bits exactly is fine; a mapping is not changed in OPERATIONAL.
    write_mapping(node, 0x1A03, [position, position], 2)
    assert node.sdo[0x1A03][0].raw == 2
    node.nmt.state = 'OPERATIONAL'
    time.sleep(SETTLE)
    assert abort_code(lambda: node.sdo.download(0x1A03, 0, b'\x00')) == 0x08000022


# ------------------------------------------------------------------ state machine by SDO
def test_power_state_machine_by_sdo_with_quick_stop_and_fault_reset(bench):
    node, drive = bench.node, bench.drive
    assert node.state == 'SWITCH ON DISABLED'
    for state, sim_state in (('READY TO SWITCH ON', State.READY_TO_SWITCH_ON),
                             ('SWITCHED ON', State.SWITCHED_ON),
                             ('OPERATION ENABLED', State.OPERATION_ENABLED),
                             ('QUICK STOP ACTIVE', State.QUICK_STOP_ACTIVE),
                             ('SWITCH ON DISABLED', State.SWITCH_ON_DISABLED),
                             ('OPERATION ENABLED', State.OPERATION_ENABLED),
                             ('SWITCHED ON', State.SWITCHED_ON)):
        node.state = state
        assert node.state == state and drive.state is sim_state
        assert node.sdo['Statusword'].raw == cia402.statusword_for_state(sim_state)
    bench.sim.inject_emcy(0, code=0x3210, register=0x05)
    assert node.state == 'FAULT'
    node.reset_from_fault()
    assert node.state == 'OPERATION ENABLED'


# ------------------------------------------------------------------ PDOs, CST torque
def configure_pdos(node):
    """
    Map the PDOs with canopen's maps and save them by SDO.

    RPDO1 controlword + target torque; TPDO1 statusword + position, TPDO2
    velocity, TPDO3 torque actual; all synchronous (transmission type 1).
    """
    node.tpdo.read()
    node.rpdo.read()
    layout = ((node.rpdo[1], (od.OD_CONTROLWORD, od.OD_TARGET_TORQUE)),
              (node.tpdo[1], (od.OD_STATUSWORD, od.OD_POSITION_ACTUAL_VALUE)),
              (node.tpdo[2], (od.OD_VELOCITY_ACTUAL_VALUE,)),
              (node.tpdo[3], (od.OD_TORQUE_ACTUAL_VALUE,)))
    for pdo_map, indices in layout:
        pdo_map.clear()
        for index in indices:
            pdo_map.add_variable(index)
        pdo_map.trans_type = 1
        pdo_map.enabled = True
    node.pdo.save()


def test_pdo_mapping_read_back(bench):
    configure_pdos(bench.node)
    fresh = BaseNode402(1, canopen.objectdictionary.import_od(eds.SIM_DRIVE_EDS, 1))
    bench.network.add_node(fresh)
    fresh.pdo.read()
    assert [v.index for v in fresh.rpdo[1]] == [0x6040, 0x6071]
    assert [v.index for v in fresh.tpdo[1]] == [0x6041, 0x6064]
    assert [v.index for v in fresh.tpdo[2]] == [0x606C]
    assert [v.index for v in fresh.tpdo[3]] == [0x6077]
    assert not fresh.tpdo[4].enabled and not fresh.rpdo[2].enabled
    assert (fresh.rpdo[1].cob_id, fresh.tpdo[1].cob_id, fresh.tpdo[3].cob_id) == (
        0x201, 0x181, 0x381)
    assert all(m.trans_type == 1 for m in (fresh.rpdo[1], fresh.tpdo[1], fresh.tpdo[2]))
    assert fresh.sdo[0x1A00][1].raw == 0x60410010 and fresh.sdo[0x1A00][2].raw == 0x60640020


def start_pdo_operation(bench, period=0.004):
    """Map the PDOs, start the node, SYNC and RPDO1 every ``period``; return the node."""
    node = bench.node
    configure_pdos(node)
    node.setup_402_state_machine(read_pdos=False)
    node.op_mode = 'CYCLIC SYNCHRONOUS TORQUE'
    node.rpdo[1]['Controlword'].raw = 0x0006
    node.rpdo[1]['Target torque'].raw = 0
    node.nmt.state = 'OPERATIONAL'
    bench.network.sync.start(period)
    node.rpdo[1].start(period)
    assert node.tpdo[1].wait_for_reception(1.0)
    return node


def torque_actual(node, target, timeout=1.0):
    """Command ``target`` per mille by RPDO1; return 0x6077 decoded from TPDO3."""
    node.rpdo[1]['Target torque'].raw = target
    deadline = time.monotonic() + timeout
    value = None
    while time.monotonic() < deadline:
        node.tpdo[3].wait_for_reception(0.1)
        value = node.tpdo[3]['Torque actual value'].raw
        if value == min(max(target, -node.max_torque), node.max_torque):
            break
    return value


def test_sync_driven_tpdos_and_cst_torque_both_ways_with_the_limit(bench):
    node = start_pdo_operation(bench)
    drive = bench.drive
    # TPDOs come on SYNC only, decoded by canopen's maps.
    bench.network.sync.stop()
    time.sleep(SETTLE)
    bench.recorder.take()
    time.sleep(SETTLE)
    assert bench.recorder.take(0x181) == []
    bench.network.sync.start(0.004)
    assert node.tpdo[1].wait_for_reception(1.0)
    frames = bench.recorder.take(0x181)
    assert frames and all(len(data) == 6 for _, data in frames)
    assert node.tpdo[1]['Statusword'].raw == cia402.statusword_for_state(
        State.READY_TO_SWITCH_ON) == node.statusword     # controlword 0x0006 by RPDO1
    assert node.tpdo[1]['Position actual value'].raw == drive.position_counts()
    # The power state machine by PDO.
    node.state = 'OPERATION ENABLED'
    assert drive.state is State.OPERATION_ENABLED and drive.torque_enabled
    node.max_torque = 3000
    for target in (500, -700):
        assert torque_actual(node, target) == target
    node.sdo['Max torque'].raw = 400            # allowed in OPERATIONAL
    node.max_torque = 400
    assert torque_actual(node, 900) == 400
    assert torque_actual(node, -900) == -400
    assert drive.winch_torque == pytest.approx(-0.4 * 1.27)
    # Quick stop by PDO: no torque.
    node.state = 'QUICK STOP ACTIVE'
    assert drive.state is State.QUICK_STOP_ACTIVE and drive.winch_torque == 0.0
    node.max_torque = 0
    assert torque_actual(node, -900) == 0
    # A fault: EMCY, FAULT in TPDO1, reset by PDO.
    node.state = 'OPERATION ENABLED'
    node.emcy.reset()
    bench.sim.inject_emcy(0, code=0x4310, register=0x09)
    assert emcy_seen(node, 0x4310).register == 0x09
    assert wait_for(lambda: node.state == 'FAULT')
    node.reset_from_fault()
    assert node.state == 'OPERATION ENABLED'
    # A lost RPDO stream: EMCY 0x8250 (RPDO timeout) and FAULT.
    node.rpdo[1].stop()
    assert emcy_seen(node, 0x8250, 2.0).register == 0x11
    assert wait_for(lambda: node.state == 'FAULT')


# ------------------------------------------------------------------ all 8 nodes
def test_normal_torque_operation_on_all_eight_nodes(tmp_path):
    """One canopen master per bus: NMT, heartbeat, CST mode, enable, torque on nodes 1..8."""
    bench = Bench(tmp_path)
    try:
        for network in bench.networks.values():
            network.nmt.send_command(od.NMT_RESET_COMMUNICATION)    # broadcast
        for k, node in bench.nodes.items():
            recorder = bench.recorders[bench.config.drives[k].bus]
            assert wait_for(lambda: (0x700 + node.id, b'\x00') in recorder.frames)
            node.sdo['Producer heartbeat time'].raw = 10
            node.op_mode = 'CYCLIC SYNCHRONOUS TORQUE'
            node.nmt.state = 'OPERATIONAL'
            assert wait_for(lambda: node.nmt.wait_for_heartbeat(0.5) == 'OPERATIONAL')
            node.state = 'OPERATION ENABLED'
            node.sdo['Target torque'].raw = 100 * (k + 1)
        for network in bench.networks.values():
            network.sync.transmit()
        for k, (node, drive) in enumerate(zip(bench.nodes.values(), bench.sim.drives)):
            assert drive.torque_enabled
            assert node.sdo['Torque actual value'].raw == 100 * (k + 1)
            assert node.sdo[0x1018]['Serial number'].raw == node.id
            assert drive.winch_torque == pytest.approx(
                drive.sign * 0.1 * (k + 1) * 1.27)
    finally:
        bench.close()


def test_garbage_frames_are_survived(bench):
    node = bench.node
    for cob, data in ((0x601, b''), (0x601, b'\xff' * 3), (0x000, b'\x01'),
                      (0x000, b'\x99\x01'), (0x201, b'\x01'), (0x080, b'\x00' * 8),
                      (0x601, b'\xe0' + bytes(7))):
        bench.network.send_message(cob, data)
    time.sleep(SETTLE)
    assert bench.sim.drive_errors == 0
    assert node.sdo['Device type'].raw == 0x00020192
