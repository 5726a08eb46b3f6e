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
"""``cdpr report BAG``: the summary and figures of a recording (:mod:`cdpr_recording.report`)."""

from cdpr_kinematics.cli_args import add_parser


def register(subparsers):
    """Add ``report`` to the ``cdpr`` parser."""
    report_parser = add_parser(
        subparsers, 'report', help='summary and figures (Figs. 8-10) of a ROS 2 MCAP recording',
        description='Analyse an offline run or a rosbag2 MCAP of the prototype with the '
                    'same metrics and figures.')
    report_parser.add_argument('bag', metavar='BAG',
                               help='MCAP file, or a rosbag2 folder holding one')
    report_parser.add_argument('--out', metavar='DIR', default=None,
                               help='folder for the figures and summary.json '
                                    '(default: BAG folder / report)')
    report_parser.add_argument('--json', action='store_true',
                               help='print the summary as JSON on stdout (SI units)')
    report_parser.add_argument('--no-plots', action='store_true', help='skip the figures')
    report_parser.add_argument('--params', metavar='FILE', default=None,
                               help='robot parameters for tension estimates from torques')
    report_parser.add_argument('--compare', metavar='BAG2', nargs='+', default=None,
                               help='offline recordings (cdpr sim) to compare with BAG: their '
                                    'TRUE Cartesian and rotation errors on one figure, '
                                    '%s (e.g. before / after calibration)'
                                    % 'fig_compare_true_error.png')
    report_parser.add_argument('--labels', metavar='NAMES', default=None,
                               help='comma-separated legend labels of BAG and BAG2... '
                                    '(default: the file names)')
    report_parser.set_defaults(func=run_report_command)


def run_report_command(args):
    """Run ``cdpr report BAG`` (:func:`cdpr_recording.report.run_report_command`)."""
    from cdpr_recording import report  # here: matplotlib is imported only when needed
    return report.run_report_command(args)
