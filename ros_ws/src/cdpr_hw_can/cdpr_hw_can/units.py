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
Unit conversions between drive units and the stack's SI quantities.

Per drive k (all arrays shape (..., 8) or broadcastable, one entry per cable):

* winch angle [rad] ``theta_m = sign * 2 pi * counts / (counts_per_rev * gear_ratio)``
  (encoder on the motor shaft, gearbox ratio between motor and winch, ``sign``
  = +1 or -1 so that positive winch angle pays cable out, the convention of
  Eq. (60): theta_m = l / r_w);
* cable length [m] ``l = offset + r_w * theta_m`` (``offset`` from homing);
* winch torque [N m] -> target torque 0x6071 [per mille of the motor's rated
  torque] ``permille = 1000 * sign * tau / (gear_ratio * rated_torque)``.
"""

import numpy as np

#: Range of the INTEGER16 objects 0x6071 / 0x6077.
PERMILLE_MIN = -32768
PERMILLE_MAX = 32767


class UnitsError(ValueError):
    """Drive unit parameters out of range."""


def check_drive_units(counts_per_rev, gear_ratio, sign, rated_torque, winch_radius):
    """
    Check the unit parameters of the drives; raise :class:`UnitsError` if wrong.

    Parameters
    ----------
    counts_per_rev : array_like, shape (n,)
        Encoder increments per motor revolution, > 0.
    gear_ratio : array_like, shape (n,)
        Motor revolutions per winch revolution, > 0.
    sign : array_like, shape (n,)
        Direction sign, +1 or -1.
    rated_torque : array_like, shape (n,)
        Motor rated torque [N m], > 0.
    winch_radius : array_like, shape (n,)
        Winch radius r_w [m], > 0.

    """
    for name, value in (('counts_per_rev', counts_per_rev), ('gear_ratio', gear_ratio),
                        ('rated_torque', rated_torque), ('winch_radius', winch_radius)):
        value = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(value)) or np.any(value <= 0.0):
            raise UnitsError('%s must be finite and > 0, got %s' % (name, value.tolist()))
    sign = np.asarray(sign, dtype=float)
    if not np.all(np.abs(sign) == 1.0):
        raise UnitsError('direction sign must be +1 or -1, got %s' % sign.tolist())


def length_per_count(counts_per_rev, gear_ratio, sign, winch_radius):
    """Return the cable length per encoder increment [m], shape (n,) (signed)."""
    return (np.asarray(sign, dtype=float) * 2.0 * np.pi * np.asarray(winch_radius, float)
            / (np.asarray(counts_per_rev, float) * np.asarray(gear_ratio, float)))


def counts_to_length(counts, offset, counts_per_rev, gear_ratio, sign, winch_radius):
    """
    Return cable lengths [m], shape (..., n), from encoder positions [increments].

    ``l = offset + r_w * theta_m`` with the winch angle theta_m of the module
    docstring; ``offset`` [m], shape (n,), comes from homing.
    """
    return np.asarray(offset, float) + length_per_count(
        counts_per_rev, gear_ratio, sign, winch_radius) * np.asarray(counts, float)


def length_to_counts(length, offset, counts_per_rev, gear_ratio, sign, winch_radius):
    """Return encoder positions [increments] (int64, rounded) for cable lengths [m]."""
    per_count = length_per_count(counts_per_rev, gear_ratio, sign, winch_radius)
    return np.rint((np.asarray(length, float) - np.asarray(offset, float))
                   / per_count).astype(np.int64)


def counts_to_angle(counts, counts_per_rev, gear_ratio, sign):
    """Return winch angles theta_m [rad], shape (..., n), from encoder increments."""
    return (np.asarray(sign, float) * 2.0 * np.pi * np.asarray(counts, float)
            / (np.asarray(counts_per_rev, float) * np.asarray(gear_ratio, float)))


def angle_to_counts(angle, counts_per_rev, gear_ratio, sign):
    """Return encoder increments (int64, rounded) for winch angles [rad]."""
    return np.rint(np.asarray(angle, float) * np.asarray(counts_per_rev, float)
                   * np.asarray(gear_ratio, float)
                   / (np.asarray(sign, float) * 2.0 * np.pi)).astype(np.int64)


def permille_per_newton_metre(rated_torque, gear_ratio, sign):
    """Return the target torque per winch torque [per mille / (N m)], shape (n,)."""
    return (1000.0 * np.asarray(sign, float)
            / (np.asarray(gear_ratio, float) * np.asarray(rated_torque, float)))


def torque_to_permille(torque, rated_torque, gear_ratio, sign):
    """
    Return target torques 0x6071 [per mille, int64] for winch torques [N m].

    Rounded to the nearest per mille; values beyond INTEGER16 raise.
    """
    value = np.rint(np.asarray(torque, float)
                    * permille_per_newton_metre(rated_torque, gear_ratio, sign))
    if not np.all(np.isfinite(value)):
        raise UnitsError('torque must be finite, got %s' % np.asarray(torque).tolist())
    if np.any(value < PERMILLE_MIN) or np.any(value > PERMILLE_MAX):
        raise UnitsError('torque beyond the INTEGER16 range of 0x6071 (%d..%d per mille)'
                         % (PERMILLE_MIN, PERMILLE_MAX))
    return value.astype(np.int64)


def permille_to_torque(permille, rated_torque, gear_ratio, sign):
    """Return winch torques [N m] for torque values 0x6071/0x6077 [per mille]."""
    return np.asarray(permille, float) / permille_per_newton_metre(
        rated_torque, gear_ratio, sign)
