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
Reading the ROS 2 parameter files that every configuration of the stack uses.

A configuration file is what ``ros2 run ... --ros-args --params-file`` takes:
one node entry (``/**`` for every node) holding ``ros__parameters``. The
loaders of the robot, controller, simulation, CAN and workspace settings read
it here and validate the values themselves.
"""

import yaml


def read_parameter_file(path, error=ValueError):
    """
    Return the ``ros__parameters`` mapping of a ROS 2 parameter file.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file. ``/**`` is used when present; otherwise the file must
        hold exactly one node entry.
    error : type
        Exception class (a ValueError subclass) raised for a malformed file,
        so that each loader reports its own error type.

    Returns
    -------
    dict
        The nested parameter tree under ``ros__parameters``.

    Raises
    ------
    error
        Invalid YAML, or not the layout ``<node>: ros__parameters: {...}``.
    OSError
        If the file cannot be read.

    """
    with open(path, 'r', encoding='utf-8') as stream:
        try:
            document = yaml.safe_load(stream)
        except yaml.YAMLError as exc:
            raise error('%s: invalid YAML: %s' % (path, exc)) from None
    if isinstance(document, dict) and '/**' in document:
        node = document['/**']
    elif isinstance(document, dict) and len(document) == 1:
        node = next(iter(document.values()))
    else:
        node = None
    if not isinstance(node, dict) or not isinstance(node.get('ros__parameters'), dict):
        raise error('%s: expected a ROS 2 parameter file with one node entry, '
                    '"/**: ros__parameters: {...}"' % path)
    return node['ros__parameters']


def flatten_parameters(tree, prefix=''):
    """
    Return the dotted parameter names of a nested tree, as rclpy names them.

    Parameters
    ----------
    tree : dict
        Nested mapping, e.g. ``{'robot': {'base': {'L_A1': 1.2}}}``.
    prefix : str
        Name prefix of the tree's keys ('' for none).

    Returns
    -------
    dict
        ``{'robot.base.L_A1': 1.2, ...}``; leaves (also lists) unchanged.

    """
    flat = {}
    for key, value in tree.items():
        name = '%s.%s' % (prefix, key) if prefix else str(key)
        if isinstance(value, dict):
            flat.update(flatten_parameters(value, name))
        else:
            flat[name] = value
    return flat
