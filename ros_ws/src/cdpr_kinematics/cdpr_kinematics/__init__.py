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
Kinematics, dynamics and workspace of the Schoenflies CDPR.

The robot model, ROS-free (numpy/scipy/numba): parameters, inverse and forward
kinematics, Jacobian, dynamics, drive train, tension distribution, the dynamic
feasible workspace and the geometric self-calibration. The most used names are
re-exported here and imported on first use, so that importing a light module
such as :mod:`cdpr_kinematics.validation` does not load scipy.
Names equal to a module's (``jacobian``, ``forward_kinematics``) are not
re-exported: ``cdpr_kinematics.jacobian`` stays the module.
"""

import importlib

_EXPORTS = {
    'RobotParams': 'params',
    'RobotParamsError': 'params',
    'load_robot_params': 'params',
    'cable_lengths': 'inverse_kinematics',
    'NoRealSolutionError': 'forward_kinematics',
    'mass_matrix': 'dynamics',
    'gravity_vector': 'dynamics',
    'platform_wrench': 'dynamics',
    'distribute_tensions': 'tension_distribution',
    'feasible_tension_interval': 'tension_distribution',
    'motor_torques': 'drive_train',
    'is_feasible': 'workspace',
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    """Import a re-exported name from its module on first use (PEP 562)."""
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError('module %r has no attribute %r' % (__name__, name)) from None
    value = getattr(importlib.import_module('.' + module, __name__), name)
    globals()[name] = value
    return value
