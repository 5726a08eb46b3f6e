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
The transmit side of the master: RPDO producer, SYNC producer, single frames.

* RPDO1 per drive (controlword 0x6040, target torque 0x6071, :mod:`cdpr_hw_can.pdo`),
  hand-packed into preallocated :class:`can.Message` objects (measured faster than
  canopen's PDO objects, ``benchmarks/bench_can.py``);
* SYNC (COB-ID 0x080, no data, CiA 301 §7.2.5): with ``sync_mode: bridge`` one per
  bus after the RPDOs of the cycle; with ``periodic`` by python-can's periodic
  task (SocketCAN: the kernel's broadcast manager; elsewhere a thread);
* single frames (the SDO request after an EMCY) through :meth:`Producer.send_to`.

Nothing is sent on a bus that is off.  Sends never block (timeout 0); a failed
send calls ``on_send_failed(bus_name, error)``.
"""

import can
from cdpr_hw_can import objects as od
from cdpr_hw_can import pdo


class Producer:
    """RPDO1 and SYNC frames of the drives of a CanConfig on their buses."""

    def __init__(self, config, buses, bus_off, on_send_failed):
        """
        Prepare one RPDO1 message per drive and the SYNC message.

        Parameters
        ----------
        config : CanConfig
            Drives (node id, bus), ``period`` [s] and ``sync_mode``.
        buses : dict
            Bus name -> open python-can bus.
        bus_off : set
            Names of the buses off (owned by the supervision, read here).
        on_send_failed : callable
            ``on_send_failed(bus_name, error)`` after a :class:`can.CanError`.

        """
        drives = config.drives
        self.n = len(drives)
        self.buses = buses
        self.bus_of = tuple(d.bus for d in drives)
        self.bus_off = bus_off
        self.period = config.period
        self.sync_each_cycle = config.sync_mode == 'bridge'
        self.sync_periodic = config.sync_mode == 'periodic'
        self._on_send_failed = on_send_failed
        self._rpdo_msgs = [can.Message(arbitration_id=od.COB_RPDO1 + d.node_id,
                                       data=bytearray(pdo.RPDO1_STRUCT.size),
                                       is_extended_id=False) for d in drives]
        self._sync_msg = can.Message(arbitration_id=od.COB_SYNC, data=b'',
                                     is_extended_id=False)
        self._periodic = []

    def send_rpdos(self, controlwords, target_torques):
        """
        Send RPDO1 of every drive, then SYNC per bus in ``sync_mode: bridge``.

        Parameters
        ----------
        controlwords : sequence of int, length n
            Controlword 0x6040 of each drive.
        target_torques : ndarray, shape (n,)
            Target torque 0x6071 of each drive [per mille of rated torque], integral.

        """
        pack = pdo.RPDO1_STRUCT.pack_into
        buses = self.buses
        bus_off = self.bus_off
        bus_of = self.bus_of
        msgs = self._rpdo_msgs
        for k in range(self.n):
            bus_name = bus_of[k]
            if bus_name in bus_off:
                continue
            msg = msgs[k]
            pack(msg.data, 0, controlwords[k], int(target_torques[k]))
            try:
                buses[bus_name].send(msg, timeout=0.0)
            except can.CanError as error:
                self._on_send_failed(bus_name, error)
        if self.sync_each_cycle:
            for bus_name, bus in buses.items():
                if bus_name in bus_off:
                    continue
                try:
                    bus.send(self._sync_msg, timeout=0.0)
                except can.CanError as error:
                    self._on_send_failed(bus_name, error)

    def send_to(self, k, msg):
        """Send ``msg`` on drive ``k``'s bus; return False if it failed (then reported)."""
        bus_name = self.bus_of[k]
        try:
            self.buses[bus_name].send(msg, timeout=0.0)
        except can.CanError as error:
            self._on_send_failed(bus_name, error)
            return False
        return True

    def start_periodic_sync(self):
        """Start the periodic SYNC on every bus if ``sync_mode: periodic``."""
        if not self.sync_periodic:
            return
        for bus in self.buses.values():
            # SocketCAN: the kernel's broadcast manager sends it; elsewhere a thread.
            self._periodic.append(bus.send_periodic(self._sync_msg, self.period))

    def stop_periodic_sync(self):
        """Stop the periodic SYNC tasks (none running: nothing to do)."""
        for task in self._periodic:
            task.stop()
        self._periodic = []
