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
Dynamic feasible workspace of the Schoenflies CDPR (Section 5 of the paper).

ROS-free. The criterion of Eq. (61)-(63) for batches of poses and box vertices,
collisions between cables and with the platform, the workspace hull by ray
search from a centre (volume from tetrahedra), grid evaluation and slices,
mesh files and pictures.

Single pose (used by the planner)::

    from cdpr_kinematics.workspace import AccelerationBox, is_feasible
    result = is_feasible(q, AccelerationBox.symmetric([1.5] * 3, [150.0] * 2), params)
    result.feasible, result.margin, result.reason

Batches (trajectory samples): :func:`trajectory_feasibility` (q, qd, qdd of the
samples, one call), or :class:`WorkspaceCriterion` ``.evaluate``.
Hulls: :func:`scenario_hulls`, :func:`workspace_hull`. End-effector rotation
over a grid at one height: :func:`rotation_map` (feasible theta and phi, Eq. 6).
"""

from cdpr_kinematics.workspace.acceleration_box import AccelerationBox, Scenario, SCENARIOS
from cdpr_kinematics.workspace.collision import (
    CollisionModel, CollisionResult, DEFAULT_CLEARANCE, PAPER_CLEARANCE, resolve_clearance)
from cdpr_kinematics.workspace.config import load_workspace_config, WorkspaceConfig
from cdpr_kinematics.workspace.criterion import (
    tension_feasibility, tension_limits, TensionFeasibility)
from cdpr_kinematics.workspace.dynamic_workspace import (
    base_bounds, estimate_centre, grid_workspace, scenario_hulls, ScenarioHulls,
    workspace_hull, workspace_slice)
from cdpr_kinematics.workspace.errors import (
    AccelerationBoxError, CentreError, TensionLimitsError, WorkspaceError)
from cdpr_kinematics.workspace.feasibility import (
    BatchFeasibility, FeasibilityResult, is_feasible, trajectory_feasibility,
    WorkspaceCriterion)
from cdpr_kinematics.workspace.grid import grid_from_predicate, GridWorkspace
from cdpr_kinematics.workspace.hull import hull_from_predicate, WorkspaceHull
from cdpr_kinematics.workspace.mesh_io import read_ply, read_stl, write_ply, write_stl
from cdpr_kinematics.workspace.reasons import Reason
from cdpr_kinematics.workspace.rotation_map import (
    feasible_theta_intervals, rotation_map, RotationMap)


def plot_hull(*args, **kwargs):
    """Write a 3-D hull rendering (PNG); see :func:`.plots.plot_hull` (imports matplotlib)."""
    from cdpr_kinematics.workspace import plots
    return plots.plot_hull(*args, **kwargs)


def plot_hulls(*args, **kwargs):
    """Write several hulls like Fig. 6 (PNG); see :func:`.plots.plot_hulls`."""
    from cdpr_kinematics.workspace import plots
    return plots.plot_hulls(*args, **kwargs)


def plot_rotation_map(*args, **kwargs):
    """Write a rotation map heat map (PNG); see :func:`.plots.plot_rotation_map`."""
    from cdpr_kinematics.workspace import plots
    return plots.plot_rotation_map(*args, **kwargs)


def plot_slices(*args, **kwargs):
    """Write z-slices (PNG); see :func:`.plots.plot_slices`."""
    from cdpr_kinematics.workspace import plots
    return plots.plot_slices(*args, **kwargs)


__all__ = [
    'AccelerationBox', 'AccelerationBoxError', 'BatchFeasibility', 'CentreError',
    'CollisionModel', 'CollisionResult', 'DEFAULT_CLEARANCE', 'FeasibilityResult',
    'GridWorkspace', 'PAPER_CLEARANCE', 'Reason', 'RotationMap', 'Scenario', 'ScenarioHulls',
    'SCENARIOS', 'TensionFeasibility', 'TensionLimitsError', 'WorkspaceConfig',
    'WorkspaceCriterion', 'WorkspaceError', 'WorkspaceHull', 'base_bounds', 'estimate_centre',
    'feasible_theta_intervals', 'grid_from_predicate', 'grid_workspace', 'hull_from_predicate',
    'is_feasible', 'load_workspace_config', 'plot_hull', 'plot_hulls', 'plot_rotation_map',
    'plot_slices', 'read_ply', 'read_stl', 'resolve_clearance', 'rotation_map',
    'scenario_hulls', 'tension_feasibility', 'tension_limits', 'trajectory_feasibility',
    'workspace_hull', 'workspace_slice', 'write_ply', 'write_stl',
]
