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
Benchmark of the CAN drive bridge: CPU per 1 kHz cycle, frame paths, latency.

Rows (median and p99 of one run):

- bridge cycle, 8 drives: DriveBridge.read() decoding 8 TPDO1 + 8 TPDO2 from
  in-memory buses + write() encoding 8 RPDO1 + 4 SYNC (state handling, clamp,
  unit conversion); budget 150 us;
- RPDO1 encode, hand-packed: struct.pack_into into a preallocated can.Message;
- RPDO1 encode, canopen: ``node.rpdo[1]['Target torque'].raw = ...`` + transmit();
- TPDO1 decode, hand-packed: struct.unpack_from;
- TPDO1 decode, canopen: Network.notify -> PdoMap.on_message (variables updated);
- latency on ``virtual``: one bare frame to a notifier thread (baseline), the
  write() call itself (python-can's VirtualBus deep-copies every frame and
  wakes the receiving threads: the transport, not the bridge, costs here),
  bridge write() -> RPDO of the last drive handled by the
  simulated drive (notifier thread), and the full round trip write() -> TPDOs
  back in the bridge's read();
- simulated CAN cycle on ``virtual`` and on ``cdpr_loopback``: what the loop thread
  does with ``simulate_drives`` (bridge read + write, then the 8 simulated drives
  polled: RPDOs and SYNCs handled, 16 TPDOs back, the simulated robot stepped), in
  interleaved rounds; the in-process interface of :mod:`cdpr_hw_can.loopback_bus`
  against python-can's ``virtual``.

