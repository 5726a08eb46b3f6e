# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Dynamic feasible workspace of the Schoenflies CDPR (Section 5 of the paper).

ROS-free. The criterion of Eq. (63) for batches of poses, collisions between
cables and with the platform, the workspace hull by ray search from a centre
(volume from tetrahedra), grid evaluation, mesh files and pictures.
"""

from cdpr_kinematics.workspace.errors import (
    AccelerationBoxError, CentreError, TensionLimitsError, WorkspaceError)
from cdpr_kinematics.workspace.grid import GridWorkspace
from cdpr_kinematics.workspace.hull import hull_from_predicate, WorkspaceHull

__all__ = [
    'AccelerationBoxError', 'CentreError', 'GridWorkspace', 'TensionLimitsError',
    'WorkspaceError', 'WorkspaceHull', 'hull_from_predicate',
]
