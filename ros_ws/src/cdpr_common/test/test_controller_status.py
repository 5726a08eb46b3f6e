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
"""Tests of the controller-status conventions: refusal reasons and trajectory stamps."""

import types

from cdpr_common import controller_status
from cdpr_common.controller_status import refusal_reason, REFUSAL_REASONS, TrajectoryRefusal
from cdpr_common.goal_reasons import Reason
import numpy as np


def test_every_refusal_has_a_goal_reason_and_names_round_trip():
    assert set(REFUSAL_REASONS) == set(TrajectoryRefusal)
    for refusal in TrajectoryRefusal:
        reason = refusal_reason(refusal.name)          # the name travels as text
        assert reason is REFUSAL_REASONS[refusal]
        assert reason in (Reason.FAULT, Reason.BUSY, Reason.OUT_OF_RANGE)
    assert refusal_reason('BUSY') is Reason.BUSY
    assert refusal_reason('DOES_NOT_FIT') is Reason.OUT_OF_RANGE
    assert refusal_reason('STOPPED') is Reason.FAULT


def test_unknown_refusal_still_aborts_as_a_fault():
    for name in ('', 'busy', 'SOMETHING_NEW', None, 0, 99, -1, True):
        assert refusal_reason(name) is Reason.FAULT


def test_refusal_codes_of_the_status_message_map_like_their_names():
    for refusal in TrajectoryRefusal:
        assert refusal_reason(int(refusal)) is refusal_reason(refusal.name)


def test_stamp_nanoseconds_is_exact_for_large_times():
    rng = np.random.default_rng(7)
    for _ in range(100):
        total = int(rng.integers(0, 2 ** 62))
        sec, nanosec = divmod(total, 1_000_000_000)
        stamp = types.SimpleNamespace(sec=sec, nanosec=nanosec)
        assert controller_status.stamp_nanoseconds(stamp) == total
        assert str(controller_status.stamp_nanoseconds(stamp)) == str(total)
