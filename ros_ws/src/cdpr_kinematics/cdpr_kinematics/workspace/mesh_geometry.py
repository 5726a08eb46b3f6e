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
Volume, surface, centroid and bounding box of a closed triangle mesh.

The volume is the sum of the signed volumes of the tetrahedra formed by a
reference point and each triangle, as the paper computes its workspace volumes
(Section 5, after the workspace hull of Pott). For a closed, consistently
oriented mesh the sum does not depend on the reference point (divergence
theorem); for the star-shaped hull the reference is its centre and every
tetrahedron is positive.
"""

from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np


def _check_mesh(vertices, faces):
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise WorkspaceError('mesh vertices must have shape (V, 3), got %s' % (vertices.shape,))
    if faces.ndim != 2 or faces.shape[1] != 3 or faces.shape[0] == 0:
        raise WorkspaceError('mesh faces must have shape (F, 3), F >= 1, got %s'
                             % (faces.shape,))
    if not np.issubdtype(faces.dtype, np.integer):
        raise WorkspaceError('mesh faces must be integer vertex indices')
    if faces.min() < 0 or faces.max() >= vertices.shape[0]:
        raise WorkspaceError('mesh face indices must be in [0, %d]' % (vertices.shape[0] - 1))
    if not np.all(np.isfinite(vertices)):
        raise WorkspaceError('mesh vertices must be finite')
    return vertices, faces


def tetrahedron_volumes(vertices, faces, origin=None):
    """
    Return the signed volumes of the tetrahedra (origin, triangle).

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions [m].
    faces : array_like of int, shape (F, 3)
        Triangles, counter-clockwise seen from outside.
    origin : array_like, shape (3,), optional
        Apex of every tetrahedron [m]; default the vertex mean.

    Returns
    -------
    ndarray, shape (F,)
        Signed volumes [m^3], positive when the triangle faces away from ``origin``.

    """
    vertices, faces = _check_mesh(vertices, faces)
    origin = vertices.mean(axis=0) if origin is None else np.asarray(origin, dtype=float)
    p = vertices[faces] - origin
    return np.einsum('fi,fi->f', p[:, 0], np.cross(p[:, 1], p[:, 2])) / 6.0


def mesh_volume(vertices, faces, origin=None):
    """Return the enclosed volume [m^3] of a closed mesh (sum of the tetrahedron volumes)."""
    return float(np.sum(tetrahedron_volumes(vertices, faces, origin)))


def mesh_surface_area(vertices, faces):
    """
    Return the surface area of a triangle mesh.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions [m].
    faces : array_like of int, shape (F, 3)
        Triangles.

    Returns
    -------
    float
        Area [m^2].

    """
    vertices, faces = _check_mesh(vertices, faces)
    p = vertices[faces]
    return float(0.5 * np.sum(np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                                             axis=1)))


def mesh_centroid(vertices, faces, origin=None):
    """
    Return the centroid of the solid enclosed by a closed mesh.

    Each tetrahedron (origin, triangle) contributes its centroid weighted by its
    signed volume.

    Returns
    -------
    ndarray, shape (3,)
        Centroid [m].

    Raises
    ------
    WorkspaceError
        If the enclosed volume is zero.

    """
    vertices, faces = _check_mesh(vertices, faces)
    origin = vertices.mean(axis=0) if origin is None else np.asarray(origin, dtype=float)
    volumes = tetrahedron_volumes(vertices, faces, origin)
    total = volumes.sum()
    if not abs(total) > 0.0:
        raise WorkspaceError('the mesh encloses no volume; its centroid is undefined')
    centres = (origin + vertices[faces].sum(axis=1)) / 4.0
    return volumes @ centres / total


def mesh_bounding_box(vertices):
    """Return the axis-aligned bounding box, shape (2, 3): rows minimum, maximum [m]."""
    vertices = np.asarray(vertices, dtype=float)
    return np.stack([vertices.min(axis=0), vertices.max(axis=0)])
