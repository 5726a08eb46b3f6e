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
Bring-up of the CiA 402 drives with ``canopen``: identity check, SDO configuration, NMT start.

Blocking, before the cycle (:meth:`cdpr_hw_can.drive_bridge.DriveBridge.boot` runs
these per node, every identity first):

* :func:`object_dictionary`: the node's object dictionary from its EDS / DCF;
* :func:`identity_error`: 0x1000 device type (against the EDS) and 0x1018 vendor
  id, product code, revision number (against the configuration);
* :func:`configure_drive`: modes of operation 0x6060 = cyclic synchronous torque,
  communication cycle period 0x1006, interpolation time period 0x60C2, producer
  heartbeat time 0x1017, max torque 0x6072, and the PDO mapping of
  :mod:`cdpr_hw_can.pdo` with transmission type 1 (unused PDOs made invalid);
* :func:`wait_operational`: the node's heartbeat says NMT OPERATIONAL.
"""

import os
import struct
import time

from cdpr_hw_can import eds
from cdpr_hw_can import objects as od
from cdpr_hw_can import pdo


class DriveBootError(OSError):
    """A drive did not answer or refused its configuration during bring-up."""


def where(drive):
    """Return 'drive <joint> (node <id> on <bus>)' for messages."""
    return 'drive %s (node %d on %s)' % (drive.joint, drive.node_id, drive.bus)


def interpolation_period(period):
    """
    Return (value u8, exponent i8) of 0x60C2 for ``period`` [s]: value * 10**exponent.

    Raises
    ------
    ValueError
        If no exact 1..255 mantissa with exponent -1..-6 exists.

    """
    for exponent in range(-1, -7, -1):
        value = period / 10.0 ** exponent
        if abs(value - round(value)) < 1e-9 * max(1.0, value) and 1 <= round(value) <= 255:
            return int(round(value)), exponent
    raise ValueError('interpolation period %r s has no u8 mantissa with exponent -1..-6'
                     % (period,))


def object_dictionary(drive):
    """Return the object dictionary of ``drive`` from its EDS / DCF (drives.eds)."""
    try:
        return eds.import_od(drive.eds, drive.node_id)
    except eds.EdsError as error:
        raise DriveBootError('drive %s (node %d): %s' % (drive.joint, drive.node_id,
                                                         error)) from None


def identity_error(drive, node):
    """
    Return why ``node`` (a ``canopen.RemoteNode``) is not the configured ``drive``, or ''.

    Reads 0x1000 device type (expected: the EDS's default) and 0x1018 sub 1..3
    (expected: drives.vendor_ids, product_codes, revision_numbers).

    Raises
    ------
    DriveBootError
        If an SDO read fails.

    """
    import canopen
    name_of_drive = where(drive)
    expected = [('device type 0x1000', od.OD_DEVICE_TYPE, 0, None)]
    device_type = node.object_dictionary.get(od.OD_DEVICE_TYPE)
    if device_type is not None and device_type.default is not None:
        expected[0] = expected[0][:3] + (device_type.default,)
    expected += [
        ('vendor id 0x1018:1', od.OD_IDENTITY, od.IDENTITY_SUB_VENDOR_ID, drive.vendor_id),
        ('product code 0x1018:2', od.OD_IDENTITY, od.IDENTITY_SUB_PRODUCT_CODE,
         drive.product_code),
        ('revision number 0x1018:3', od.OD_IDENTITY, od.IDENTITY_SUB_REVISION,
         drive.revision_number)]
    wrong = []
    for name, index, subindex, value in expected:
        try:
            data = node.sdo.upload(index, subindex)
        except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as error:
            raise DriveBootError('%s: SDO read of the %s failed: %s'
                                 % (name_of_drive, name, error)) from None
        actual = int.from_bytes(bytes(data[:4]), 'little')
        if value is not None and actual != value:
            wrong.append('%s 0x%08X, expected 0x%08X' % (name, actual, value))
    if not wrong:
        return ''
    return ('%s is not the configured drive (%s; EDS %s): not configured, not '
            'started' % (name_of_drive, ', '.join(wrong), os.path.basename(drive.eds)))


def configure_drive(drive, node, period, heartbeat_producer_ms, max_torque_permille):
    """
    Write the cyclic configuration of ``drive`` by SDO (module docstring).

    Parameters
    ----------
    drive : DriveConfig
        The drive (joint, node id) of the configuration.
    node : canopen.RemoteNode
        Its node, PRE-OPERATIONAL.
    period : float
        Control period [s] (0x1006 in us, 0x60C2 as mantissa and exponent).
    heartbeat_producer_ms : int
        Producer heartbeat time 0x1017 [ms].
    max_torque_permille : int
        Max torque 0x6072 [per mille of rated torque] (capped to u16).

    Raises
    ------
    DriveBootError
        If an SDO write fails (aborted or no answer).

    """
    import canopen

    def write(index, subindex, fmt, value):
        try:
            node.sdo.download(index, subindex, struct.pack(fmt, value))
        except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as error:
            raise DriveBootError('drive %s (node %d): SDO write 0x%04X:%d = %r failed: %s'
                                 % (drive.joint, drive.node_id, index, subindex,
                                    value, error)) from None

    period_us = int(round(period * 1e6))
    value, exponent = interpolation_period(period)
    write(od.OD_MODES_OF_OPERATION, 0, '<b', od.MODE_CYCLIC_SYNC_TORQUE)
    write(od.OD_COMMUNICATION_CYCLE_PERIOD, 0, '<I', period_us)
    write(od.OD_INTERPOLATION_TIME_PERIOD, 1, '<B', value)
    write(od.OD_INTERPOLATION_TIME_PERIOD, 2, '<b', exponent)
    write(od.OD_PRODUCER_HEARTBEAT_TIME, 0, '<H', heartbeat_producer_ms)
    write(od.OD_MAX_TORQUE, 0, '<H', min(max_torque_permille, 0xFFFF))
    used = {(layout.direction, layout.number): layout for layout in pdo.DRIVE_PDOS}
    node_id = drive.node_id
    for direction in (pdo.Direction.RECEIVE, pdo.Direction.TRANSMIT):
        for number in range(1, 5):
            layout = used.get((direction, number))
            table = od.COB_RPDO if direction is pdo.Direction.RECEIVE else od.COB_TPDO
            comm = (od.OD_RPDO_COMMUNICATION if direction is pdo.Direction.RECEIVE
                    else od.OD_TPDO_COMMUNICATION) + number - 1
            cob = table[number - 1] + node_id
            write(comm, od.PDO_SUB_COB_ID, '<I', cob | od.PDO_COB_ID_INVALID)
            if layout is None:
                continue    # unused PDO stays invalid: no bus load
            write(layout.mapping_index, 0, '<B', 0)
            for sub, obj in enumerate(layout.mapped, start=1):
                write(layout.mapping_index, sub, '<I', obj.mapping_entry)
            write(layout.mapping_index, 0, '<B', len(layout.mapped))
            write(comm, od.PDO_SUB_TRANSMISSION_TYPE, '<B', od.TRANSMISSION_SYNC_EVERY)
            write(comm, od.PDO_SUB_COB_ID, '<I', cob)


def wait_operational(drive, node, timeout):
    """
    Wait up to ``timeout`` [s] for a heartbeat of ``node`` saying NMT OPERATIONAL.

    A heartbeat sent just before the drive processed NMT start still says
    PRE-OPERATIONAL: wait for OPERATIONAL until the deadline.

    Raises
    ------
    DriveBootError
        No heartbeat, or not OPERATIONAL at the deadline.

    """
    import canopen
    deadline = time.monotonic() + timeout
    state = None
    while state != 'OPERATIONAL' and time.monotonic() < deadline:
        try:
            state = node.nmt.wait_for_heartbeat(max(deadline - time.monotonic(), 1e-3))
        except canopen.nmt.NmtError as error:
            raise DriveBootError('%s: no heartbeat: %s' % (where(drive), error)) from None
    if state != 'OPERATIONAL':
        raise DriveBootError('%s is %s after NMT start' % (where(drive), state))
