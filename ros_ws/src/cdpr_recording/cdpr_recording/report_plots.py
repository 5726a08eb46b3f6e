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
Figures of a recording (like the paper's Figs. 8-10) and the comparison of runs.

:func:`plot_report` draws the cable lengths and their errors (Fig. 8), the FK
trajectory and the Cartesian error (Fig. 9), the end-effector angle and its
error (Fig. 10) and the cable tensions over the motion, from the metrics of
:mod:`cdpr_recording.report_metrics`; :func:`plot_comparison` the TRUE errors of
several offline runs on one figure. mm and degrees on the axes.
"""

import pathlib

from cdpr_common import names
from cdpr_recording.recording_reader import ReportError
from cdpr_recording.report_metrics import (desired_lengths, in_window, motion_window,
                                           rotation_error, tension_series, true_errors)
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

__all__ = ['COMPARISON_FIGURE', 'FIGURE_NAMES', 'plot_comparison', 'plot_report']

#: File names of the figures.
FIGURE_NAMES = ('fig8_cable_lengths.png', 'fig9_cartesian.png', 'fig10_rotation.png',
                'tensions.png')

#: File name of the comparison figure (:func:`plot_comparison`).
COMPARISON_FIGURE = 'fig_compare_true_error.png'


def _figure(rows, height=6.5):
    figure = Figure(figsize=(9.0, height), dpi=110, constrained_layout=True)
    FigureCanvasAgg(figure)
    return figure


def _save(figure, path):
    figure.savefig(str(path))
    return path


def plot_report(rec, out_dir, params=None):
    """
    Write the figures of a recording as PNG files into ``out_dir``.

    fig8_cable_lengths.png (a: desired lengths of the 8 cables; b: their errors),
    fig9_cartesian.png (a: desired vs FK trajectory in 3-D; b: the error),
    fig10_rotation.png (a: desired vs measured phi; b: the error),
    tensions.png (actuated tensions with the bounds, if any tensions are known).

    Returns
    -------
    list of pathlib.Path
        The files written (figures without data are skipped).

    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    window = motion_window(rec)
    t0 = window[2]
    written = []
    inside = in_window(rec.joint_t, window)
    t = rec.joint_t[inside]
    desired = desired_lengths(rec, t)
    if desired is not None and len(t):
        figure = _figure(2)
        top, bottom = figure.subplots(2, 1, sharex=True)
        error = (rec.joint_position[inside] - desired) * 1e3
        for k, name in enumerate(names.JOINT_NAMES):
            top.plot(t - t0, desired[:, k], label=name, linewidth=1.2)
            bottom.plot(t - t0, error[:, k], label=name, linewidth=0.9)
        top.set_ylabel('desired cable length [m]')
        top.set_title('(a) desired cable lengths (IK of the trajectory)')
        top.legend(ncol=4, fontsize=8, loc='best')
        bottom.set_ylabel('length error [mm]')
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_title('(b) cable-length error, measured - desired (max |e| = %.3f mm)'
                         % np.max(np.abs(error)))
        bottom.axhline(0.0, color='black', linewidth=0.5)
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
        written.append(_save(figure, out_dir / FIGURE_NAMES[0]))
    pose_in = in_window(rec.pose_t, window) if len(rec.pose_t) else np.zeros(0, dtype=bool)
    if len(rec.desired_t) and np.any(pose_in):
        tp = rec.pose_t[pose_in]
        ref = np.stack([np.interp(tp, rec.desired_t, rec.desired_pose[:, k])
                        for k in range(3)], axis=-1)
        fk = rec.pose[pose_in, :3]
        figure = Figure(figsize=(9.0, 8.0), dpi=110, constrained_layout=True)
        FigureCanvasAgg(figure)
        grid = figure.add_gridspec(2, 1, height_ratios=(1.3, 1.0))
        axis3d = figure.add_subplot(grid[0], projection='3d')
        desired_in = in_window(rec.desired_t, window)
        axis3d.plot(rec.desired_pose[desired_in, 0] * 1e3, rec.desired_pose[desired_in, 1] * 1e3,
                    rec.desired_pose[desired_in, 2] * 1e3, label='desired', linewidth=2.0)
        axis3d.plot(fk[:, 0] * 1e3, fk[:, 1] * 1e3, fk[:, 2] * 1e3, '--',
                    label='forward kinematics of the measured lengths', linewidth=1.2)
        axis3d.set_xlabel('x [mm]')
        axis3d.set_ylabel('y [mm]')
        axis3d.set_zlabel('z [mm]')
        axis3d.set_title('(a) desired and calculated (FK) trajectory of P')
        axis3d.legend(fontsize=8, loc='upper left')
        bottom = figure.add_subplot(grid[1])
        error = (fk - ref) * 1e3
        for k, label in enumerate(('x', 'y', 'z')):
            bottom.plot(tp - t0, error[:, k], label='e_%s' % label, linewidth=0.9)
        distance = np.linalg.norm(error, axis=-1)
        bottom.plot(tp - t0, distance, color='black', label='|e|', linewidth=1.2)
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_ylabel('position error [mm]')
        bottom.set_title('(b) Cartesian error FK - desired (mean %.3f mm, max %.3f mm)'
                         % (np.mean(distance), np.max(distance)))
        bottom.grid(True, alpha=0.3)
        bottom.legend(ncol=4, fontsize=8)
        written.append(_save(figure, out_dir / FIGURE_NAMES[1]))
    rotation = rotation_error(rec, window)
    if rotation is not None and len(rotation[0]):
        tr, measured, desired_phi, error = rotation
        figure = _figure(2)
        top, bottom = figure.subplots(2, 1, sharex=True)
        top.plot(tr - t0, np.degrees(desired_phi), label='desired (Eq. 6)', linewidth=2.0)
        top.plot(tr - t0, np.degrees(measured), '--', label='measured (IMU)', linewidth=1.0)
        top.set_ylabel('end-effector angle phi [deg]')
        top.set_title('(a) rotation angle of the end-effector')
        top.legend(fontsize=8)
        bottom.plot(tr - t0, np.degrees(error), linewidth=0.9)
        bottom.axhline(0.0, color='black', linewidth=0.5)
        bottom.set_xlabel('time since trajectory start [s]')
        bottom.set_ylabel('rotation error [deg]')
        bottom.set_title('(b) rotation error, measured - desired (min %.2f, max %.2f, '
                         'mean %.2f deg)' % (np.degrees(np.min(error)),
                                             np.degrees(np.max(error)),
                                             np.degrees(np.mean(error))))
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
        written.append(_save(figure, out_dir / FIGURE_NAMES[2]))
    tensions = tension_series(rec, window, params)
    if tensions is not None and len(tensions[0]):
        tt, actuated, _, source = tensions
        figure = _figure(1, height=4.5)
        axis = figure.subplots(1, 1)
        planned = None
        if rec.trajectory_start is not None and len(rec.trajectory_efforts):
            times = rec.trajectory_start + rec.trajectory_t
            planned = np.stack([np.interp(tt, times, rec.trajectory_efforts[:, k])
                                for k in range(8)], axis=-1)
        for k, name in enumerate(names.JOINT_NAMES):
            line = axis.plot(tt - t0, actuated[:, k], label=name, linewidth=1.0)[0]
            if planned is not None:
                axis.plot(tt - t0, planned[:, k], ':', color=line.get_color(), linewidth=1.0,
                          label='feedforward (planned), dotted' if k == 0 else None)
        top = float(np.nanmax(actuated)) if planned is None else float(
            max(np.nanmax(actuated), np.nanmax(planned)))
        low = min(0.0, float(np.nanmin(actuated)))
        axis.set_ylim(low - 0.5, 1.15 * top + 0.5)
        if params is not None:
            f_min, f_max = float(np.min(params.f_min)), float(np.max(params.f_max))
            axis.axhline(f_min, color='red', linestyle='-.', label='f_min = %g N' % f_min)
            if f_max <= 1.15 * top + 0.5:
                axis.axhline(f_max, color='red', linestyle='--', label='f_max = %g N' % f_max)
            else:
                axis.text(0.01, 0.97, 'f_max = %g N (above the plot)' % f_max,
                          transform=axis.transAxes, fontsize=8, va='top', color='red')
        axis.set_xlabel('time since trajectory start [s]')
        axis.set_ylabel('actuated cable tension f_c [N]')
        axis.set_title('cable tensions (%s; pairs summed, Eq. 33)' % source)
        axis.grid(True, alpha=0.3)
        axis.legend(ncol=4, fontsize=8, loc='upper right')
        written.append(_save(figure, out_dir / FIGURE_NAMES[3]))
    return written


def plot_comparison(recordings, labels, path):
    """
    Draw the true Cartesian and rotation errors of several runs on the same axes.

    As Figs. 9(b) and 10(b) (:func:`plot_report`), but with the plant's TRUE pose
    instead of FK and IMU: (a) |p_true - p_ref|, (b) its components, (c)
    phi_true - phi_ref, one colour per run (e.g. before and after calibration).

    Parameters
    ----------
    recordings : sequence of Recording
        Offline recordings (``cdpr sim``).
    labels : sequence of str
        Legend label per recording.
    path : str or pathlib.Path
        PNG file to write.

    Returns
    -------
    path : pathlib.Path
        The file written.
    stats : list of dict
        Per recording: ``label``, ``position_error_max_m``,
        ``position_error_mean_m``, ``phi_error_max_abs_rad``.

    """
    if len(recordings) != len(labels):
        raise ReportError('plot_comparison: %d recordings but %d labels'
                          % (len(recordings), len(labels)))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure = Figure(figsize=(9.0, 9.0), dpi=110, constrained_layout=True)
    FigureCanvasAgg(figure)
    top, middle, bottom = figure.subplots(3, 1, sharex=True)
    stats = []
    colours = ['C0', 'C3', 'C2', 'C1', 'C4', 'C5']
    for n, (rec, label) in enumerate(zip(recordings, labels)):
        t, position, phi = true_errors(rec)
        colour = colours[n % len(colours)]
        distance = np.linalg.norm(position, axis=-1) * 1e3
        stats.append({'label': label, 'position_error_max_m': float(np.max(distance) * 1e-3),
                      'position_error_mean_m': float(np.mean(distance) * 1e-3),
                      'phi_error_max_abs_rad': float(np.max(np.abs(phi)))})
        top.plot(t, distance, color=colour, linewidth=1.2,
                 label='%s (mean %.3f mm, max %.3f mm)' % (label, np.mean(distance),
                                                           np.max(distance)))
        for k, (axis_name, style) in enumerate((('x', '-'), ('y', '--'), ('z', ':'))):
            middle.plot(t, position[:, k] * 1e3, style, color=colour, linewidth=0.9,
                        label='%s e_%s' % (label, axis_name))
        bottom.plot(t, np.degrees(phi), color=colour, linewidth=0.9,
                    label='%s (max |e| %.3f deg)' % (label, np.degrees(np.max(np.abs(phi)))))
    top.set_ylabel('|p_true - p_ref| [mm]')
    top.set_title('(a) true Cartesian position error of P')
    middle.set_ylabel('position error [mm]')
    middle.set_title('(b) its components (solid x, dashed y, dotted z)')
    bottom.set_ylabel('rotation error [deg]')
    bottom.set_xlabel('time since trajectory start [s]')
    bottom.set_title('(c) true end-effector angle error phi_true - phi_ref (Eq. 6)')
    for axis in (top, middle, bottom):
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7, ncol=2 if axis is middle else 1, loc='upper right')
    middle.axhline(0.0, color='black', linewidth=0.5)
    bottom.axhline(0.0, color='black', linewidth=0.5)
    return _save(figure, path), stats
