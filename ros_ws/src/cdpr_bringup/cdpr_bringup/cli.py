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
The ``cdpr`` command: one entry point, subcommands contributed by the packages.

Each module listed in :data:`SUBCOMMAND_MODULES` exposes
``register(subparsers)``, which adds its subcommands with
``parser.set_defaults(func=callable)``; the callable takes the parsed
arguments and returns the exit status (:func:`cdpr_kinematics.cli_args.command_parser`,
:func:`~cdpr_kinematics.cli_args.run_command`).
"""

import sys

from cdpr_bringup import __version__
from cdpr_kinematics.cli_args import command_parser, run_command

SUBCOMMAND_MODULES = (
    'cdpr_kinematics.model_cli',      # model, ik, fk
    'cdpr_kinematics.workspace_cli',  # workspace
    'cdpr_simulation.sim_cli',        # sim
    'cdpr_recording.report_cli',      # report
    'cdpr_recording.calibrate_cli',   # calibrate
    'cdpr_hw_can.can_cli',            # can
    'cdpr_bringup.goal_cli',          # goal (needs rclpy when it runs)
)


def build_parser(modules=SUBCOMMAND_MODULES):
    """Return the argument parser with every subcommand registered."""
    parser = command_parser(
        modules, prog='cdpr',
        description='Schoenflies cable-driven parallel robot: model, workspace, '
                    'simulation, CAN tools and terminal goals. '
                    'SI units: metres, radians, seconds, newtons.')
    parser.add_argument('--version', action='version',
                        version='%(prog)s ' + __version__)
    return parser


def main(argv=None):
    """Run the ``cdpr`` command line; return the process exit status."""
    return run_command(build_parser(), argv)


if __name__ == '__main__':
    sys.exit(main())
