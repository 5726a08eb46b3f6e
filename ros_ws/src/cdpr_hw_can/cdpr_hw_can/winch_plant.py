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
A stand-in plant: eight independent winches, each pulled by a constant cable tension.

Same interface as ``cdpr_simulation.simulated_robot.SimulatedRobot`` for what the
simulated CAN drives use (``step``, ``time``, ``motor_angles``,
``motor_velocities``, ``cable_lengths``, ``tensions``), without the platform
dynamics.  Per winch, the drive-train equation of Eq. (60) solved for the
acceleration, with the cable tension f as a given load:

    I_m theta_dd = tau + r_w f - K_c sign(theta_d) - K_v theta_d

(theta_m = l / r_w, positive pays cable out: the tension pulls cable out).
Integrated on sub-steps (velocity by Euler, angle by the trapezoid rule).  Energy bookkeeping
(:attr:`WinchPlant.work_in`, :attr:`WinchPlant.dissipated`) lets tests check
the power balance.
"""

import numpy as np


class WinchPlantError(ValueError):
    """Bad plant parameters or step input."""


class WinchPlant:
    """Eight winches with constant cable tension loads (see the module docstring)."""

    def __init__(self, inertia, winch_radius, tension, coulomb=0.0, viscous=0.0,
                 initial_lengths=None, substeps=4):
        """
        Create the plant at rest.

        Parameters
        ----------
        inertia : array_like, shape (n,)
            I_m [kg m^2], > 0.
        winch_radius : array_like, shape (n,)
            r_w [m], > 0.
        tension : array_like, shape (n,)
            Constant cable tension f [N], >= 0.
        coulomb, viscous : array_like, shape (n,)
            K_c [N m] and K_v [N m s/rad], >= 0.
        initial_lengths : array_like, shape (n,), optional
            Initial cable lengths [m] (default 1 m).
        substeps : int
            Integration sub-steps per :meth:`step`.

        """
        self.inertia = np.asarray(inertia, dtype=float)
        n = self.inertia.shape[0]
        shape = self.inertia.shape
        self.winch_radius = np.broadcast_to(np.asarray(winch_radius, float), shape).copy()
        self.tension = np.broadcast_to(np.asarray(tension, float), shape).copy()
        self.coulomb = np.broadcast_to(np.asarray(coulomb, float), shape).copy()
        self.viscous = np.broadcast_to(np.asarray(viscous, float), shape).copy()
        lengths = np.ones(n) if initial_lengths is None else np.asarray(initial_lengths, float)
        for name, value, low in (('inertia', self.inertia, 0.0),
                                 ('winch_radius', self.winch_radius, 0.0),
                                 ('initial_lengths', lengths, 0.0)):
            if value.shape != (n,) or not np.all(np.isfinite(value)) or np.any(value <= low):
                raise WinchPlantError('%s must be %d finite numbers > %g' % (name, n, low))
        for name, value in (('tension', self.tension), ('coulomb', self.coulomb),
                            ('viscous', self.viscous)):
            if not np.all(np.isfinite(value)) or np.any(value < 0.0):
                raise WinchPlantError('%s must be finite and >= 0' % name)
        if int(substeps) < 1:
            raise WinchPlantError('substeps must be >= 1, got %r' % (substeps,))
        self.substeps = int(substeps)
        self._angle = lengths / self.winch_radius
        self._velocity = np.zeros(n)
        self._time = 0.0
        self.work_in = 0.0       # work of motor torque and cable tension [J]
        self.dissipated = 0.0    # work lost to friction [J]

    @property
    def time(self):
        """Return the simulated time [s]."""
        return self._time

    @property
    def motor_angles(self):
        """Return the winch angles theta_m = l / r_w [rad], shape (n,)."""
        return self._angle.copy()

    @property
    def motor_velocities(self):
        """Return the winch angular velocities [rad/s], shape (n,)."""
        return self._velocity.copy()

    @property
    def cable_lengths(self):
        """Return the cable lengths r_w theta_m [m], shape (n,)."""
        return self.winch_radius * self._angle

    @property
    def tensions(self):
        """Return the cable tensions [N], shape (n,)."""
        return self.tension.copy()

    def push(self, velocities):
        """Set the winch velocities [rad/s], shape (n,), as if pushed from outside (tests)."""
        velocities = np.asarray(velocities, dtype=float)
        if velocities.shape != self._velocity.shape or not np.all(np.isfinite(velocities)):
            raise WinchPlantError('velocities must be %d finite numbers [rad/s]'
                                  % self._velocity.shape[0])
        self._velocity = velocities.copy()

    def kinetic_energy(self):
        """Return the kinetic energy of the winches [J]."""
        return 0.5 * float(np.sum(self.inertia * self._velocity ** 2))

    def step(self, motor_torques, dt):
        """
        Advance by ``dt`` [s] with constant motor torques [N m], shape (n,).

        Raises
        ------
        WinchPlantError
            Non-finite torques, wrong shape or dt <= 0.

        """
        tau = np.asarray(motor_torques, dtype=float)
        if tau.shape != self._angle.shape or not np.all(np.isfinite(tau)):
            raise WinchPlantError('motor torques must be %d finite numbers [N m]'
                                  % self._angle.shape[0])
        if not dt > 0.0 or not np.isfinite(dt):
            raise WinchPlantError('dt must be finite and > 0 s, got %r' % (dt,))
        h = dt / self.substeps
        drive = tau + self.winch_radius * self.tension
        for _ in range(self.substeps):
            old = self._velocity
            direction = np.where(old != 0.0, np.sign(old), np.sign(drive))
            friction = self.coulomb * direction + self.viscous * old
            new = old + h * (drive - friction) / self.inertia
            # Coulomb friction holds a winch at rest, and cannot reverse its motion
            # within a sub-step, while the driving torque is below K_c (stiction).
            stuck = (np.abs(drive) <= self.coulomb) & (
                (old == 0.0) | (np.sign(new) != np.sign(old)))
            new = np.where(stuck, 0.0, new)
            mean = 0.5 * (old + new)
            self.work_in += float(np.sum(drive * mean * h))
            # Effective friction torque of the sub-step (stiction included), so that
            # work_in - dissipated equals the change of kinetic energy exactly.
            effective_friction = drive - self.inertia * (new - old) / h
            self.dissipated += float(np.sum(effective_friction * mean * h))
            self._angle = self._angle + h * mean
            self._velocity = new
        self._time += dt
