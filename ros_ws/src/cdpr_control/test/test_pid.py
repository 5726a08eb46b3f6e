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
"""Tests of the vectorised PID with anti-windup."""

from cdpr_control import control_kernel as ck
from cdpr_control.controller_config import AntiWindup, DerivativeOn
from cdpr_control.pid import Pid, PidError
import numpy as np
import pytest


def _pid(**kw):
    args = {'n': 3, 'dt': 1e-3, 'kp': 2.0, 'ki': 10.0, 'kd': 0.5}
    args.update(kw)
    return Pid(**args)


def test_pid_terms_match_the_textbook_sum():
    rng = np.random.default_rng(7)
    pid = _pid(derivative_filter_time=0.0, anti_windup=AntiWindup.CONDITIONAL)
    errors = rng.normal(size=(20, 3))
    integral = np.zeros(3)
    previous = None
    inf = np.full(3, np.inf)
    for e in errors:
        integral_before = integral.copy()
        integral += 10.0 * e * 1e-3
        d = np.zeros(3) if previous is None else (e - previous) / 1e-3
        previous = e
        u = pid.update(e, -e, 0.25, -inf, inf).copy()
        # Integral term enters the output of the step after it is accumulated.
        np.testing.assert_allclose(u, 0.25 + 2.0 * e + integral_before + 0.5 * d, rtol=1e-12)
    np.testing.assert_allclose(pid.integral, integral, rtol=1e-12)


def test_derivative_on_measurement_has_no_kick_on_a_setpoint_step():
    inf = np.full(3, np.inf)
    on_error = _pid(ki=0.0, derivative_on=DerivativeOn.ERROR)
    on_meas = _pid(ki=0.0, derivative_on=DerivativeOn.MEASUREMENT)
    y = np.zeros(3)
    for pid in (on_error, on_meas):
        pid.update(np.zeros(3), y, 0.0, -inf, inf)
    step = np.ones(3)                      # reference jumps by 1, measurement still 0
    kick = on_error.update(step, y, 0.0, -inf, inf).copy()
    smooth = on_meas.update(step, y, 0.0, -inf, inf).copy()
    np.testing.assert_allclose(smooth, 2.0 * step)
    assert np.all(kick > 100.0)            # kd * 1 / dt = 500


def test_derivative_filter_is_first_order_with_given_time_constant():
    tf, dt = 0.01, 1e-3
    pid = _pid(kp=0.0, ki=0.0, kd=1.0, derivative_filter_time=tf)
    inf = np.full(3, np.inf)
    out = []
    for _ in range(200):                   # unit step of the error rate
        out.append(pid.update(np.zeros(3), np.zeros(3), 0.0, -inf, inf,
                              error_rate=np.ones(3))[0])
    alpha = dt / (tf + dt)
    expected = 1.0 - (1.0 - alpha) ** np.arange(1, 201)
    np.testing.assert_allclose(out, expected, rtol=1e-12)
    # After one time constant the response is near 1 - 1/e.
    assert out[int(tf / dt) - 1] == pytest.approx(1 - np.exp(-1), abs=0.03)


@pytest.mark.parametrize('scheme', [AntiWindup.CONDITIONAL, AntiWindup.BACK_CALCULATION])
def test_integrator_does_not_wind_up_at_saturation(scheme):
    limit = np.full(3, 1.0)
    pid = _pid(kp=0.5, ki=50.0, kd=0.0, anti_windup=scheme, tracking_time=0.01)
    free = _pid(kp=0.5, ki=50.0, kd=0.0, anti_windup=scheme)
    e = np.full(3, 1.0)
    for _ in range(2000):                  # 2 s of a constant error that saturates
        u = pid.update(e, np.zeros(3), 0.0, -limit, limit)
        free.update(e, np.zeros(3), 0.0, -np.inf * limit, np.inf * limit)
    np.testing.assert_allclose(u, limit)
    # The unbounded integrator grew to ki * e * t = 100; the saturated one stays at
    # the level that just saturates the output, u_sat - kp e = 0.5, plus one step
    # ki e dt (conditional) or the back-calculation equilibrium ki e T_t.
    assert np.all(free.integral > 90.0)
    excess = 50.0 * (1e-3 if scheme is AntiWindup.CONDITIONAL else 0.01)
    assert np.all(pid.integral <= 0.5 + excess + 1e-9)
    # When the error reverses, the output leaves saturation at once (no wind-down).
    u = pid.update(-e, np.zeros(3), 0.0, -limit, limit)
    assert np.all(u <= 0.5 + 1e-9)


def test_integral_limit_clamps():
    pid = _pid(ki=100.0, integral_limit=0.2)
    inf = np.full(3, np.inf)
    for _ in range(1000):
        pid.update(np.ones(3), np.zeros(3), 0.0, -inf, inf)
    np.testing.assert_allclose(pid.integral, 0.2)