Usage: ``python benchmarks/bench_can.py [--cycles N]``.
"""

import argparse
import sys
import tempfile
import time

import can
import canopen
from cdpr_hw_can import drive_bridge
from cdpr_hw_can import homing
from cdpr_hw_can import pdo
from cdpr_hw_can import sim_can_rig
import numpy as np
from timing import median_p99_us

BUDGET_US = 150.0


class _MemoryBus:
    """Bus stand-in: replays one cycle of TPDO frames per read, discards sends."""

    def __init__(self, frames):
        self.frames = frames
        self._next = 0

    def rewind(self):
        self._next = 0

    def recv(self, timeout=None):
        if self._next >= len(self.frames):
            return None
        msg = self.frames[self._next]
        self._next += 1
        return msg

    def send(self, msg, timeout=None):
        pass


def bench_bridge_cycle(cycles):
    """Time read() + write() of the bridge for 8 drives on memory buses."""
    config = sim_can_rig.virtual_config(tempfile.mkdtemp())
    now = 1000.0
    frames = {name: [] for name in config.bus_names}
    for k, drive in enumerate(config.drives):
        frames[drive.bus].append(can.Message(
            arbitration_id=0x180 + drive.node_id, is_extended_id=False, timestamp=now,
            data=pdo.encode_tpdo1(0x0237, 1000 * k)))
        frames[drive.bus].append(can.Message(
            arbitration_id=0x280 + drive.node_id, is_extended_id=False, timestamp=now,
            data=pdo.encode_tpdo2(0)))
    buses = {name: _MemoryBus(f) for name, f in frames.items()}
    clock = [0.0]
    bridge = drive_bridge.DriveBridge(config, np.full(8, 0.03), buses,
                                      clock=lambda: clock[0], wall_clock=lambda: now)
    bridge.mode = drive_bridge.BridgeMode.DISABLED
    bridge.supervision.heartbeat_time = [0.0] * 8
    bridge.read()
    bridge.home(np.full(8, 1.0), save=False)
    bridge.mode = drive_bridge.BridgeMode.ENABLED   # as after enable(): all drives report it
    rng = np.random.default_rng(0)
    torques = rng.uniform(-1.0, 1.0, (cycles, 8))
    times = np.empty(cycles, dtype=np.int64)
    perf = time.perf_counter_ns
    for i in range(cycles):
        for bus in buses.values():
            bus.rewind()
        clock[0] += 1e-3
        for k in range(8):
            bridge.supervision.heartbeat_time[k] = clock[0]
        t0 = perf()
        bridge.read()
        bridge.write(torques[i])
        times[i] = perf() - t0
    if bridge.mode is not drive_bridge.BridgeMode.ENABLED:
        raise RuntimeError('bridge left ENABLED during the benchmark: %s'
                           % bridge.drain_events())
    return times


def bench_encode_decode(cycles):
    """Time hand-packed vs canopen PDO encode and decode (per frame)."""
    perf = time.perf_counter_ns
    msg = can.Message(arbitration_id=0x201, data=bytearray(4), is_extended_id=False)
    pack = pdo.RPDO1_STRUCT.pack_into
    hand_enc = np.empty(cycles, dtype=np.int64)
    for i in range(cycles):
        t0 = perf()
        pack(msg.data, 0, 0x000F, i & 0x3FF)
        hand_enc[i] = perf() - t0
    data = pdo.encode_tpdo1(0x0237, 123456)
    unpack = pdo.TPDO1_STRUCT.unpack_from
    hand_dec = np.empty(cycles, dtype=np.int64)
    for i in range(cycles):
        t0 = perf()
        unpack(data)
        hand_dec[i] = perf() - t0

    od = canopen.ObjectDictionary()
    for index, name, kind in ((0x6040, 'Controlword', canopen.objectdictionary.UNSIGNED16),
                              (0x6071, 'Target torque', canopen.objectdictionary.INTEGER16),
                              (0x6041, 'Statusword', canopen.objectdictionary.UNSIGNED16),
                              (0x6064, 'Position actual value',
                               canopen.objectdictionary.INTEGER32)):
        var = canopen.objectdictionary.ODVariable(name, index, 0)
        var.data_type = kind
        od.add_object(var)
    u8, u32 = canopen.objectdictionary.UNSIGNED8, canopen.objectdictionary.UNSIGNED32
    for comm, mapping in ((0x1400, 0x1600), (0x1800, 0x1A00)):
        record = canopen.objectdictionary.ODRecord('PDO communication', comm)
        for sub, name, kind in ((1, 'COB-ID', u32), (2, 'Transmission type', u8)):
            var = canopen.objectdictionary.ODVariable(name, comm, sub)
            var.data_type = kind
            record.add_member(var)
        od.add_object(record)
        record = canopen.objectdictionary.ODRecord('PDO mapping', mapping)
        for sub in range(9):
            var = canopen.objectdictionary.ODVariable('Entry %d' % sub, mapping, sub)
            var.data_type = u8 if sub == 0 else u32
            record.add_member(var)
        od.add_object(record)
    network = canopen.Network(_MemoryBus([]))
    node = canopen.RemoteNode(1, od)
    network.add_node(node)
    rpdo = node.rpdo[1]
    rpdo.clear()
    rpdo.add_variable(0x6040)
    rpdo.add_variable(0x6071)
    rpdo.cob_id = 0x201
    rpdo.enabled = True
    tpdo = node.tpdo[1]
    tpdo.clear()
    tpdo.add_variable(0x6041)
    tpdo.add_variable(0x6064)
    tpdo.cob_id = 0x181
    tpdo.enabled = True
    network.subscribe(0x181, tpdo.on_message)
    co_enc = np.empty(cycles, dtype=np.int64)
    for i in range(cycles):
        t0 = perf()
        rpdo['Controlword'].raw = 0x000F
        rpdo['Target torque'].raw = i & 0x3FF
        rpdo.transmit()
        co_enc[i] = perf() - t0
    if bytes(rpdo.data) != pdo.encode_rpdo1(0x000F, (cycles - 1) & 0x3FF):
        raise RuntimeError('canopen RPDO bytes differ from the hand-packed layout')
    co_dec = np.empty(cycles, dtype=np.int64)
    for i in range(cycles):
        t0 = perf()
        network.notify(0x181, data, 0.0)
        co_dec[i] = perf() - t0
    if tpdo['Position actual value'].raw != 123456:
        raise RuntimeError('canopen TPDO decode failed')
    return hand_enc, co_enc, hand_dec, co_dec


def bench_virtual_latency(cycles):
    """Time write() -> RPDO at the simulated drive, and write() -> TPDOs back."""
    config = sim_can_rig.virtual_config(tempfile.mkdtemp())
    rig = sim_can_rig.Rig(config)
    perf = time.perf_counter
    for sim in rig.sim.drives:
        sim.rpdo_count = 0
    rig.sim._clock = perf
    try:
        rig.boot_home_enable()
        to_drive = np.empty(cycles)
        round_trip = np.empty(cycles)
        write_call = np.empty(cycles)
        last = rig.sim.drives[-1]
        torque = rig.hold_torque()
        for i in range(cycles):
            rig.bridge.read()
            count = last.rpdo_count
            target = rig.sim.cycles + 1
            t0 = perf()
            rig.bridge.write(torque)
            write_call[i] = perf() - t0
            deadline = t0 + 1.0
            while last.rpdo_count == count and perf() < deadline:
                time.sleep(2e-5)   # let the notifier thread have the GIL
            to_drive[i] = last.last_rpdo_time - t0
            fresh = 0
            while fresh < 8 and perf() < deadline:
                time.sleep(2e-5)
                fresh = int(np.count_nonzero(rig.bridge.read().fresh)) + fresh
            round_trip[i] = perf() - t0
            rig.sim.wait_cycles(target, 1.0)
    finally:
        rig.close()
    return write_call * 1e9, to_drive * 1e9, round_trip * 1e9


def bench_virtual_hop(cycles):
    """Time one frame from a virtual bus to a notifier thread on another (baseline)."""
    import threading
    channel = 'bench-hop-%d' % time.monotonic_ns()
    sender = can.Bus(interface='virtual', channel=channel, receive_own_messages=False)
    receiver = can.Bus(interface='virtual', channel=channel, receive_own_messages=False)
    got = threading.Event()
    stamp = [0.0]

    class _Listener(can.Listener):

        def on_message_received(self, msg):
            stamp[0] = time.perf_counter()
            got.set()

    notifier = can.Notifier(receiver, [_Listener()], timeout=0.01)
    msg = can.Message(arbitration_id=0x201, data=bytes(4), is_extended_id=False)
    out = np.empty(cycles)
    try:
        for i in range(cycles):
            got.clear()
            t0 = time.perf_counter()
            sender.send(msg)
            got.wait(1.0)
            out[i] = stamp[0] - t0
    finally:
        notifier.stop()
        sender.shutdown()
        receiver.shutdown()
    return out * 1e9


def bench_simulated_cycle(cycles, interface):
    """
    Time one cycle of the simulated CAN path on ``interface``, in one thread, lock-step.

    What the control loop thread does with ``simulate_drives``: bridge read() + write()
    (8 RPDO1 + 4 SYNC) + the simulated drives' poll (the RPDOs and SYNCs handled by 8
    CiA 402 drives, 16 TPDOs back, the simulated robot stepped once: the plant of
    ``simulate_drives``, compiled). Interleaved over the interfaces by the caller, so
    that both see the same machine load.
    """
    from cdpr_hardware_interface.hardware_interface import DriveMode
    from cdpr_hw_can.sim_can_robot import simulated_robot_plant
    from cdpr_kinematics.params import load_robot_params
    params = load_robot_params()
    config = sim_can_rig.virtual_config(tempfile.mkdtemp(), interface=interface)
    plant = simulated_robot_plant(params, initial_pose=np.array(config.home_pose))
    rig = sim_can_rig.Rig(config, plant)
    out = np.empty(cycles)
    # Eq. (60) at rest: the torques that balance the cable tensions.
    torque = -np.asarray(params.r_w) * np.asarray(plant.actuated_tensions)
    try:
        rig.bridge.boot()
        rig.cycle(count=60)            # parked: the brakes hold
        rig.bridge.home(homing.home_cable_lengths(config.home_pose, params))
        rig.bridge.enable()
        rig.cycle(torque, count=6)
        rig.sim.stop()                 # from here the cycle polls the drives itself
        for i in range(cycles):
            t0 = time.perf_counter_ns()
            rig.bridge.read()
            rig.bridge.write(torque, DriveMode.TORQUE)
            rig.sim.poll()
            out[i] = time.perf_counter_ns() - t0
        if rig.bridge.mode is not drive_bridge.BridgeMode.ENABLED:
            raise RuntimeError('simulated drives left ENABLED on %s: %s'
                               % (interface, rig.bridge.mode))
    finally:
        rig.close()
    return out


def main(argv=None):
    """Run the benchmark, print the table, return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--cycles', type=int, default=5000)
    args = parser.parse_args(argv)
    rows = []
    rows.append(('bridge cycle, 8 drives (read + write)',) + median_p99_us(
        bench_bridge_cycle(args.cycles)))
    hand_enc, co_enc, hand_dec, co_dec = bench_encode_decode(args.cycles)
    rows.append(('RPDO1 encode, hand-packed struct',) + median_p99_us(hand_enc))
    rows.append(('RPDO1 encode + transmit, canopen PdoMap',) + median_p99_us(co_enc))
    rows.append(('TPDO1 decode, hand-packed struct',) + median_p99_us(hand_dec))
    rows.append(('TPDO1 decode, canopen Network.notify',) + median_p99_us(co_dec))
    rows.append(('virtual: one frame to a notifier thread',) + median_p99_us(
        bench_virtual_hop(min(args.cycles, 1000))))
    write_call, to_drive, round_trip = bench_virtual_latency(min(args.cycles, 1000))
    rows.append(('virtual: write() call (8 RPDO + 4 SYNC sends)',) + median_p99_us(write_call))
    rows.append(('virtual: write() -> RPDO at drive 8',) + median_p99_us(to_drive))
    rows.append(('virtual: write() -> 8 TPDO1 back in read()',) + median_p99_us(round_trip))
    simulated = {'virtual': [], 'cdpr_loopback': []}
    for _ in range(5):                                    # interleaved rounds
        for interface, samples in simulated.items():
            samples.append(bench_simulated_cycle(max(args.cycles // 10, 100), interface))
    for interface, samples in simulated.items():
        rows.append(('simulated CAN cycle on %s' % interface,) + median_p99_us(
            np.concatenate(samples)))
    print('%-46s %10s %10s %12s' % ('quantity', 'median us', 'p99 us', 'med/150us'))
    for label, med, p99 in rows:
        print('%-46s %10.2f %10.2f %12.3f' % (label, med, p99, med / BUDGET_US))
    print('canopen / hand-packed, medians: encode %.1fx, decode %.1fx'
          % (rows[2][1] / rows[1][1], rows[4][1] / rows[3][1]))
    print('simulated CAN cycle (bridge + 8 simulated drives, one thread), medians: '
          'virtual / cdpr_loopback %.1fx' % (rows[-2][1] / rows[-1][1]))
    print('budget: %.0f us bridge CPU per 1 kHz cycle for 8 drives; %d cycles timed'
          % (BUDGET_US, args.cycles))
    return 0


if __name__ == '__main__':
    sys.exit(main())
