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
Settings of the workspace analysis from a ROS 2 parameter file (``config/workspace.yaml``).

Layout: ``/**: ros__parameters: workspace: {orientation, hull, collisions,
cables, scenarios}`` (see the shipped file). Doubles must be written with a
decimal point, as rclpy declares them statically typed; the loader rejects an
integer where a double is expected, naming the key.
"""

import dataclasses
import os

from cdpr_kinematics.parameter_file import read_parameter_file
from cdpr_kinematics.workspace.acceleration_box import AccelerationBox, Scenario
from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

#: The shipped settings file.
DEFAULT_WORKSPACE_CONFIG = os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config', 'workspace.yaml')


@dataclasses.dataclass(frozen=True)
class WorkspaceConfig:
    """
    Settings of the workspace analysis (SI units).

    Attributes
    ----------
    psi, theta : float
        Orientation [rad].
    directions : int
        Number of rays.
    accuracy, step : float
        Boundary accuracy and coarse step [m].
    collisions : bool
        Include n_c = 0.
    clearance : float
        Collision clearance [m].
    f_min, f_max : ndarray, shape (8,)
        Tension bounds [N].
    scenarios : dict
        Name -> :class:`Scenario`, in file order.

    """

    psi: float
    theta: float
    directions: int
    accuracy: float
    step: float
    collisions: bool
    clearance: float
    f_min: np.ndarray
    f_max: np.ndarray
    scenarios: dict

    def scenario(self, key):
        """
        Return the scenario named ``key`` (``'scenario_2'``, or just ``'2'``).

        Raises
        ------
        WorkspaceError
            For an unknown name (the message lists the known ones).

        """
        for name in (str(key), 'scenario_%s' % key):
            if name in self.scenarios:
                return self.scenarios[name]
        raise WorkspaceError('unknown scenario %r; known: %s'
                             % (key, ', '.join(self.scenarios)))


def _get(tree, path):
    node = tree
    for key in path.split('.'):
        if not isinstance(node, dict) or key not in node:
            raise WorkspaceError('workspace config lacks workspace.%s' % path)
        node = node[key]
    return node


def _double(tree, path, low=-np.inf, high=np.inf):
    value = _get(tree, path)
    if isinstance(value, bool) or not isinstance(value, float):
        raise WorkspaceError('workspace.%s = %r must be a double (write it with a decimal '
                             'point: rclpy parameters are statically typed)' % (path, value))
    if not (np.isfinite(value) and low <= value <= high):
        raise WorkspaceError('workspace.%s = %r must be in [%g, %g]' % (path, value, low, high))
    return value


def _doubles(tree, path, length):
    value = _get(tree, path)
    if not isinstance(value, list) or len(value) != length or not all(
            isinstance(v, float) and not isinstance(v, bool) for v in value):
        raise WorkspaceError('workspace.%s must be a list of %d doubles (decimal points), got %r'
                             % (path, length, value))
    return np.array(value, dtype=float)


def workspace_config_from_tree(tree):
    """
    Build a :class:`WorkspaceConfig` from the ``workspace`` parameter tree.

    Raises
    ------
    WorkspaceError
        For a missing key, a wrong type or an out-of-range value.

    """
    directions = _get(tree, 'hull.directions')
    if isinstance(directions, bool) or not isinstance(directions, int):
        raise WorkspaceError('workspace.hull.directions = %r must be an integer' % (directions,))
    enabled = _get(tree, 'collisions.enabled')
    if not isinstance(enabled, bool):
        raise WorkspaceError('workspace.collisions.enabled = %r must be true or false'
                             % (enabled,))
    names = _get(tree, 'scenarios.names')
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise WorkspaceError('workspace.scenarios.names must be a non-empty list of strings')
    psi = _double(tree, 'orientation.psi', -2 * np.pi, 2 * np.pi)
    theta = _double(tree, 'orientation.theta', 0.0, np.pi)
    scenarios = {}
    for name in names:
        description = _get(tree, 'scenarios.%s.description' % name)
        box = AccelerationBox(_doubles(tree, 'scenarios.%s.acceleration_min' % name, 5),
                              _doubles(tree, 'scenarios.%s.acceleration_max' % name, 5))
        scenarios[name] = Scenario(name=name, box=box, description=str(description),
                                   psi=psi, theta=theta)
    return WorkspaceConfig(
        psi=psi, theta=theta, directions=directions,
        accuracy=_double(tree, 'hull.accuracy', 1e-6, 0.1),
        step=_double(tree, 'hull.step', 1e-4, 0.5),
        collisions=enabled, clearance=_double(tree, 'collisions.clearance', 0.0, 0.1),
        f_min=_doubles(tree, 'cables.f_min', 8), f_max=_doubles(tree, 'cables.f_max', 8),
        scenarios=scenarios)


def load_workspace_config(path=None):
    """
    Load the workspace settings from a ROS 2 parameter file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        YAML file; None: the shipped ``config/workspace.yaml``.

    Returns
    -------
    WorkspaceConfig
        Validated settings.

    Raises
    ------
    WorkspaceError
        Malformed YAML or settings.
    OSError
        If the file cannot be read.

    """
    path = DEFAULT_WORKSPACE_CONFIG if path is None else path
    tree = read_parameter_file(path, WorkspaceError)
    if not isinstance(tree.get('workspace'), dict):
        raise WorkspaceError('%s: expected /**: ros__parameters: workspace: ...' % path)
    return workspace_config_from_tree(tree['workspace'])