def test_bad_parameters_raise():
    with pytest.raises(PidError):
        _pid(kp=-1.0)
    with pytest.raises(PidError):
        _pid(dt=0.0)
    with pytest.raises(PidError):
        _pid(kd=np.nan)
    with pytest.raises(PidError):
        _pid(derivative_filter_time=-0.1)
    with pytest.raises(ValueError):
        _pid(kp=[1.0, 2.0])               # wrong shape for 3 axes


def _segments(rng, steps, n):
    # Smooth random walks whose size changes every 50 steps: mostly saturating, with
    # stretches where no axis saturates (plain integration) and sign reversals.
    scale = np.repeat(rng.choice([1e-4, 2e-3, 1e-2], size=steps // 50 + 1), 50)[:steps]
    walk = np.cumsum(rng.normal(size=(steps, n)), axis=0) * 0.1
    walk += rng.normal(size=(steps, n)) * 0.3
    return walk * scale[:, None]


@pytest.mark.parametrize('rates', [True, False], ids=['rates', 'difference'])
@pytest.mark.parametrize('derivative_on', list(DerivativeOn))
@pytest.mark.parametrize('scheme', list(AntiWindup))
def test_compiled_step_matches_the_numpy_reference(scheme, derivative_on, rates):
    # control_kernel.pid_step, run by the controller's compiled cycle, against
    # Pid.update (numpy), step by step on the same inputs.
    rng = np.random.default_rng(11)
    n, steps = 8, 3000
    kw = {'n': n, 'dt': 1e-3, 'kp': rng.uniform(50.0, 150.0, n), 'ki': rng.uniform(0.0, 900.0, n),
          'kd': rng.uniform(0.5, 3.0, n), 'derivative_on': derivative_on,
          'derivative_filter_time': 0.002, 'anti_windup': scheme, 'tracking_time': 0.02,
          'integral_limit': 0.3}
    reference, compiled = Pid(**kw), Pid(**kw)
    errors = _segments(rng, steps, n)
    measurements = 1.0 + _segments(rng, steps, n)
    error_rates = np.gradient(errors, 1e-3, axis=0)
    measurement_rates = np.gradient(measurements, 1e-3, axis=0)
    biases = rng.uniform(-0.5, 0.5, size=(steps, n))
    centres = np.cumsum(rng.uniform(-0.05, 0.05, size=(steps, n)), axis=0)
    out, scratch = np.zeros(n), np.zeros(n)
    have_previous = False
    saturated = 0
    logs = np.zeros((2, steps, 3, n))
    for k in range(steps):
        e, y, bias = errors[k], measurements[k], biases[k]
        if k % 400 < 40:
            lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
        else:
            lower, upper = centres[k] - 0.2, centres[k] + 0.2
        expected = reference.update(
            e, y, bias, lower, upper, error_rate=error_rates[k] if rates else None,
            measurement_rate=measurement_rates[k] if rates else None)
        have_previous = ck.pid_step(
            compiled.gains, compiled.memory, compiled.settings, e, y, error_rates[k],
            measurement_rates[k], rates, have_previous, bias, lower, upper, out, scratch)
        assert have_previous == reference._have_previous
        logs[0, k] = expected, reference.integral, reference.derivative
        logs[1, k] = out, compiled.integral, compiled.derivative
        saturated += bool(np.any(scratch != out))
    for quantity in range(3):     # output, integral [output units]; derivative [error/s]
        np.testing.assert_allclose(logs[1, :, quantity], logs[0, :, quantity], rtol=1e-12,
                                   atol=1e-15 if quantity < 2 else 1e-12)
    # Both branches ran: saturated steps (anti-windup) and unsaturated ones.
    assert 0.2 * steps < saturated < 0.95 * steps
    assert np.any(np.abs(reference.integral) == 0.3)        # the integral limit was reached


def test_state_and_gains_are_views_of_the_kernel_arrays():
    pid = _pid(n=8, kp=np.arange(8.0), integral_limit=0.5)
    assert np.shares_memory(pid.integral, pid.memory[ck.INTEGRAL])
    assert np.shares_memory(pid.derivative, pid.memory[ck.DERIVATIVE])
    np.testing.assert_array_equal(pid.gains[ck.KP], np.arange(8.0))
    np.testing.assert_array_equal(pid.gains[ck.KI_DT], 10.0 * 1e-3)
    assert pid.settings[ck.PID_SIGN] == 1.0 and pid.settings[ck.PID_CONDITIONAL] == 0.0
    pid.reset(integral=np.full(8, 0.1))
    np.testing.assert_array_equal(pid.memory[ck.INTEGRAL], 0.1)
    measured = _pid(derivative_on=DerivativeOn.MEASUREMENT, anti_windup=AntiWindup.CONDITIONAL)
    assert measured.settings[ck.PID_SIGN] == -1.0
    assert measured.settings[ck.PID_CONDITIONAL] == 1.0
