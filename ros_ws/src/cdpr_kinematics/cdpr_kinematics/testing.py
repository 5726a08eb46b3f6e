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
Helpers shared by the tests of every package.

No pytest and no ROS here: a ROS-less ``pytest`` run and ``colcon test`` (the
installed package) both import it.
"""

import numpy as np

#: Pose box of :func:`random_poses` [m, m, m, rad, rad]: (x, y, z, phi, theta), lower and
#: upper bounds. The platform hangs below the anchors everywhere in it; tests that need
#: more (feasible tensions, markers in view) pass a narrower box.
POSE_BOX_LOW = (-0.45, -0.45, -0.35, -0.6, 0.4)
POSE_BOX_HIGH = (0.45, 0.45, 0.2, 0.6, 2.7)


def random_poses(rng, n, low=POSE_BOX_LOW, high=POSE_BOX_HIGH):
    """
    Draw ``n`` poses uniformly in a box of the generalized coordinates.

    Parameters
    ----------
    rng : numpy.random.Generator
        The generator; its draws go column by column (all x, then all y, ...), so
        that a seed gives the same poses as ``np.column_stack`` of five
        ``rng.uniform(low_k, high_k, n)``.
    n : int
        Number of poses.
    low, high : sequence of 5 float
        Bounds of (x, y, z, phi, theta) [m, m, m, rad, rad].

    Returns
    -------
    ndarray, shape (n, 5)
        The poses q = (x, y, z, phi, theta).

    """
    if len(low) != 5 or len(high) != 5:
        raise ValueError('low and high must have 5 entries (x, y, z, phi, theta), got %d and %d'
                         % (len(low), len(high)))
    return np.column_stack([rng.uniform(lo, hi, n) for lo, hi in zip(low, high)])


def cdpr_command(*modules):
    """
    Return ``main(argv)``: the ``cdpr`` command with only the subcommands of ``modules``.

    What a package's CLI tests run instead of :func:`cdpr_bringup.cli.main`, which they
    may not import (it is above every package): the same composition and error rule
    (:func:`cdpr_kinematics.cli_args.command_parser`, :func:`~cdpr_kinematics.cli_args.
    run_command`), with this package's modules.
    """
    from cdpr_kinematics.cli_args import command_parser, run_command

    def main(argv):
        return run_command(command_parser(modules, prog='cdpr'), argv)
    return main
