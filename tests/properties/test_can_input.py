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
Properties of the CAN receive paths: the drive bridge and the simulated drives.

Random frames (11 and 29-bit ids, 0..8 data bytes, remote and error flags,
timestamps with backward and forward jumps, NaN and infinities) go into the
bridge's receive dispatch (:meth:`DriveBridge.read` on scripted buses) and into
the simulated CiA 402 drives (:meth:`SimCanRobot.handle`).  Properties: no
exception escapes, nothing non-finite comes out, a valid frame after garbage is
still decoded, an extended frame never changes any state, and a bad timestamp
never makes a later good frame be dropped.
"""

import functools
import math
import tempfile

import can
from cdpr_hw_can import cia402
from cdpr_hw_can import drive_bridge
from cdpr_hw_can import nmt
from cdpr_hw_can import objects as od
from cdpr_hw_can import pdo
from cdpr_hw_can import sim_can_rig
from cdpr_hw_can import sim_can_robot
from hypothesis import given
from hypothesis import strategies as st
import numpy as np
from strategies import non_finite

WALL = 1000.0              # [s] start of the bridge's wall clock in every example
PERIOD = 1e-3              # [s] of the shipped configuration
STATUS_ENABLED = cia402.statusword_for_state(cia402.State.OPERATION_ENABLED)


@functools.lru_cache(maxsize=None)
def config():
    """Return the shipped CAN configuration on virtual channels (loaded once)."""
    return sim_can_rig.virtual_config(tempfile.mkdtemp(prefix='cdpr-props-'))


# ----------------------------------------------------------------- strategies
def drive_ids():
    """Return the COB-IDs a drive of the shipped configuration uses or listens to."""
    ids = {od.COB_NMT, od.COB_SYNC}
    for drive in config().drives:
        for base in (od.COB_EMCY, od.COB_HEARTBEAT, od.COB_SDO_RX, od.COB_SDO_TX,
                     *od.COB_TPDO, *od.COB_RPDO):
            ids.add(base + drive.node_id)
    return sorted(ids)


def stamps(wall=WALL):
    """Timestamps: plausible, jumped back or forward, 0 (unstamped), NaN and +-inf."""
    return st.one_of(
        st.floats(wall - 0.5, wall + 0.5),
        st.floats(-1e6, 1e6).map(lambda jump: wall + jump),
        st.just(0.0), non_finite, st.floats(allow_nan=True, allow_infinity=True))


@st.composite
def frames(draw, wall=WALL, ids=None, extended=None):
    """Any CAN frame: 11 or 29-bit id (often a drive's), 0..8 bytes, remote / error flags."""
    is_extended = draw(st.booleans()) if extended is None else extended
    if ids is None:
        ids = drive_ids()
    known = st.sampled_from(ids)
    arbitration_id = draw(st.one_of(known, st.integers(0, 0x1FFFFFFF if is_extended
                                                       else 0x7FF)))
    data = draw(st.binary(min_size=0, max_size=8))
    flag = draw(st.sampled_from(('data', 'data', 'data', 'remote', 'error')))
    return can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=is_extended,
                       is_remote_frame=flag == 'remote', is_error_frame=flag == 'error',
                       dlc=len(data), timestamp=draw(stamps(wall)), check=False)


def tpdo1(node_id, position, timestamp):
    """Return a well-formed TPDO1 (statusword OPERATION_ENABLED, ``position``)."""
    return can.Message(arbitration_id=od.COB_TPDO1 + node_id, is_extended_id=False,
                       data=pdo.encode_tpdo1(STATUS_ENABLED, position), timestamp=timestamp)


def tpdo2(node_id, velocity, timestamp):
    """Return a well-formed TPDO2 (``velocity`` increments/s)."""
    return can.Message(arbitration_id=od.COB_TPDO2 + node_id, is_extended_id=False,
                       data=pdo.encode_tpdo2(velocity), timestamp=timestamp)


# ------------------------------------------------------------------- bridge
def homed_bridge(now, enabled=False):
    """Return (bridge, buses): homed on scripted buses, wall clock ``now[0]``."""
    cfg = config()
    buses = {name: sim_can_rig.ScriptedBus() for name in cfg.bus_names}
    # One clock for both (a test's clock steps move both): heartbeats stay recent.
    bridge = drive_bridge.DriveBridge(cfg, np.full(8, 0.03), buses, clock=lambda: now[0],
                                      wall_clock=lambda: now[0],
                                      calibration_file='/nonexistent/calibration.json')
    for k, drive in enumerate(cfg.drives):
        buses[drive.bus].incoming.append(tpdo1(drive.node_id, 1000 * k, now[0]))
    bridge.read()
    bridge.home(np.full(8, 1.0), save=False)
    if enabled:
        bridge.supervision.heartbeat_time = [now[0]] * 8     # as after boot() and enable()
        bridge.mode = drive_bridge.BridgeMode.ENABLED
    bridge.drain_events()
    return bridge, buses


