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
Properties of the joint-space controller's inputs: its time and its measurements.

Whatever the sequence of times and measurements given to ``update`` while the
controller holds, tracks or stops (compiled kernel and numpy reference alike):

- no exception, the torque finite and within ``+-torque_max``;
- no motion from a bad input: the torque never steps by more than the
  torque-rate limit, the reference lengths never by more than the trajectory
  moves in the time that was accepted, and not at all once faulted;
- a bad time (not a number, NaN, +-inf, back, ahead by more than the feedback
  timeout) faults BAD_TIME at once, a bad measurement (not numbers of shape (8,),
  one implausible axis) BAD_MEASUREMENT at once, a stale stamp counts as no
  measurement; after any of them the controller stays in FAULT and its torque
  reaches the holding torques of the reference pose.

The requests (``engage``, ``load``) refuse bad arguments with the documented
errors only. The simulated plant follows the reference exactly (the measurement
of a cycle is the previous cycle's reference), so that only the bad inputs can
fault.
"""

import functools
import math

from cdpr_control.controller import (ControllerInputError, ControllerState, ControllerStateError,
                                     FaultKind, JointSpaceController, MAX_TIME_STEP, RATE_BOUND)
from cdpr_control.controller_config import ControllerConfig
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.validation import real_array
from cdpr_planning.cable_trajectory import CableTrajectory
from cdpr_planning.time_laws import quintic_in_time
from hypothesis import given, strategies as st
import numpy as np
import pytest
from strategies import bad_real, bad_vector, finite_floats, non_finite, not_a_number

PARAMS = load_robot_params()
CONFIG = ControllerConfig()
DT = CONFIG.period
#: Feedback timeout: the largest step of the time while engaged [s].
WINDOW = CONFIG.feedback_timeout_periods * DT
#: Largest accepted step of the time while engaged (a late loop) [s].
STEP = max(WINDOW, MAX_TIME_STEP)
F0 = 5.0                                 # N, tension of the trajectory
HOLD = -PARAMS.r_w * F0                  # holding torques of the test's model [N m]
POSE = np.array([0.0, 0.0, 0.1, 0.0, np.pi / 2])
START = np.full(8, 1.0)
ENGAGED = (ControllerState.HOLDING, ControllerState.TRACKING, ControllerState.STOPPING)
#: Largest change of the torque from one cycle to the next [N m].
TORQUE_STEP = CONFIG.torque_rate_max * DT
compiled_or_numpy = st.sampled_from([True, False])


@functools.lru_cache(maxsize=None)
def _motion():
    # A 1 s quintic ramp of +-0.1 m (up to 0.19 m/s), prepared once; the largest
    # change of a reference length over one period.
    n = int(round(1.0 / DT)) + 1
    t = np.arange(n) * DT
    s, sd, sdd = quintic_in_time(t, 1.0)
    delta = np.linspace(-0.1, 0.1, 8)
    traj = CableTrajectory(
        t=t, q=np.tile(POSE, (n, 1)), qd=np.zeros((n, 5)), qdd=np.zeros((n, 5)),
        lengths=START + s[:, None] * delta, velocities=sd[:, None] * delta,
        accelerations=sdd[:, None] * delta, tensions=np.full((n, 8), F0),
        tension_feasible=np.ones(n, bool), tension_margin=np.full(n, F0))
    prepared = _new(True).prepare(traj)
    return prepared, float(np.abs(np.diff(traj.lengths, axis=0)).max())


def _new(compiled):
    return JointSpaceController(PARAMS, CONFIG, holding=lambda q: HOLD.copy(),
                                compiled=compiled)


class Run:
    """A controller tracking the ramp, its plant following the reference, watched."""

    def __init__(self, compiled, warm, stop):
        self.ctrl = ctrl = _new(compiled)
        motion, self.step_max = _motion()
        ctrl.engage(POSE, START)
        ctrl.load(motion)
        self.t = 0.0
        self.reference = ctrl.reference_lengths.copy()
        self.torque = ctrl.torque.copy()
        self.time = ctrl.time
        for _ in range(warm):
            self.good()
        if stop:
            ctrl.stop()
            for _ in range(3):
                self.good()
        assert ctrl.state in ENGAGED and ctrl.fault is FaultKind.NONE

    def measurement(self):
        """Return what the plant measures: the last reference, exactly."""
        return self.ctrl.reference_lengths.copy(), self.ctrl.reference_velocities.copy()

    def cycle(self, t, lengths, velocities, stamp=None):
        """Run one update and check the invariants of every cycle."""
        ctrl = self.ctrl
        before = ctrl.state
        tau = ctrl.update(t, lengths, velocities, stamp)      # never raises
        assert tau.shape == (8,) and np.all(np.isfinite(tau))
        assert np.abs(tau).max() <= CONFIG.torque_max + 1e-12
        # No torque step: the torque-rate limit, the fault ramp is slower still.
        assert np.abs(tau - self.torque).max() <= TORQUE_STEP + 1e-12
        # No reference jump: at most what the trajectory moves in the accepted time,
        # nothing once faulted; the accepted time never goes back while engaged.
        moved = np.abs(ctrl.reference_lengths - self.reference).max()
        if before is ControllerState.FAULT or ctrl.state is ControllerState.FAULT and \
                ctrl.fault is not FaultKind.TENSION_LIMIT:
            assert moved == 0.0
        else:
            periods = max(1.0, (ctrl.time - self.time) / DT)
            assert moved <= self.step_max * periods * (1.0 + 1e-9) + 1e-12
        if before in ENGAGED and ctrl.state in ENGAGED:
            assert self.time <= ctrl.time <= self.time + STEP
        self.reference = ctrl.reference_lengths.copy()
        self.torque = tau.copy()
        self.time = ctrl.time
        return before

    def good(self, periods=1):
        """Run a cycle ``periods`` after the last good time with a good measurement."""
        self.t = self.ctrl.time + periods * DT
        return self.cycle(self.t, *self.measurement())

    def settle(self):
        """After a fault: any finite times, the torque ramps to the holding torques."""
        ctrl = self.ctrl
        assert ctrl.state is ControllerState.FAULT
        reference = ctrl.reference_lengths.copy()
        for k in range(int(CONFIG.fault_ramp_time / DT) + 2):
            self.cycle(ctrl.time + (-1) ** k * 0.37, *self.measurement())
        assert ctrl.state is ControllerState.FAULT
        np.testing.assert_allclose(ctrl.torque, HOLD, rtol=0.0, atol=1e-12)
        np.testing.assert_array_equal(ctrl.reference_lengths, reference)


def _plausible(value, low, high, shape=(8,)):
    # The measurement the controller must take (converted), or None (a fault).
    try:
        array = real_array('measurement', value, shape=shape, finite=False)
    except ValueError:
        return None
    return array if np.all(low <= array) and np.all(array <= high) else None


# ------------------------------------------------------------------- strategies
def time_steps():
    """Return steps of the time: good, late, a stall within MAX_TIME_STEP, or bad."""
    return st.one_of(
        st.just(('good', 1)),
        st.tuples(st.just('late'), st.integers(2, CONFIG.feedback_timeout_periods - 1)),
        st.tuples(st.just('stall'), st.integers(CONFIG.feedback_timeout_periods,
                                                int(STEP / DT) - 1)),
        st.tuples(st.just('back'), st.floats(1e-9, 100.0)),
        st.tuples(st.just('ahead'), st.floats(STEP * 1.001, 1e6)),
        st.tuples(st.just('junk'), bad_real()))


def implausible(row):
    """Return values that no cable length (row 0) or rate (row 1) can have."""
    low, high = PARAMS.l_min[0] - 0.1, PARAMS.l_max[0] + 0.1
    if row == 0:
        return st.one_of(non_finite, st.floats(high, 1e308, exclude_min=True),
                         st.floats(-1e308, low, exclude_max=True))
    return st.one_of(non_finite, st.floats(RATE_BOUND, 1e308, exclude_min=True),
                     st.floats(-1e308, -RATE_BOUND, exclude_max=True))


def measurements():
    """Return measurements of a cycle: good, missing, one bad axis, junk, bad stamp."""
    junk = bad_vector(8).filter(lambda v: v is not None)
    axis = st.tuples(st.integers(0, 7), st.integers(0, 1)).flatmap(
        lambda cr: st.tuples(st.just('axis'), st.just(cr), implausible(cr[1])))
    stamp = st.one_of(bad_real().filter(lambda v: v is not None),    # None: stamp = t
                      st.tuples(st.sampled_from([-1.0, 1.0]), st.floats(WINDOW * 1.001, 1e9)))
    return st.one_of(
        st.just(('good', None, None)), st.just(('none', None, None)), axis,
        st.tuples(st.just('junk'), st.integers(0, 1), junk),
        st.tuples(st.just('stamp'), st.none(), stamp))


# ------------------------------------------------------------------- properties
@given(compiled_or_numpy, st.integers(1, 120), st.booleans(),
       st.lists(time_steps(), min_size=1, max_size=25))
def test_any_time_sequence_never_jumps_and_a_bad_time_faults_at_once(
        compiled, warm, stop, steps):
    run = Run(compiled, warm, stop)
    ctrl = run.ctrl
    for kind, value in steps:
        clock = ctrl.time
        if kind in ('good', 'late', 'stall'):
            t = clock + value * DT
        elif kind == 'back':
            t = clock - value
        elif kind == 'ahead':
            t = clock + value
        else:
            t = value
        before = run.cycle(t, *run.measurement())
        if before in ENGAGED:
            if kind in ('good', 'late'):
                assert ctrl.state in ENGAGED and ctrl.time == t
            elif kind == 'stall':
                # Accepted: the reference follows the clock. The plant of this test
                # stood still meanwhile, so the tension guard may rightly trip.
                assert ctrl.time == t
                assert ctrl.state in ENGAGED or ctrl.fault is FaultKind.TENSION_LIMIT
            else:
                assert ctrl.state is ControllerState.FAULT and ctrl.fault is FaultKind.BAD_TIME
                assert ctrl.time == clock and ctrl.events[-1].time == clock
    if ctrl.state is ControllerState.FAULT:
        run.settle()
    else:
        assert ctrl.fault is FaultKind.NONE and all(k in ('good', 'late', 'stall')
                                                    for k, _ in steps)


@given(compiled_or_numpy, st.integers(1, 120), st.booleans(),
       st.lists(measurements(), min_size=1, max_size=25))
def test_any_measurement_sequence_never_jumps_and_a_bad_one_faults_at_once(
        compiled, warm, stop, items):
    run = Run(compiled, warm, stop)
    ctrl = run.ctrl
    low, high = ctrl.length_low, ctrl.length_high
    for kind, which, value in items:
        t = ctrl.time + DT
        lengths, velocities = run.measurement()
        stamp, refused, cable = None, False, -1
        if kind == 'none':
            lengths = velocities = None
        elif kind == 'axis':
            cable, row = which
            (lengths, velocities)[row][cable] = value
            refused = True
        elif kind == 'junk':
            if which == 0:
                lengths = value
                refused = _plausible(value, low, high) is None
            else:
                velocities = value
                refused = _plausible(value, -RATE_BOUND, RATE_BOUND) is None
        elif kind == 'stamp':
            stamp = t + value[0] * value[1] if isinstance(value, tuple) else value
        stale = ctrl._stale
        before = run.cycle(t, lengths, velocities, stamp)
        if before not in ENGAGED:
            continue
        if refused:
            assert ctrl.state is ControllerState.FAULT
            assert ctrl.fault is FaultKind.BAD_MEASUREMENT
            assert ctrl.events[-1].cable == cable or cable < 0
        elif kind in ('none', 'stamp'):
            # No new measurement: extrapolated, FEEDBACK_TIMEOUT after the timeout.
            assert ctrl.state in ENGAGED and ctrl._stale == stale + 1 or \
                ctrl.fault is FaultKind.FEEDBACK_TIMEOUT
        elif kind == 'good':
            assert ctrl.state in ENGAGED
        else:
            # Junk the validation layer converts to plausible numbers: taken; the
            # tension guard may object to the lengths.
            assert ctrl.fault in (FaultKind.NONE, FaultKind.TENSION_LIMIT)
    if ctrl.state is ControllerState.FAULT:
        run.settle()


@given(compiled_or_numpy, st.one_of(bad_real(), finite_floats, st.integers()),
       st.one_of(bad_vector(8), st.lists(finite_floats, min_size=8, max_size=8)))
def test_a_controller_that_is_not_engaged_takes_any_input_without_raising(
        compiled, t, lengths):
    ctrl = _new(compiled)
    for _ in range(2):
        tau = ctrl.update(t, lengths, np.zeros(8))
        assert ctrl.state is ControllerState.IDLE and not tau.any()
    assert math.isfinite(ctrl.time)


@given(st.one_of(bad_vector(5), st.lists(finite_floats, min_size=5, max_size=5)),
       st.one_of(bad_vector(8), st.lists(finite_floats, min_size=8, max_size=8),
                 st.lists(st.floats(0.0, 2.2), min_size=8, max_size=8)))
def test_engage_refuses_bad_poses_and_lengths_with_the_documented_error(pose, lengths):
    ctrl = _new(True)
    good_pose = _plausible(pose, -np.inf, np.inf, shape=(5,))
    good = good_pose is not None and np.all(np.isfinite(good_pose)) and \
        _plausible(lengths, ctrl.length_low, ctrl.length_high) is not None
    if good:
        ctrl.engage(pose, lengths)
        assert ctrl.state is ControllerState.HOLDING
    else:
        with pytest.raises(ControllerInputError):
            ctrl.engage(pose, lengths)
        assert ctrl.state is ControllerState.IDLE


@given(st.one_of(not_a_number(), bad_real(), st.builds(object)))
def test_load_and_prepare_refuse_what_is_not_a_motion_with_the_documented_error(motion):
    ctrl = _new(True)
    ctrl.engage(POSE, START)
    with pytest.raises(ControllerInputError, match='CableTrajectory'):
        ctrl.prepare(motion)
    with pytest.raises((ControllerInputError, ControllerStateError)):
        ctrl.load(motion)
    assert not ctrl._requests
