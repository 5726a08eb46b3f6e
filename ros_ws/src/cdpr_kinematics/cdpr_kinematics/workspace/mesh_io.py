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
Triangle meshes to and from STL (binary) and PLY (ASCII) files.

Coordinates are written in metres, as the ROS convention (REP 103) and
RViz mesh markers expect. STL stores a normal per facet, computed here from the
counter-clockwise vertex order; PLY stores shared vertices and faces.
"""

import struct

from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

_STL_HEADER = struct.Struct('<80sI')
_STL_FACET = np.dtype([('normal', '<f4', (3,)), ('v', '<f4', (3, 3)), ('attr', '<u2')])


def _check(vertices, faces):
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
        raise WorkspaceError('mesh vertices must be finite with shape (V, 3)')
    if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
        raise WorkspaceError('mesh faces must be integers with shape (F, 3)')
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise WorkspaceError('mesh face indices must be in [0, %d]' % (len(vertices) - 1))
    return vertices, faces


def write_stl(path, vertices, faces, name='cdpr workspace hull'):
    """
    Write a binary STL file.

    Parameters
    ----------
    path : str or path-like
        Output file.
    vertices : array_like, shape (V, 3)
        Vertex positions [m].
    faces : array_like of int, shape (F, 3)
        Triangles, counter-clockwise seen from outside.
    name : str
        Text of the 80-byte header.

    """
    vertices, faces = _check(vertices, faces)
    triangles = vertices[faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    records = np.zeros(len(faces), dtype=_STL_FACET)
    records['normal'] = normals
    records['v'] = triangles
    header = _STL_HEADER.pack(name.encode('ascii', 'replace')[:80], len(faces))
    with open(path, 'wb') as stream:
        stream.write(header)
        stream.write(records.tobytes())


def read_stl(path):
    """
    Read a binary STL file written by :func:`write_stl` (or any binary STL).

    Returns
    -------
    triangles : ndarray, shape (F, 3, 3)
        Vertex positions of each facet [m] (float32 precision).
    normals : ndarray, shape (F, 3)
        Facet normals as stored.

    Raises
    ------
    WorkspaceError
        If the file is shorter or longer than its facet count says.

    """
    with open(path, 'rb') as stream:
        data = stream.read()
    if len(data) < _STL_HEADER.size:
        raise WorkspaceError('%s: not a binary STL file (too short)' % path)
    _, count = _STL_HEADER.unpack_from(data)
    expected = _STL_HEADER.size + count * _STL_FACET.itemsize
    if len(data) != expected:
        raise WorkspaceError('%s: binary STL of %d facets must have %d bytes, has %d'
                             % (path, count, expected, len(data)))
    records = np.frombuffer(data, dtype=_STL_FACET, offset=_STL_HEADER.size, count=count)
    return records['v'].astype(float), records['normal'].astype(float)


def write_ply(path, vertices, faces, comment='cdpr workspace hull, metres'):
    """
    Write an ASCII PLY file with shared vertices.

    Parameters
    ----------
    path : str or path-like
        Output file.
    vertices : array_like, shape (V, 3)
        Vertex positions [m].
    faces : array_like of int, shape (F, 3)
        Triangles, counter-clockwise seen from outside.
    comment : str
        One comment line of the header.

    """
    vertices, faces = _check(vertices, faces)
    lines = ['ply', 'format ascii 1.0', 'comment ' + comment.replace('\n', ' '),
             'element vertex %d' % len(vertices),
             'property double x', 'property double y', 'property double z',
             'element face %d' % len(faces),
             'property list uchar int vertex_indices', 'end_header']
    lines += ['%.9g %.9g %.9g' % tuple(v) for v in vertices]
    lines += ['3 %d %d %d' % tuple(f) for f in faces]
    with open(path, 'w', encoding='ascii') as stream:
        stream.write('\n'.join(lines) + '\n')


def read_ply(path):
    """
    Read an ASCII triangle PLY file as written by :func:`write_ply`.

    Returns
    -------
    vertices : ndarray, shape (V, 3)
        Vertex positions [m].
    faces : ndarray of intp, shape (F, 3)
        Triangles.

    Raises
    ------
    WorkspaceError
        If the file is not an ASCII PLY of triangles.

    """
    with open(path, 'r', encoding='ascii') as stream:
        lines = stream.read().splitlines()
    if not lines or lines[0] != 'ply' or 'format ascii 1.0' not in lines[:3]:
        raise WorkspaceError('%s: not an ASCII PLY file' % path)
    counts = {}
    end = None
    for number, line in enumerate(lines):
        words = line.split()
        if words[:1] == ['element']:
            counts[words[1]] = int(words[2])
        if line == 'end_header':
            end = number
            break
    if end is None or 'vertex' not in counts or 'face' not in counts:
        raise WorkspaceError('%s: PLY header lacks vertex/face elements' % path)
    n_vertices, n_faces = counts['vertex'], counts['face']
    body = lines[end + 1:end + 1 + n_vertices + n_faces]
    if len(body) != n_vertices + n_faces:
        raise WorkspaceError('%s: PLY body is shorter than its header says' % path)
    vertices = np.array([[float(w) for w in line.split()[:3]] for line in body[:n_vertices]],
                        dtype=float).reshape(-1, 3)
    rows = [[int(w) for w in line.split()] for line in body[n_vertices:]]
    if any(row[0] != 3 or len(row) != 4 for row in rows):
        raise WorkspaceError('%s: PLY faces must all be triangles' % path)
    faces = np.array([row[1:] for row in rows], dtype=np.intp).reshape(-1, 3)
    return vertices, faces