def spread(buses, messages):
    """Queue every message on every bus (a frame may concern any of them)."""
    for bus in buses.values():
        bus.incoming.extend(messages)


def assert_good_frames_decoded(bridge, buses, now, base):
    """Queue one good TPDO1 + TPDO2 per drive stamped now; check they are decoded."""
    cfg = config()
    for k, drive in enumerate(cfg.drives):
        buses[drive.bus].incoming += [tpdo1(drive.node_id, base + k, now[0]),
                                      tpdo2(drive.node_id, -base - k, now[0])]
    fb = bridge.read()
    assert fb.counts.tolist() == [base + k for k in range(8)]
    assert fb.fresh.all()
    assert bridge._vel_counts.tolist() == [-base - k for k in range(8)]
    assert_feedback_defined(fb)


def assert_feedback_defined(fb):
    """Finite feedback; cable lengths NaN exactly when uncalibrated (a drive rebooted)."""
    assert np.isfinite(fb.velocities).all() and np.isfinite(fb.angles).all()
    if fb.calibrated:
        assert np.isfinite(fb.lengths).all()
    else:
        assert np.isnan(fb.lengths).all()


@given(garbage=st.lists(st.lists(frames(), max_size=12), min_size=1, max_size=4),
       enabled=st.booleans(), base=st.integers(-2 ** 31 + 16, 2 ** 31 - 16))
def test_bridge_survives_garbage_and_decodes_the_next_good_frames(garbage, enabled, base):
    now = [WALL]
    bridge, buses = homed_bridge(now, enabled)
    for messages in garbage:
        now[0] += PERIOD
        spread(buses, messages)
        fb = bridge.read()           # no exception escapes
        assert_feedback_defined(fb)
        bridge.drain_events()
    now[0] += PERIOD
    assert_good_frames_decoded(bridge, buses, now, base)


@given(batches=st.lists(st.tuples(
    st.one_of(st.just(PERIOD), st.floats(-1e5, 1e5)),          # clock: tick or step
    st.lists(st.one_of(non_finite, st.floats(allow_nan=True, allow_infinity=True),
                       st.floats(-1e6, 1e6).map(lambda jump: ('jump', jump))),
             max_size=4)),
    min_size=1, max_size=6))
def test_bad_stamps_and_clock_steps_never_drop_the_next_good_frame(batches):
    """Whatever the stamps before and the clock does, a frame stamped now is decoded."""
    now = [WALL]
    bridge, buses = homed_bridge(now)
    for count, (tick, bad) in enumerate(batches):
        now[0] += tick
        wall = now[0]
        for k, drive in enumerate(config().drives):
            messages = []
            for stamp in bad:
                stamp = wall + stamp[1] if isinstance(stamp, tuple) else stamp
                messages.append(tpdo1(drive.node_id, -7, stamp))
            messages.append(tpdo1(drive.node_id, count * 10 + k, wall))
            buses[drive.bus].incoming += messages
        fb = bridge.read()
        assert fb.counts.tolist() == [count * 10 + k for k in range(8)], bridge.counters
        assert fb.fresh.all()


def snapshot(bridge):
    """Return everything a frame could change in the bridge (but its counters)."""
    counters = {key: value for key, value in bridge.counters.items()
                if key not in ('extended', 'cycles', 'missed_tpdo')}
    tpdo, supervision = bridge.tpdo, bridge.supervision
    return (tpdo.statuswords[:], tpdo.positions[:], tpdo.velocities[:], bridge.states,
            supervision.nmt_state[:], supervision.heartbeat_time[:],
            supervision.heartbeat_lost[:], bridge.mode, dict(tpdo.last_stamp),
            sorted(supervision.bus_off), counters,
            bridge.feedback.lengths.tolist(), bridge.feedback.calibrated)


@given(messages=st.lists(frames(extended=True).filter(lambda m: not m.is_error_frame),
                         min_size=1, max_size=20),
       enabled=st.booleans())
def test_extended_frames_never_change_the_bridge(messages, enabled):
    now = [WALL]
    bridge, buses = homed_bridge(now, enabled)
    bridge.read()
    before = snapshot(bridge)
    spread(buses, messages)
    bridge.read()
    assert snapshot(bridge) == before
    assert bridge.counters['extended'] == len(messages) * len(buses)
    assert not bridge.drain_events()
    assert all(not bus.sent for bus in buses.values())


# ------------------------------------------------------------ simulated drives
def sim_robot():
    """Return (robot, buses): the simulated drives on recording buses."""
    cfg = config()
    buses = {name: sim_can_rig.ScriptedBus() for name in cfg.bus_names}
    return sim_can_robot.SimCanRobot(cfg, sim_can_rig.make_plant(), buses), buses


