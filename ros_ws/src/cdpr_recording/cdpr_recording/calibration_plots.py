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
Figures of the self-calibration report (matplotlib, Agg backend).

- ``calibration_residuals.png`` (every case): RMS per cable of the length
  residual with the nominal and with the identified parameters [um], and the
  singular values of the reduced identification Jacobian with the threshold.
- ``calibration_truth.png`` (a simulation, whose recording holds the truth):
  identified minus true per parameter [mm], against the truth and against its
  projection onto the identifiable subspace, with the 1-sigma bars of the fit.
"""

import pathlib

from cdpr_common import names
import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_calibration(result, out_dir, comparison=None):
    """
    Write the calibration figures; return their paths.

    Parameters
    ----------
    result : cdpr_kinematics.calibration.CalibrationResult
        The identification.
    out_dir : str or pathlib.Path
        Folder (created if needed).
    comparison : dict, optional
        :func:`cdpr_kinematics.calibration.truth_comparison` of a simulation.

    Returns
    -------
    list of pathlib.Path

    """
    from cdpr_kinematics.calibration import PARAMETER_NAMES
    plt = _pyplot()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    figure, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    x = np.arange(8)
    before = result.rms_per_cable(result.residual_before) * 1e6
    after = result.rms_per_cable(result.residual_after) * 1e6
    axes[0].bar(x - 0.2, before, 0.4, label='nominal')
    axes[0].bar(x + 0.2, after, 0.4, label='calibrated')
    axes[0].set_xticks(x, names.JOINT_NAMES, rotation=30)
    axes[0].set_ylabel('length residual RMS [um]')
    axes[0].set_title('residual per cable (%d samples)' % len(result.poses))
    axes[0].legend()
    s = result.singular_values
    axes[1].semilogy(np.arange(1, len(s) + 1), np.maximum(s, 1e-17), 'o-', ms=3)
    axes[1].axhline(result.threshold, color='r', ls='--',
                    label='threshold %.3g (%d identifiable)' % (result.threshold, result.rank))
    axes[1].set_xlabel('index')
    axes[1].set_ylabel('singular value of J_red [m/m]')
    axes[1].set_title('identifiability (condition %.1f)' % result.condition)
    axes[1].legend()
    figure.tight_layout()
    path = out / 'calibration_residuals.png'
    figure.savefig(path, dpi=110)
    plt.close(figure)
    paths.append(path)
    if comparison is not None:
        figure, axis = plt.subplots(figsize=(14, 4.5))
        k = np.arange(len(PARAMETER_NAMES))
        axis.plot(k, comparison['error'] * 1e3, 'o', ms=3, label='identified - true')
        axis.errorbar(k, comparison['error_projected'] * 1e3, yerr=result.parameter_std * 1e3,
                      fmt='s', ms=3, label='identifiable part of identified - true (1 sigma)')
        axis.axhline(0.2, color='r', ls=':')
        axis.axhline(-0.2, color='r', ls=':', label='+-0.2 mm')
        for edge in (23.5, 47.5):
            axis.axvline(edge, color='k', lw=0.5)
        axis.set_xticks([12, 36, 52], ['Da (8 x 3)', 'Db (8 x 3)', 'delta (8)'])
        axis.set_ylabel('[mm]')
        axis.set_title('identified minus true: max %.3f mm, identifiable part %.3f mm'
                       % (comparison['max_error'] * 1e3,
                          comparison['max_error_projected'] * 1e3))
        axis.legend(fontsize=8)
        figure.tight_layout()
        path = out / 'calibration_truth.png'
        figure.savefig(path, dpi=110)
        plt.close(figure)
        paths.append(path)
    return paths
