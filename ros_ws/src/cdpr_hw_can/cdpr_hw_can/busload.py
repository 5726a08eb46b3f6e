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
Worst-case load of each CAN bus from the configured frames and rate.

A classic CAN data frame with an 11-bit identifier and n data bytes is at
most ``55 + 10 n`` bits long including worst-case bit stuffing and the
interframe space (135 bits for 8 bytes): ``34 + 8 n`` bits are subject to
stuffing (start of frame to CRC), at most one stuff bit per 4 of them after
the first, and 13 are not (CRC and ACK delimiters, ACK slot, end of frame, 3
bits of interframe space), so ``47 + 8 n + floor((33 + 8 n) / 4) = 55 + 10 n``
(R. I. Davis, A. Burns, R. J. Bril, J. J. Lukkien, "Controller Area Network (CAN)
schedulability analysis: refuted, revisited and revised", Real-Time Systems 35(3),
239-272, 2007: ``C = (g + 8 s + 13 + floor((g + 8 s - 1) / 4)) tau_bit`` with
``g = 34`` for 11-bit identifiers).  Per control cycle a bus carries one SYNC (0 bytes) and,
per drive, RPDO1 + TPDO1 + TPDO2 (:mod:`cdpr_hw_can.pdo`); heartbeats and the
IMU's TPDOs are added at their own rates.  The load is bits per second over
the bit rate.
"""

import dataclasses

from cdpr_hw_can import can_config
from cdpr_hw_can import pdo

#: Worst-case bits of a classic frame: overhead, per data byte.
FRAME_OVERHEAD_BITS = 55
BITS_PER_DATA_BYTE = 10


class BusLoadError(ValueError):
    """A configuration whose worst-case bus load exceeds the ceiling."""


def frame_bits(n_bytes):
    """Return the worst-case length [bit] of a classic 11-bit frame with n data bytes."""
    if not 0 <= n_bytes <= 8:
        raise ValueError('classic CAN frames carry 0..8 data bytes, got %r' % (n_bytes,))
    return FRAME_OVERHEAD_BITS + BITS_PER_DATA_BYTE * n_bytes


#: Worst-case bits per drive per cycle: its RPDO1, TPDO1 and TPDO2.
DRIVE_BITS_PER_CYCLE = sum(frame_bits(p.size) for p in pdo.DRIVE_PDOS)
SYNC_BITS = frame_bits(0)
HEARTBEAT_BITS = frame_bits(1)


@dataclasses.dataclass(frozen=True)
class BusLoad:
    """Worst-case load of one bus."""

    bus: str
    drives: int
    frames_per_cycle: int          # SYNC + PDOs per control cycle
    bits_per_cycle: int            # worst-case bits of those frames
    background_bits_per_s: float   # heartbeats and IMU frames [bit/s]
    load_percent: float
    accepted: bool

    def as_dict(self):
        """Return the load as a JSON-ready dict."""
        return dataclasses.asdict(self)


def bus_load(n_drives, rate_hz, bitrate, ceiling_percent, heartbeat_ms=None,
             imu_frames_per_s=0.0, bus='can0'):
    """
    Return the :class:`BusLoad` of a bus with ``n_drives`` drives at ``rate_hz``.

    Parameters
    ----------
    n_drives : int
        Drives on the bus.
    rate_hz : float
        SYNC / control rate [Hz].
    bitrate : int
        Bus bit rate [bit/s].
    ceiling_percent : float
        Largest accepted load [%].
    heartbeat_ms : int, optional
        Heartbeat producer time of the drives [ms].
    imu_frames_per_s : float
        IMU frames (8 data bytes each) per second on this bus.
    bus : str
        Name of the bus (for the report).

    """
    if rate_hz <= 0 or bitrate <= 0:
        raise ValueError('rate and bit rate must be > 0, got %r Hz, %r bit/s'
                         % (rate_hz, bitrate))
    frames = (1 + len(pdo.DRIVE_PDOS) * n_drives) if n_drives else 0
    bits = (SYNC_BITS + DRIVE_BITS_PER_CYCLE * n_drives) if n_drives else 0
    background = imu_frames_per_s * frame_bits(8)
    if heartbeat_ms:
        background += n_drives * HEARTBEAT_BITS * 1000.0 / heartbeat_ms
    load = 100.0 * (bits * rate_hz + background) / bitrate
    return BusLoad(bus, n_drives, frames, bits, background, load, load <= ceiling_percent)


def max_drives_per_bus(rate_hz, bitrate, ceiling_percent, heartbeat_ms=None):
    """Return how many drives fit on one bus at ``rate_hz`` under the ceiling."""
    n = 0
    while n < 127 and bus_load(n + 1, rate_hz, bitrate, ceiling_percent,
                               heartbeat_ms).accepted:
        n += 1
    return n


def max_rate_hz(n_drives, bitrate, ceiling_percent, heartbeat_ms=None,
                imu_frames_per_s=0.0):
    """Return the highest control rate [Hz] at which ``n_drives`` fit on one bus."""
    if n_drives == 0:
        return float('inf')
    background = imu_frames_per_s * frame_bits(8)
    if heartbeat_ms:
        background += n_drives * HEARTBEAT_BITS * 1000.0 / heartbeat_ms
    budget = ceiling_percent / 100.0 * bitrate - background
    return max(budget, 0.0) / (SYNC_BITS + DRIVE_BITS_PER_CYCLE * n_drives)


def config_loads(config, rate_hz=None, ceiling_percent=None):
    """Return the :class:`BusLoad` of every bus of a :class:`CanConfig`."""
    rate = config.rate_hz if rate_hz is None else rate_hz
    ceiling = config.load_ceiling_percent if ceiling_percent is None else ceiling_percent
    loads = []
    for bus in config.bus_names:
        imu = config.imu
        imu_frames = (imu.rate_hz * imu.frames_per_sample
                      if imu.enabled and imu.bus == bus else 0.0)
        loads.append(bus_load(len(can_config.drives_on_bus(config, bus)), rate,
                              config.bitrate, ceiling, config.heartbeat_producer_ms,
                              imu_frames, bus))
    return loads


def fit_advice(config, rate_hz=None, ceiling_percent=None):
    """Return a sentence saying what would fit (drives per bus, buses, or rate)."""
    rate = config.rate_hz if rate_hz is None else rate_hz
    ceiling = config.load_ceiling_percent if ceiling_percent is None else ceiling_percent
    per_bus = max_drives_per_bus(rate, config.bitrate, ceiling, config.heartbeat_producer_ms)
    n = len(config.drives)
    worst = max(len(can_config.drives_on_bus(config, b)) for b in config.bus_names)
    parts = ['at %.0f Hz and %d bit/s a bus holds at most %d drive(s) under %.0f %%'
             % (rate, config.bitrate, per_bus, ceiling)]
    if per_bus:
        parts.append('%d drives need at least %d bus(es)' % (n, -(-n // per_bus)))
    parts.append('with %d drive(s) on the fullest bus the rate must be at most %.0f Hz'
                 % (worst, max_rate_hz(worst, config.bitrate, ceiling,
                                       config.heartbeat_producer_ms)))
    return '; '.join(parts)


def check_config_load(config, rate_hz=None, ceiling_percent=None):
    """
    Return the bus loads, or raise :class:`BusLoadError` if one exceeds the ceiling.

    The message names the overloaded buses and says what would fit.
    """
    loads = config_loads(config, rate_hz, ceiling_percent)
    bad = [load for load in loads if not load.accepted]
    if bad:
        ceiling = (config.load_ceiling_percent if ceiling_percent is None
                   else ceiling_percent)
        raise BusLoadError('CAN bus load above the %.0f %% ceiling on %s; %s' % (
            ceiling, ', '.join('%s (%d drives, %.1f %%)' % (b.bus, b.drives, b.load_percent)
                               for b in bad),
            fit_advice(config, rate_hz, ceiling_percent)))
    return loads