def drive_state(robot):
    """Return the state of every simulated drive."""
    return [(dict(sim.values), sim.nmt_state, sim.state, dict(sim._rpdos), list(sim._tpdos),
             sim.rpdo_count, sim.sync_count, sim.sdo_requests, sim._last_controlword)
            for sim in robot.drives]


@given(messages=st.lists(frames(), max_size=40), start_first=st.booleans())
def test_simulated_drives_survive_garbage_and_still_answer(messages, start_first):
    robot, buses = sim_robot()
    if start_first:
        robot.handle('can0', can.Message(arbitration_id=od.COB_NMT, is_extended_id=False,
                                         data=nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE,
                                                             0)))
    for msg in messages:
        robot.handle('can0', msg)
        robot.handle('can1', msg)
    assert robot.drive_errors == 0, robot.last_drive_error
    for sim in robot.drives:
        assert math.isfinite(sim.winch_torque)
    assert np.isfinite(robot.applied_torques).all()
    # A valid SDO upload (statusword 0x6041) after the garbage is answered by each drive.
    for drive in config().drives[:4]:
        bus = buses[drive.bus]
        bus.sent.clear()
        robot.handle(drive.bus, can.Message(
            arbitration_id=od.COB_SDO_RX + drive.node_id, is_extended_id=False,
            data=bytes([od.SDO_CCS_UPLOAD_INITIATE, 0x41, 0x60, 0, 0, 0, 0, 0])))
        answers = [data for cob, data in bus.sent if cob == od.COB_SDO_TX + drive.node_id]
        assert len(answers) == 1 and answers[0][1:4] == bytes([0x41, 0x60, 0])


@given(messages=st.lists(frames(extended=True).filter(lambda m: not m.is_error_frame),
                         min_size=1, max_size=20),
       start_first=st.booleans())
def test_extended_frames_never_change_a_simulated_drive(messages, start_first):
    robot, buses = sim_robot()
    if start_first:
        robot.handle('can0', can.Message(arbitration_id=od.COB_NMT, is_extended_id=False,
                                         data=nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE,
                                                             0)))
    for bus in buses.values():
        bus.sent.clear()
    before = drive_state(robot)
    for msg in messages:
        for name in buses:
            robot.handle(name, msg)
    assert drive_state(robot) == before
    assert all(not bus.sent for bus in buses.values())
    assert robot.cycles == 0


# --------------------------------------------------------- plain regressions
def test_broadcast_start_with_one_invalid_mapping_reaches_every_drive():
    """Issue 12: KeyError (0, 0, 0) stopped the dispatch loop at the first drive."""
    robot, buses = sim_robot()
    first, second = robot._drives_on['can0'][:2]
    first.values[(od.OD_RPDO_MAPPING + 1, 0)] = 1          # RPDO2: one unwritten entry
    first.values[(od.OD_RPDO_COMMUNICATION + 1, 1)] = od.COB_RPDO[1] + first.node_id
    robot.handle('can0', can.Message(arbitration_id=od.COB_NMT, is_extended_id=False,
                                     data=nmt.encode_nmt(nmt.NmtCommand.START_REMOTE_NODE, 0)))
    assert robot.drive_errors == 0
    assert first.nmt_state is nmt.NmtState.PRE_OPERATIONAL and not first._rpdos
    assert second.nmt_state is nmt.NmtState.OPERATIONAL
    assert (od.COB_EMCY + first.node_id, bytes([0x00, 0x82, 0x11, 0, 0, 0, 0, 0])) \
        in buses['can0'].sent


def test_extended_tpdo_id_is_not_a_tpdo():
    """Issue 12: a 29-bit frame with id 0x181 was decoded as drive 1's TPDO1."""
    now = [WALL]
    bridge, buses = homed_bridge(now)
    counts = bridge.feedback.counts.tolist()
    message = tpdo1(1, 123456, now[0])
    message.is_extended_id = True
    buses['can0'].incoming.append(message)
    fb = bridge.read()
    assert fb.counts.tolist() == counts and not fb.fresh[0]
    assert bridge.counters['extended'] == 1


def test_a_frame_stamped_two_seconds_ahead_does_not_block_the_next_ones():
    """Issue 12: one TPDO stamped 2 s in the future made every later one 'out of order'."""
    now = [WALL]
    bridge, buses = homed_bridge(now)
    buses['can0'].incoming.append(tpdo1(1, 99, now[0] + 2.0))
    bridge.read()
    for step in range(1, 5):
        now[0] += PERIOD
        buses['can0'].incoming.append(tpdo1(1, step, now[0]))
        assert bridge.read().counts[0] == step
    assert bridge.counters['out_of_order'] == 0 and bridge.counters['bad_stamp'] == 1
