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

from cdpr_kinematics.parameter_file import check_known_keys, FileKind, read_parameter_file
from cdpr_kinematics.validation import integer, real_array
from cdpr_kinematics.workspace.acceleration_box import AccelerationBox, Scenario
from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

#: The shipped settings file.
DEFAULT_WORKSPACE_CONFIG = os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config', 'workspace.yaml')

#: A workspace configuration holds the ``workspace`` section and nothing else.
WORKSPACE_FILE = FileKind('workspace configuration', sections=('workspace',),
                          required=('workspace',),
                          example='cdpr_kinematics/config/workspace.yaml')
#: Every key of the ``workspace`` section (``*``: a scenario's name).
KNOWN_KEYS = ('orientation.psi', 'orientation.theta', 'hull.directions', 'hull.accuracy',
              'hull.step', 'collisions.enabled', 'collisions.clearance', 'cables.f_min',
              'cables.f_max', 'scenarios.names', 'scenarios.*.description',
              'scenarios.*.acceleration_min', 'scenarios.*.acceleration_max')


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


def _doubles(tree, path, length, low=None, high=None):
    value = _get(tree, path)
    if not isinstance(value, list) or len(value) != length or not all(
            isinstance(v, float) and not isinstance(v, bool) for v in value):
        raise WorkspaceError('workspace.%s must be a list of %d doubles (decimal points), got %r'
                             % (path, length, value))
    return real_array('workspace.' + path, value, shape=(length,), error=WorkspaceError,
                      low=low, high=high)


def workspace_config_from_tree(tree):
    """
    Build a :class:`WorkspaceConfig` from the ``workspace`` parameter tree.

    Raises
    ------
    WorkspaceError
        For a missing or unknown key, a wrong type or an out-of-range value.

    """
    if not isinstance(tree, dict):
        raise WorkspaceError('the workspace settings must be a mapping, got %r' % (tree,))
    check_known_keys(tree, KNOWN_KEYS, None, WorkspaceError, 'workspace')
    directions = integer('workspace.hull.directions', _get(tree, 'hull.directions'),
                         WorkspaceError, low=1, high=1000000)
    enabled = _get(tree, 'collisions.enabled')
    if not isinstance(enabled, bool):
        raise WorkspaceError('workspace.collisions.enabled = %r must be true or false'
                             % (enabled,))
    names = _get(tree, 'scenarios.names')
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise WorkspaceError('workspace.scenarios.names must be a non-empty list of strings')
    if len(set(names)) != len(names):
        raise WorkspaceError('workspace.scenarios.names repeats a name: %s' % names)
    listed = set(names) | {'names'}
    unlisted = sorted(set(_get(tree, 'scenarios')) - listed)
    if unlisted:
        raise WorkspaceError('workspace.scenarios.%s is not listed in workspace.scenarios.names'
                             % unlisted[0])
    psi = _double(tree, 'orientation.psi', -2 * np.pi, 2 * np.pi)
    theta = _double(tree, 'orientation.theta', 0.0, np.pi)
    scenarios = {}
    for name in names:
        description = _get(tree, 'scenarios.%s.description' % name)
        if not isinstance(description, str):
            raise WorkspaceError('workspace.scenarios.%s.description must be a string, got %r'
                                 % (name, description))
        box = AccelerationBox(_doubles(tree, 'scenarios.%s.acceleration_min' % name, 5),
                              _doubles(tree, 'scenarios.%s.acceleration_max' % name, 5))
        scenarios[name] = Scenario(name=name, box=box, description=str(description),
                                   psi=psi, theta=theta)
    return WorkspaceConfig(
        psi=psi, theta=theta, directions=directions,
        accuracy=_double(tree, 'hull.accuracy', 1e-6, 0.1),
        step=_double(tree, 'hull.step', 1e-4, 0.5),
        collisions=enabled, clearance=_double(tree, 'collisions.clearance', 0.0, 0.1),
        f_min=_doubles(tree, 'cables.f_min', 8, 0.0, 1.0e5),
        f_max=_doubles(tree, 'cables.f_max', 8, 0.0, 1.0e5),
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
        Not UTF-8 YAML, not a workspace configuration (no ``workspace``
        section, other top-level names), a null, a missing or unknown key, a
        wrong type or an out-of-range value; the message names the file and
        the key.
    OSError
        If the file cannot be read.

    """
    path = DEFAULT_WORKSPACE_CONFIG if path is None else path
    tree = read_parameter_file(path, WorkspaceError, WORKSPACE_FILE)
    try:
        return workspace_config_from_tree(tree['workspace'])
    except WorkspaceError as error:
        raise type(error)('%s: %s' % (path, error)) from None
