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
Subdivided icosahedron: the sphere of search directions of the workspace hull.

Level ``k`` has ``10 * 4**k + 2`` vertices (12, 42, 162, 642, 2562, ...) and
``20 * 4**k`` triangles. The triangles are oriented counter-clockwise seen
from outside, so that ``(v1 - v0) x (v2 - v0)`` points away from the centre;
the hull keeps this orientation, which makes its tetrahedron volumes positive.
"""

from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

#: Largest subdivision level accepted (655362 vertices).
MAX_LEVEL = 8


def icosphere_vertex_count(level):
    """Return the number of vertices of the icosphere of ``level`` (``10 * 4**level + 2``)."""
    return 10 * 4 ** int(level) + 2


def icosphere_level(n_directions):
    """
    Return the subdivision level whose icosphere has exactly ``n_directions`` vertices.

    Raises
    ------
    WorkspaceError
        If ``n_directions`` is not one of 12, 42, 162, 642, 2562, ...

    """
    for level in range(MAX_LEVEL + 1):
        if icosphere_vertex_count(level) == n_directions:
            return level
    allowed = ', '.join(str(icosphere_vertex_count(k)) for k in range(MAX_LEVEL + 1))
    raise WorkspaceError(
        'number of directions must be an icosphere vertex count (%s), got %r'
        % (allowed, n_directions))


def _icosahedron():
    phi = (1.0 + np.sqrt(5.0)) / 2.0
    vertices = np.array([
        [-1, phi, 0], [1, phi, 0], [-1, -phi, 0], [1, -phi, 0],
        [0, -1, phi], [0, 1, phi], [0, -1, -phi], [0, 1, -phi],
        [phi, 0, -1], [phi, 0, 1], [-phi, 0, -1], [-phi, 0, 1],
    ], dtype=float)
    faces = np.array([
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ], dtype=np.intp)
    return vertices / np.linalg.norm(vertices, axis=1, keepdims=True), faces


def _subdivide(vertices, faces):
    """Split every triangle into four; new vertices at the projected edge midpoints."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    keys = np.sort(edges, axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    midpoints = vertices[unique[:, 0]] + vertices[unique[:, 1]]
    midpoints /= np.linalg.norm(midpoints, axis=1, keepdims=True)
    n_faces = faces.shape[0]
    m = inverse + vertices.shape[0]
    m01, m12, m20 = m[:n_faces], m[n_faces:2 * n_faces], m[2 * n_faces:]
    v0, v1, v2 = faces[:, 0], faces[:, 1], faces[:, 2]
    new_faces = np.concatenate([
        np.stack([v0, m01, m20], axis=1),
        np.stack([v1, m12, m01], axis=1),
        np.stack([v2, m20, m12], axis=1),
        np.stack([m01, m12, m20], axis=1),
    ])
    return np.concatenate([vertices, midpoints]), new_faces


def icosphere(level):
    """
    Return the unit icosphere of a subdivision level.

    Parameters
    ----------
    level : int
        Subdivision level, 0 (icosahedron) to :data:`MAX_LEVEL`.

    Returns
    -------
    vertices : ndarray, shape (10 * 4**level + 2, 3)
        Unit direction vectors [-].
    faces : ndarray of intp, shape (20 * 4**level, 3)
        Vertex indices of each triangle, counter-clockwise seen from outside.

    Raises
    ------
    WorkspaceError
        If ``level`` is not an integer in [0, MAX_LEVEL].

    """
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) \
            or not 0 <= level <= MAX_LEVEL:
        raise WorkspaceError(
            'icosphere level must be an integer in [0, %d], got %r' % (MAX_LEVEL, level))
    vertices, faces = _icosahedron()
    for _ in range(int(level)):
        vertices, faces = _subdivide(vertices, faces)
    return vertices, faces
