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
Every cycle of the control loop, handed from the real-time thread to a publisher.

A single-producer, single-consumer ring of preallocated arrays (ros2_control's
realtime buffers, in numpy): the loop thread writes row ``cycle % capacity``
and only then advances :attr:`SampleRing.written` (one attribute store, atomic
under the GIL), so a reader never sees a half-written row. The reader takes
:meth:`SampleRing.take` from its own cursor; if it fell more than ``capacity``
cycles behind, the oldest rows were overwritten and are counted as dropped
(never silently skipped). No lock, no allocation in :meth:`SampleRing.record`.

Shapes: ``capacity`` rows; per-cable quantities (8,) per row, SI units.
"""

import dataclasses

from cdpr_common import names
import numpy as np

N_JOINTS = len(names.JOINT_NAMES)


@dataclasses.dataclass(frozen=True, eq=False)
class SampleBatch:
    """
    Consecutive cycles taken from the ring (copies, owned by the reader).

    Attributes
    ----------
    first_cycle : int
        Cycle number of the first row.
    dropped : int
        Cycles lost just before ``first_cycle`` (the reader fell behind).
    time, lateness : ndarray, shape (n,)
        Wake-up time [s] and wake-up minus deadline [s] of each cycle.
    position, velocity, effort, command, reference : ndarray, shape (n, 8)
        Measured lengths [m] and rates [m/s] (NaN without a valid measurement),
        reported motor torques [N m], commanded torques [N m], reference lengths [m].
    mode, state : ndarray of uint8, shape (n,)
        Drive mode commanded and controller state after the update.

    """

    first_cycle: int
    dropped: int
    time: np.ndarray
    lateness: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    command: np.ndarray
    reference: np.ndarray
    mode: np.ndarray
    state: np.ndarray

    def __len__(self):
        """Return the number of cycles in the batch."""
        return int(self.time.shape[0])


class SampleRing:
    """Ring of the last ``capacity`` cycles; one writer (the loop), one reader."""

    def __init__(self, capacity=4096):
        """Allocate every row."""
        capacity = int(capacity)
        if capacity < 2:
            raise ValueError('capacity must be >= 2, got %r' % capacity)
        self.capacity = capacity
        self.time = np.zeros(capacity)
        self.lateness = np.zeros(capacity)
        self.position = np.full((capacity, N_JOINTS), np.nan)
        self.velocity = np.full((capacity, N_JOINTS), np.nan)
        self.effort = np.zeros((capacity, N_JOINTS))
        self.command = np.zeros((capacity, N_JOINTS))
        self.reference = np.zeros((capacity, N_JOINTS))
        self.mode = np.zeros(capacity, dtype=np.uint8)
        self.state = np.zeros(capacity, dtype=np.uint8)
        self.written = 0      # cycles recorded; rows [written - capacity, written) are valid
        self._read = 0        # the reader's cursor

    def record(self, t, lateness, position, velocity, effort, command, reference, mode,
               state, valid):
        """
        Write one cycle (loop thread): arrays of shape (8,), ``valid`` False -> NaN lengths.

        Parameters
        ----------
        t, lateness : float
            Wake-up time [s] and its lateness [s].
        position, velocity, effort, command, reference : ndarray, shape (8,)
            See :class:`SampleBatch`.
        mode, state : int
            Drive mode and controller state.
        valid : bool
            Whether position and velocity are a valid measurement.

        """
        k = self.written % self.capacity
        self.time[k] = t
        self.lateness[k] = lateness
        if valid:
            self.position[k] = position
            self.velocity[k] = velocity
        else:
            self.position[k] = np.nan
            self.velocity[k] = np.nan
        self.effort[k] = effort
        self.command[k] = command
        self.reference[k] = reference
        self.mode[k] = mode
        self.state[k] = state
        self.written += 1     # publish the row (after it is complete)

    def latest(self):
        """Return the row index of the newest cycle, or None before the first."""
        written = self.written
        return None if written == 0 else (written - 1) % self.capacity

    def take(self, limit=None):
        """
        Return the cycles recorded since the last call as a :class:`SampleBatch`, or None.

        Parameters
        ----------
        limit : int, optional
            Take at most this many cycles (the rest stays for the next call).

        """
        written = self.written     # one read: rows below it are complete
        start = self._read
        dropped = 0
        # Keep a margin of one row: the writer may be overwriting row `written`.
        oldest = written - self.capacity + 1
        if start < oldest:
            dropped = oldest - start
            start = oldest
        end = written if limit is None else min(written, start + int(limit))
        if end <= start:
            self._read = start
            return None
        rows = np.arange(start, end) % self.capacity
        batch = SampleBatch(
            first_cycle=int(start), dropped=int(dropped), time=self.time[rows],
            lateness=self.lateness[rows], position=self.position[rows],
            velocity=self.velocity[rows], effort=self.effort[rows], command=self.command[rows],
            reference=self.reference[rows], mode=self.mode[rows], state=self.state[rows])
        if self.written - self.capacity + 1 > start:
            # The writer lapped us while we copied: the first rows may be newer cycles.
            lost = self.written - self.capacity + 1 - start
            batch = _trim(batch, lost)
        self._read = end
        return batch


def _trim(batch, lost):
    """Drop the first ``lost`` rows of a batch (they were overwritten while copied)."""
    lost = min(int(lost), len(batch))
    return SampleBatch(
        first_cycle=batch.first_cycle + lost, dropped=batch.dropped + lost,
        time=batch.time[lost:], lateness=batch.lateness[lost:],
        position=batch.position[lost:], velocity=batch.velocity[lost:],
        effort=batch.effort[lost:], command=batch.command[lost:],
        reference=batch.reference[lost:], mode=batch.mode[lost:], state=batch.state[lost:])
