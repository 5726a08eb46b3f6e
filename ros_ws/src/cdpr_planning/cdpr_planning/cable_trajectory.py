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
Sampling of a pose trajectory at the control rate into cable-space references.

For every sample k (t_k = k / rate):

- cable lengths l = IK(q) (Eq. 9), rates l_dot = J X_dot and accelerations
  l_ddot = J X_ddot + J_dot X_dot, from the model library;
- the platform wrench w = M X_ddot + c + G (Eq. 56-58) and the feedforward cable
  tensions f_ff solving -J^T f = w within [f_min, f_max], closest to a reference
  pretension (tension distribution of the model library; note the physical sign,
  printed Eq. 55 has +J^T f).

All model calls are vectorised over the samples (the null-space tension
distribution too); samples where J^T is rank deficient fall back to the model's LP
method one by one.
"""

import dataclasses
import math

from cdpr_kinematics import dynamics, inverse_kinematics, jacobian, tension_distribution
from cdpr_planning.pose_trajectory import TrajectoryError
import numpy as np

CONTROL_RATE = 1000.0  # Hz
N_CABLES = 8


class CableTrajectoryError(TrajectoryError):
    """A cable trajectory has inconsistent shapes, non-finite values or a bad time base."""


@dataclasses.dataclass(frozen=True, eq=False)
class CableTrajectory:
    """
    A motion sampled at a fixed rate, in task space and in cable space.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s], t_k = k / rate.
    q, qd, qdd : ndarray, shape (N, 5)
        Pose [m, m, m, rad, rad], rate and acceleration.
    lengths, velocities, accelerations : ndarray, shape (N, 8)
        Actuated cable lengths [m], rates [m/s], accelerations [m/s^2]
        (order of ``names.JOINT_NAMES``).
    tensions : ndarray, shape (N, 8)
        Feedforward actuated cable tensions f_c [N] (pairs summed, Eq. 33).
    tension_feasible : ndarray of bool, shape (N,)
        Whether the tension distribution found f_ff within [f_min, f_max].
    tension_margin : ndarray, shape (N,)
        Smallest distance of f_ff to a tension bound [N] (negative = violated).
    rate : float
        Sample rate [Hz].
    name : str
        Name of the source trajectory.

    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    lengths: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    tensions: np.ndarray
    tension_feasible: np.ndarray
    tension_margin: np.ndarray
    rate: float = CONTROL_RATE
    name: str = 'trajectory'

    def __post_init__(self):
        """Validate shapes, finiteness and the uniform time base; freeze the arrays."""
        rate = float(self.rate)
        if not math.isfinite(rate) or rate <= 0.0:
            raise CableTrajectoryError('rate must be finite and > 0 Hz, got %r' % self.rate)
        t = np.asarray(self.t, dtype=float)
        n = t.shape[0] if t.ndim == 1 else -1
        if n < 1:
            raise CableTrajectoryError('t must have shape (N,), N >= 1, got %s' % (t.shape,))
        shapes = {'q': (n, 5), 'qd': (n, 5), 'qdd': (n, 5), 'lengths': (n, N_CABLES),
                  'velocities': (n, N_CABLES), 'accelerations': (n, N_CABLES),
                  'tensions': (n, N_CABLES), 'tension_margin': (n,)}
        for field, shape in shapes.items():
            arr = np.array(getattr(self, field), dtype=float)
            if arr.shape != shape:
                raise CableTrajectoryError('%s must have shape %s, got %s'
                                           % (field, shape, arr.shape))
            if field != 'tension_margin' and not np.all(np.isfinite(arr)):
                raise CableTrajectoryError('%s contains non-finite values' % field)
            arr.setflags(write=False)
            object.__setattr__(self, field, arr)
        feasible = np.array(self.tension_feasible, dtype=bool)
        if feasible.shape != (n,):
            raise CableTrajectoryError('tension_feasible must have shape (%d,)' % n)
        feasible.setflags(write=False)
        object.__setattr__(self, 'tension_feasible', feasible)
        expected = np.arange(n) / rate
        if not np.all(np.isfinite(t)) or np.max(np.abs(t - expected)) > 1e-3 / rate:
            raise CableTrajectoryError('t must be k / rate (uniform at %g Hz from 0 s)' % rate)
        t = t.copy()
        t.setflags(write=False)
        object.__setattr__(self, 't', t)
        object.__setattr__(self, 'rate', rate)

    def __len__(self):
        """Return the number of samples N."""
        return self.t.shape[0]

    @property
    def duration(self):
        """Time of the last sample [s]."""
        return float(self.t[-1])

    @property
    def period(self):
        """Sample period [s]."""
        return 1.0 / self.rate


def feedforward_tensions(q, qd, qdd, params, f_ref=None):
    """
    Feedforward actuated tensions for poses, rates and accelerations.

    Parameters
    ----------
    q, qd, qdd : array_like, shape (N, 5)
        Pose [m, m, m, rad, rad], rate, acceleration.
    params : RobotParams
        Model parameters (f_min, f_max used as bounds).
    f_ref : array_like, shape (8,), optional
        Reference pretension [N] the solution is closest to (library default if None).

    Returns
    -------
    tensions : ndarray, shape (N, 8)
        f_c [N] solving -J^T f_c = M X_ddot + c + G (Eq. 55 with the physical sign).
    feasible : ndarray of bool, shape (N,)
    margin : ndarray, shape (N,)
        Distance to the nearest tension bound [N].

    """
    q = np.asarray(q, dtype=float).reshape(-1, 5)
    qd = np.asarray(qd, dtype=float).reshape(-1, 5)
    qdd = np.asarray(qdd, dtype=float).reshape(-1, 5)
    jac = jacobian.jacobian(q, params)                            # (N, 8, 7), Eq. (32)
    wrench = dynamics.platform_wrench(q, qd, qdd, params)         # (N, 7), Eq. (56-58)
    # Rank-deficient samples (singular J^T) take the general LP method, one by one.
    return tension_distribution.distribute_tensions_batch(
        jac, wrench, params.f_min, params.f_max, f_ref=f_ref)


def sample_cable_trajectory(trajectory, params, rate=CONTROL_RATE, f_ref=None):
    """
    Sample a pose trajectory at ``rate`` into a :class:`CableTrajectory`.

    Parameters
    ----------
    trajectory : PoseTrajectory
        Source motion.
    params : RobotParams
        Model parameters.
    rate : float
        Sample rate [Hz] (control rate, 1 kHz).
    f_ref : array_like, shape (8,), optional
        Reference pretension of the tension distribution [N].

    Returns
    -------
    CableTrajectory
        Samples at t_k = k / rate, k = 0 .. ceil(duration * rate).

    """
    rate = float(rate)
    if not math.isfinite(rate) or rate <= 0.0:
        raise CableTrajectoryError('rate must be finite and > 0 Hz, got %r' % rate)
    n = int(math.ceil(trajectory.duration * rate - 1e-9)) + 1
    t = np.arange(n) / rate
    q, qd, qdd = trajectory.evaluate(t)
    lengths = inverse_kinematics.cable_lengths(q, params)                  # Eq. (9)
    velocities = inverse_kinematics.cable_velocities(q, qd, params)
    accelerations = inverse_kinematics.cable_accelerations(q, qd, qdd, params)
    tensions, feasible, margin = feedforward_tensions(q, qd, qdd, params, f_ref)
    return CableTrajectory(t=t, q=q, qd=qd, qdd=qdd, lengths=lengths, velocities=velocities,
                           accelerations=accelerations, tensions=tensions,
                           tension_feasible=feasible, tension_margin=margin, rate=rate,
                           name=trajectory.name)
