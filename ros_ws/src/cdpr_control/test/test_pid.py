# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""Tests of the vectorised PID with anti-windup."""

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
