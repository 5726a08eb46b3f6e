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
The report of a recording: summary metrics, text, JSON and figures; ``cdpr report``.

Works from the recorded topics alone (names from :mod:`cdpr_common.names`,
matched with or without a namespace), so the offline MCAP and a rosbag2 MCAP
recorded on the prototype are analysed the same way. The parts, by concern:

- :mod:`cdpr_recording.recording_reader`: the recording as arrays
  (:class:`Recording`, :func:`load_recording` of an MCAP file, :func:`find_mcap`);
- :mod:`cdpr_recording.report_metrics`: the metrics over the motion
  (:func:`summarize`: cable-length, Cartesian and rotation errors, tensions,
  overruns; :func:`true_errors` of an offline run);
- :mod:`cdpr_recording.report_plots`: the figures, like the paper's Figs. 8-10
  (:func:`plot_report`), and the comparison of runs (:func:`plot_comparison`);
- this module: the summary as text (:func:`format_summary`, mm and degrees)
  and JSON (:func:`write_summary_json`, SI units, the keys carry the unit), and
  the command ``cdpr report`` (:func:`run_report_command`) that composes them.
  The names above are importable from here too (``report.summarize``, ...).
"""

import json
import math
import pathlib
import sys

from cdpr_recording.recording_reader import find_mcap, load_recording, Recording, ReportError
from cdpr_recording.report_metrics import summarize, true_errors
from cdpr_recording.report_plots import (COMPARISON_FIGURE, FIGURE_NAMES, plot_comparison,
                                         plot_report)

__all__ = ['COMPARISON_FIGURE', 'FIGURE_NAMES', 'Recording', 'ReportError', 'find_mcap',
           'format_summary', 'load_recording', 'plot_comparison', 'plot_report',
           'run_report_command', 'summarize', 'true_errors',
           'write_summary_json']


def _mm(value):
    return 'n/a' if value is None else '%.3f mm' % (value * 1e3)


def format_summary(summary):
    """Human-readable text of a :func:`summarize` dict (mm, degrees, N)."""
    def deg(key):
        value = summary.get(key)
        return 'n/a' if value is None else '%+.3f deg' % value

    def newton(key):
        value = summary.get(key)
        return 'n/a' if value is None else '%.2f N' % value

    lines = [
        'source:                       %s' % summary.get('source', ''),
        'motion duration:              %.3f s' % summary['duration_s'],
        'max cable-length error:       %s   (prototype, paper: 1.26 mm)'
        % _mm(summary.get('max_cable_length_error_m')),
        'Cartesian error (FK) mean/max: %s / %s   (paper: 0.35 / 0.99 mm)'
        % (_mm(summary.get('cartesian_error_mean_m')), _mm(summary.get('cartesian_error_max_m'))),
        'rotation error min/max/mean:  %s / %s / %s   (paper: -2.05 / 2.81 / 0.54 deg)'
        % (deg('rotation_error_min_deg'), deg('rotation_error_max_deg'),
           deg('rotation_error_mean_deg')),
        'tension min/max (actuated):   %s / %s   [%s]'
        % (newton('tension_min_n'), newton('tension_max_n'), summary.get('tension_source')),
    ]
    if summary.get('overruns') is not None:
        text = 'overruns:                     %d' % summary['overruns']
        if summary.get('compute_time_mean_us') is not None:
            text += ('   (controller compute time mean %.1f us, max %.1f us)'
                     % (summary['compute_time_mean_us'], summary['compute_time_max_us']))
        lines.append(text)
    return '\n'.join(lines)


def write_summary_json(summary, path):
    """Write a summary dict as JSON (UTF-8, indented); return the path."""
    path = pathlib.Path(path)
    path.write_text(json.dumps(summary, indent=2, sort_keys=True) + '\n', encoding='utf-8')
    return path


def run_report_command(args):
    """Run ``cdpr report BAG`` (arguments of :func:`cdpr_simulation.sim_cli.register`)."""
    from cdpr_kinematics.params import load_robot_params
    path = find_mcap(args.bag)
    params = load_robot_params(args.params)
    recording = load_recording(path)
    summary = summarize(recording, params)
    out = pathlib.Path(args.out) if args.out else path.parent / 'report'
    figures = [] if args.no_plots else plot_report(recording, out, params)
    if args.compare:
        paths = [path] + [find_mcap(bag) for bag in args.compare]
        labels = ([label.strip() for label in args.labels.split(',')] if args.labels
                  else [str(p) for p in paths])
        if len(labels) != len(paths):
            raise ValueError('--labels names %d runs, but BAG and --compare give %d'
                             % (len(labels), len(paths)))
        recordings = [recording] + [load_recording(p) for p in paths[1:]]
        out.mkdir(parents=True, exist_ok=True)
        figure, stats = plot_comparison(recordings, labels, out / COMPARISON_FIGURE)
        figures.append(figure)
        summary['comparison'] = stats
        if not args.json:
            for row in stats:
                print('true error %-24s max |p_true - p_ref| %.3f mm, mean %.3f mm, '
                      'max |phi error| %.3f deg'
                      % (row['label'] + ':', row['position_error_max_m'] * 1e3,
                         row['position_error_mean_m'] * 1e3,
                         math.degrees(row['phi_error_max_abs_rad'])))
    summary['figures'] = [str(f) for f in figures]
    out.mkdir(parents=True, exist_ok=True)
    write_summary_json(summary, out / 'summary.json')
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
    else:
        print(format_summary(summary))
    where = ('figures: %s' % ', '.join(str(f) for f in figures)) if figures else 'no figures'
    print(where, file=sys.stderr if args.json else sys.stdout)
    return 0
