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
The true geometry of a simulated plant, as the recording stores it.

A simulation with a mismatch preset knows what a calibration should find. This
module writes it down in two parametrisations:

- the preset's own: offsets of the 12 base points a_ij (T_A) and the 12
  platform points 0b_ij (sub-platform frames) against Eq. (1)-(2), shape
  (4, 3, 3) [m], and the encoder zero errors delta_k (8,) [m];
- the model's, the contract with the calibration (``cdpr calibrate``): offsets
  Da_k, Db_k (8, 3) [m] of the 8 actuated cables' anchors (pair midpoints,
  Eq. 30) and length offsets c_k (8,) [m] such that, for unstretched cables,

      l_enc_k(q) = |a_k + Da_k - p - R_z(theta_sub(k)) (0b_k + Db_k)| + c_k

  reproduces the plant's encoder lengths at every pose (before the encoder
  quantisation). c_k includes the homing: the plant's encoder reads
  ``l0 + c_k`` (``SimulatedRobot.encoder_length_offsets``), l0 the unstretched
  length, which is the geometric length of an unstretched cable.

The plant parameters (masses, friction ...), the cable stiffness EA and the dead
length are recorded too, for checks only (a calibration must not identify
from them). In an MCAP recording the record is the metadata ``cdpr_simulation_truth``
(:data:`TRUTH_METADATA`), every value a JSON string.
"""

import json

from cdpr_kinematics import geometry
import numpy as np

__all__ = ['TRUTH_METADATA', 'simulation_truth', 'truth_from_metadata', 'truth_metadata']

#: Name of the MCAP metadata record of the truth.
TRUTH_METADATA = 'cdpr_simulation_truth'

#: Keys whose values are arrays (JSON lists) and their shapes.
_ARRAY_KEYS = {
    'base_attachment_offsets': (4, 3, 3), 'platform_attachment_offsets': (4, 3, 3),
    'home_length_offsets': (8,), 'model_base_anchor_offsets': (8, 3),
    'model_platform_anchor_offsets': (8, 3), 'model_length_offsets': (8,),
    'homing_pose': (5,),
}


def simulation_truth(robot, nominal_params, preset, seed):
    """
    Return the true geometry of ``robot`` against ``nominal_params`` (module docstring).

    Parameters
    ----------
    robot : SimulatedRobot
        The plant (built with :func:`cdpr_simulation.simulation_config.apply_mismatch`).
    nominal_params : RobotParams
        The nominal parameters the plant was made from (the model's parametrisation).
    preset : str
        Name of the mismatch preset.
    seed : int
        Seed of the mismatch.

    Returns
    -------
    dict
        ``preset`` (str), ``seed`` (int), the arrays of :data:`_ARRAY_KEYS` as nested
        lists [m, rad], ``plant_params`` (flat robot parameter dict),
        ``cable_axial_stiffness`` [N] and ``cable_dead_length`` [m].

    """
    config = robot.config
    nominal = geometry.actuated_cable_geometry(nominal_params)
    a, b_local = robot.actuated_anchors
    return {
        'preset': str(preset), 'seed': int(seed),
        'base_attachment_offsets': np.asarray(config.base_attachment_offsets).tolist(),
        'platform_attachment_offsets': np.asarray(config.platform_attachment_offsets).tolist(),
        'home_length_offsets': np.asarray(config.home_length_offsets).tolist(),
        'model_base_anchor_offsets': (a - nominal.a).tolist(),
        'model_platform_anchor_offsets': (b_local - nominal.b_local).tolist(),
        'model_length_offsets': robot.encoder_length_offsets.tolist(),
        'homing_pose': robot.homing_pose.tolist(),
        'plant_params': robot.params.to_parameter_dict(),
        'cable_axial_stiffness': float(config.cable_axial_stiffness),
        'cable_dead_length': float(config.cable_dead_length),
    }


def truth_metadata(truth):
    """Return ``truth`` as an MCAP metadata mapping (str -> str; JSON for non-strings)."""
    return {key: value if isinstance(value, str) else json.dumps(value)
            for key, value in truth.items()}


def truth_from_metadata(values):
    """
    Parse a ``cdpr_simulation_truth`` metadata mapping back into a dict.

    Parameters
    ----------
    values : dict of str to str
        The metadata record.

    Returns
    -------
    dict
        As :func:`simulation_truth`, arrays as float ndarrays of their shapes.

    Raises
    ------
    ValueError
        A value is not JSON, or an array has the wrong shape (the message names the key).

    """
    truth = {}
    for key, text in values.items():
        if key == 'preset':
            truth[key] = text
            continue
        try:
            value = json.loads(text)
        except (TypeError, ValueError):
            raise ValueError('%s: %s is not JSON: %r' % (TRUTH_METADATA, key, text)) from None
        if key in _ARRAY_KEYS:
            value = np.asarray(value, dtype=float)
            if value.shape != _ARRAY_KEYS[key]:
                raise ValueError('%s: %s must have shape %s, got %s'
                                 % (TRUTH_METADATA, key, _ARRAY_KEYS[key], value.shape))
        truth[key] = value
    return truth
