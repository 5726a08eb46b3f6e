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
Forward kinematics of a stream of cable lengths, warm-started from the last pose.

The closed form (:func:`cdpr_kinematics.forward_kinematics.forward_kinematics`,
Eq. 10-23, with Gauss-Newton refinement) solves every sample from scratch; at a
control rate consecutive poses differ by well under a millimetre, so a few
Gauss-Newton steps from the previous pose (the compiled kernel
:func:`cdpr_kinematics.fk_refinement.gauss_newton`, least squares on all 8
lengths of Eq. 9, the pose columns of the Jacobian of Eq. 32) give the same
pose for a fraction of the cost. The tracker falls back to the closed form

- at the first sample (and after :meth:`FkTracker.reset`);
- when Gauss-Newton does not converge within ``max_iterations`` accepted steps;
- when the result is not finite, leaves the plausible branch (0 < theta < pi,
  |psi| < pi/2, as the closed form ranks them), or its residual RMS exceeds
  ``rms_limit`` (a jump of the lengths the last pose cannot follow).

Both paths minimise the same cost from nearby starting points and stop on the
same criterion (an accepted step below 1e-6), so they agree to ~1e-9 m or
better; on exact lengths the warm start converges quadratically to the exact
pose. The cable constants are ``fk_refinement.cable_rows(params)``, passed to
the kernel as an opaque array (calibrated parameters may add columns).
"""

import math

from cdpr_kinematics.fk_refinement import cable_rows, gauss_newton
from cdpr_kinematics.forward_kinematics import forward_kinematics
from cdpr_kinematics.jit import kernel_array, loop_kernel
from cdpr_kinematics.validation import integer, real
import numpy as np

__all__ = ['FkTracker']


@loop_kernel
def _track(pose, lengths, rows, max_iterations, rms_limit, out):
    """
    Warm-started Gauss-Newton from ``pose``; on success ``pose`` and ``out`` get the result.

    Returns the RMS of the residual [m], or -1.0 if the closed form is needed (not
    converged, not finite, implausible branch, residual above ``rms_limit``).
    """
    q, _, cost, iterations = gauss_newton(pose, lengths, rows, max_iterations)
    rms = math.sqrt(cost / 8.0)
    psi, theta = q[3], q[4]
    if iterations < max_iterations and rms <= rms_limit and 0.0 < theta < math.pi \
            and abs(psi) < 0.5 * math.pi:
        for j in range(5):
            pose[j] = q[j]
            out[j] = q[j]
        return rms
    return -1.0


class FkTracker:
    """
    Warm-started forward kinematics (see the module docstring).

    Parameters
    ----------
    params : RobotParams
        Robot parameters of the model.
    max_iterations : int
        Gauss-Newton steps allowed per sample before falling back (>= 1).
    rms_limit : float
        Residual RMS [m] above which the closed form is asked instead (> 0).

    Attributes
    ----------
    closed_form_calls : int
        Samples solved by the closed form (first sample and fallbacks).
    tracked_calls : int
        Samples solved by the warm-started Gauss-Newton alone.

    """

    def __init__(self, params, max_iterations=6, rms_limit=0.01):
        self._params = params
        self._rows = cable_rows(params)
        self._max_iterations = integer('max_iterations', max_iterations, low=1, high=100)
        self._rms_limit = real('rms_limit', rms_limit, low=0.0, low_open=True)
        self._pose = None
        self.closed_form_calls = 0
        self.tracked_calls = 0

    def reset(self):
        """Forget the last pose: the next sample is solved by the closed form."""
        self._pose = None

    def update(self, lengths):
        """
        Return the pose of one sample of cable lengths.

        Parameters
        ----------
        lengths : ndarray, shape (8,)
            Actuated cable lengths [m] (names.JOINT_NAMES order).

        Returns
        -------
        pose : ndarray, shape (5,)
            (x, y, z, psi, theta) [m, m, m, rad, rad] (psi in (-pi/2, pi/2)).
        rms : float
            RMS of the length residual [m].

        Raises
        ------
        NoRealSolutionError
            The closed form was needed and the lengths admit no real pose.

        """
        out = np.empty(5)
        return out, self.update_into(kernel_array(lengths), out)

    def update_into(self, lengths, out):
        """
        Write the pose of one sample into ``out``; return the residual RMS [m].

        Parameters
        ----------
        lengths : ndarray, shape (8,)
            Float64 C-ordered cable lengths [m].
        out : ndarray, shape (5,)
            Float64 output row (e.g. a row of a log).

        Raises
        ------
        NoRealSolutionError
            As :meth:`update`.

        """
        if self._pose is not None:
            rms = _track(self._pose, lengths, self._rows, self._max_iterations,
                         self._rms_limit, out)
            if rms >= 0.0:
                self.tracked_calls += 1
                return rms
        self._pose = None
        result = forward_kinematics(lengths, self._params)
        self._pose = kernel_array(result.pose)
        out[:] = result.pose
        self.closed_form_calls += 1
        return float(result.rms)

    def warm_up(self, lengths):
        """Run the compiled path once on ``lengths`` (compiles it, or loads the cache)."""
        pose = np.zeros(5)
        saved = self._pose
        self.update_into(kernel_array(lengths), pose)
        if self._pose is not None:
            _track(self._pose.copy(), kernel_array(lengths), self._rows, self._max_iterations,
                   self._rms_limit, np.empty(5))
        self._pose = saved
        self.closed_form_calls = self.tracked_calls = 0
