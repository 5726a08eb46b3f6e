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
arguments and returns the exit status.
"""

import importlib
import sys

from cdpr_bringup import __version__
from cdpr_kinematics.cli_args import ArgumentParser, one_line

#: Modules that contribute subcommands, in the order of ``cdpr --help``.
SUBCOMMAND_MODULES = (
    'cdpr_kinematics.model_cli',      # model, ik, fk
    'cdpr_kinematics.workspace_cli',  # workspace
    'cdpr_control.sim_cli',           # sim, report
    'cdpr_control.calibrate_cli',     # calibrate
    'cdpr_hw_can.can_cli',            # can
    'cdpr_bringup.goal_cli',          # goal (needs rclpy when it runs)
)


def build_parser(modules=SUBCOMMAND_MODULES):
    """Return the argument parser with every subcommand registered."""
    parser = ArgumentParser(
        prog='cdpr',
        description='Schoenflies cable-driven parallel robot: model, workspace, '
                    'simulation, CAN tools and terminal goals. '
                    'SI units: metres, radians, seconds, newtons.')
    parser.add_argument('--version', action='version',
                        version='%(prog)s ' + __version__)
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    for name in modules:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv=None):
    """Run the ``cdpr`` command line; return the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, 'func', None) is None:
        parser.print_help()
        return 2 if args.command is None else 1
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as error:
        # Bad input or unreadable files: a clear one-line message, no traceback.
        print('cdpr %s: error: %s' % (args.command, one_line(error)), file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
