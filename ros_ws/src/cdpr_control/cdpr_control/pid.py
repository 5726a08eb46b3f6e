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
Vectorised PID over n axes on preallocated arrays, with saturation-aware anti-windup.

Per axis, with error e = r - y and a bias b (the feedforward):

    u = b + kp e + I + kd d,        u_sat = clip(u, lower, upper)

- D term: d is the first-order filtered derivative of e (``DerivativeOn.ERROR``) or
  of -y (``DerivativeOn.MEASUREMENT``): d += dt / (T_f + dt) (raw - d) (backward
  Euler of T_f d_dot + d = raw). The raw derivative is a supplied rate (exact, e.g.
  from the drive's velocity) or a backward difference.
- I term (kept in output units, so a gain change does not make it jump):
  ``CONDITIONAL``: I += ki e dt unless the output is saturated and e pushes further
  into saturation; ``BACK_CALCULATION``: I += (ki e + (u_sat - u) / T_t) dt, where
  the tracking term (u_sat - u) / T_t may bleed I down to zero but never drives it
  through zero: when the proportional term alone saturates the output, plain
  back-calculation would wind I up in the opposite direction (to u_sat - kp e) and
  kick the output to the other limit when the saturation ends.
  I is always clamped to +-integral_limit.

The bounds ``lower`` / ``upper`` are passed every cycle, so a torque-rate limit
(tighter bounds around the previous output) is seen by the anti-windup too.

:meth:`Pid.update` is the numpy implementation, and the reference of the compiled
step :func:`cdpr_control.control_kernel.pid_step` that the controller runs inside
its compiled cycle: the gains, the memory (I, d, previous signal) and the scalar
settings are kept in the kernel's layout (:attr:`Pid.gains`, :attr:`Pid.memory`,
:attr:`Pid.settings`), with ``kp``, ``kd``, ``integral_limit``, ``integral`` and
``derivative`` views of their rows. Both read the same arrays; the scalar settings
(filter gain, dt / T_t, derivative_on, anti_windup) are fixed at construction for
the compiled step.
"""

from cdpr_control import control_kernel as ck
from cdpr_control.controller_config import AntiWindup, DerivativeOn
from cdpr_kinematics.jit import kernel_array
import numpy as np


class PidError(ValueError):
    """Invalid PID parameters or inputs of the wrong shape."""


class Pid:
    """
    PID controller for ``n`` axes.

    Parameters
    ----------
    n : int
        Number of axes.
    dt : float
        Sample period [s].
    kp, ki, kd : float or array_like, shape (n,)
        Gains (output per error, per error*s, per error/s).
    derivative_on : DerivativeOn
        Differentiate the error or the measurement.
    derivative_filter_time : float
        T_f [s], 0 = unfiltered.
    anti_windup : AntiWindup
        Anti-windup scheme.
    tracking_time : float
        T_t of back-calculation [s].
    integral_limit : float or array_like, shape (n,)
        Bound of |I| [output units].

    Attributes
    ----------
    gains : ndarray, shape (4, n)
        Rows kp, ki dt, kd, integral_limit (``control_kernel.KP`` ...).
    memory : ndarray, shape (3, n)
        Rows I, d and the previous differentiated signal (``control_kernel.INTEGRAL``
        ...); ``integral`` and ``derivative`` are views of the first two.
    settings : ndarray, shape (5,)
        dt / (T_f + dt), dt, dt / T_t, +1 / -1 (derivative of the error / of -y),
        1.0 for conditional integration (``control_kernel.PID_ALPHA`` ...).

    """

    def __init__(self, n, dt, kp, ki, kd, derivative_on=DerivativeOn.ERROR,
                 derivative_filter_time=0.0, anti_windup=AntiWindup.BACK_CALCULATION,
                 tracking_time=0.02, integral_limit=np.inf):
        """Validate the parameters and allocate the state."""
        self.n = int(n)
        if self.n < 1:
            raise PidError('n must be >= 1, got %r' % n)
        self.dt = float(dt)
        if not np.isfinite(self.dt) or self.dt <= 0.0:
            raise PidError('dt must be finite and > 0 s, got %r' % dt)
        kp = self._gain('kp', kp)
        self.ki = self._gain('ki', ki)
        kd = self._gain('kd', kd)
        integral_limit = self._gain('integral_limit', integral_limit, allow_inf=True)
        self.derivative_on = DerivativeOn(derivative_on)
        self.anti_windup = AntiWindup(anti_windup)
        tf = float(derivative_filter_time)
        tt = float(tracking_time)
        if not np.isfinite(tf) or tf < 0.0:
            raise PidError('derivative_filter_time must be finite and >= 0 s, got %r' % tf)
        if not np.isfinite(tt) or tt <= 0.0:
            raise PidError('tracking_time must be finite and > 0 s, got %r' % tt)
        self._alpha = self.dt / (tf + self.dt)
        self._inv_tt = 1.0 / tt
        # Gains, memory and settings in the layout of the compiled step.
        self.gains = kernel_array(np.zeros((ck.GAIN_ROWS, self.n)))
        self.gains[ck.KP] = kp
        self.gains[ck.KI_DT] = self.ki * self.dt
        self.gains[ck.KD] = kd
        self.gains[ck.INTEGRAL_LIMIT] = integral_limit
        self.kp = self.gains[ck.KP]
        self.kd = self.gains[ck.KD]
        self.integral_limit = self.gains[ck.INTEGRAL_LIMIT]
        self._ki_dt = self.gains[ck.KI_DT]
        self.memory = kernel_array(np.zeros((ck.MEMORY_ROWS, self.n)))
        self.integral = self.memory[ck.INTEGRAL]
        self.derivative = self.memory[ck.DERIVATIVE]
        self._previous = self.memory[ck.PREVIOUS]
        self.settings = kernel_array(np.zeros(ck.PID_SETTINGS))
        self.settings[ck.PID_ALPHA] = self._alpha
        self.settings[ck.PID_DT] = self.dt
        self.settings[ck.PID_TRACKING] = self._inv_tt * self.dt
        self.settings[ck.PID_SIGN] = 1.0 if self.derivative_on is DerivativeOn.ERROR else -1.0
        self.settings[ck.PID_CONDITIONAL] = float(self.anti_windup is AntiWindup.CONDITIONAL)
        self._have_previous = False
        self._u = np.zeros(self.n)
        self._tmp = np.zeros(self.n)
        self._mask = np.zeros(self.n, dtype=bool)
        self._mask2 = np.zeros(self.n, dtype=bool)
        self._bleed = np.zeros(self.n)
        self._step = np.zeros(self.n)

    def _gain(self, name, value, allow_inf=False):
        arr = np.array(np.broadcast_to(np.asarray(value, dtype=float), (self.n,)))
        ok = np.all(arr >= 0.0) and (np.all(np.isfinite(arr)) or (
            allow_inf and not np.any(np.isnan(arr))))
        if not ok:
            raise PidError('%s must be finite and >= 0, got %r' % (name, value))
        return arr

    def reset(self, integral=None):
        """Clear the derivative memory and set the integral term (default 0)."""
        self.integral[:] = 0.0 if integral is None else integral
        self.derivative[:] = 0.0
        self._have_previous = False

    def update(self, error, measurement, bias, lower, upper, error_rate=None,
               measurement_rate=None, out=None):
        """
        Run one PID step (numpy; the reference of ``control_kernel.pid_step``).

        Parameters
        ----------
        error : ndarray, shape (n,)
            e = reference - measurement.
        measurement : ndarray, shape (n,)
            y (used by a derivative on measurement without a measured rate).
        bias : ndarray, shape (n,) or float
            Feedforward added before saturation.
        lower, upper : ndarray, shape (n,) or float
            Saturation bounds of this cycle.
        error_rate, measurement_rate : ndarray, shape (n,), optional
            de/dt and dy/dt if known (else a backward difference).
        out : ndarray, shape (n,), optional
            Output buffer (a preallocated one is used otherwise).

        Returns
        -------
        ndarray, shape (n,)
            Saturated output u_sat (``out`` or an internal buffer reused next cycle).

        """
        u = self._u if out is None else out
        tmp = self._tmp
        # Raw derivative of e (or of -y): the supplied rate, else a backward difference.
        if self.derivative_on is DerivativeOn.ERROR:
            signal, rate, sign = error, error_rate, 1.0
        else:
            signal, rate, sign = measurement, measurement_rate, -1.0
        if rate is not None:
            if sign > 0.0:
                np.subtract(rate, self.derivative, out=tmp)
            else:
                np.add(rate, self.derivative, out=tmp)
                np.negative(tmp, out=tmp)
            self._have_previous = False
        else:
            if self._have_previous:
                np.subtract(signal, self._previous, out=tmp)
                tmp *= sign / self.dt
            else:
                tmp[:] = 0.0
            self._previous[:] = signal
            self._have_previous = True
            tmp -= self.derivative
        # First-order filter, backward Euler: d += alpha (raw - d).
        tmp *= self._alpha
        self.derivative += tmp
        # Unsaturated output u = b + kp e + I + kd d.
        np.multiply(self.kp, error, out=u)
        u += self.integral
        np.multiply(self.kd, self.derivative, out=tmp)
        u += tmp
        u += bias
        np.clip(u, lower, upper, out=tmp)            # u_sat
        step = self._step
        np.multiply(self._ki_dt, error, out=step)    # ki e dt
        np.not_equal(tmp, u, out=self._mask)
        if not self._mask.any():
            # Not saturated: plain integration.
            self.integral += step
        elif self.anti_windup is AntiWindup.CONDITIONAL:
            # Saturated: no integration on the axes pushed further into saturation.
            np.greater(u, upper, out=self._mask)
            np.greater(error, 0.0, out=self._mask2)
            self._mask &= self._mask2
            step[self._mask] = 0.0
            np.less(u, lower, out=self._mask)
            np.less(error, 0.0, out=self._mask2)
            self._mask &= self._mask2
            step[self._mask] = 0.0
            self.integral += step
        else:
            np.subtract(tmp, u, out=u)                 # u_sat - u
            u *= self._inv_tt * self.dt                # tracking correction c
            integral = self.integral
            integral += step                           # I + ki e dt
            np.copyto(self._bleed, integral)
            integral += u                              # + c
            # The correction bleeds I towards zero but never through it.
            np.multiply(self._bleed, integral, out=self._bleed)
            np.less(self._bleed, 0.0, out=self._mask)
            np.not_equal(u, 0.0, out=self._mask2)
            self._mask &= self._mask2
            integral[self._mask] = 0.0
        u[:] = tmp
        np.clip(self.integral, -self.integral_limit, self.integral_limit, out=self.integral)
        return u
