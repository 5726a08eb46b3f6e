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
Workspace on a regular grid of cell centres: cross-checks, slices, any shape.

The base cuboid is split into cells of (about) the requested spacing; the
criterion is evaluated at every cell centre, in chunks of one vectorised call.
The volume estimate is the number of feasible cells times the cell volume; its
error is bounded by the volume of the cells cut by the boundary, about
``surface * spacing``.
"""

import dataclasses

from cdpr_kinematics.workspace.errors import WorkspaceError
import numpy as np

#: Points per predicate call.
_CHUNK = 16384


def _cell_centres(lower, upper, spacing):
    n = max(1, int(round((upper - lower) / spacing)))
    width = (upper - lower) / n
    return lower + (np.arange(n) + 0.5) * width, width


@dataclasses.dataclass(frozen=True)
class GridWorkspace:
    """
    Feasibility on a grid of cell centres.

    Attributes
    ----------
    x, y, z : ndarray, shapes (nx,), (ny,), (nz,)
        Cell-centre coordinates [m].
    mask : ndarray of bool, shape (nx, ny, nz)
        True where the cell centre is feasible.
    cell_size : ndarray, shape (3,)
        Cell edge lengths [m].
    bounds : ndarray, shape (2, 3)
        The gridded cuboid [m].

    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    mask: np.ndarray
    cell_size: np.ndarray
    bounds: np.ndarray

    @property
    def cell_volume(self):
        """Volume of one cell [m^3]."""
        return float(np.prod(self.cell_size))

    @property
    def volume(self):
        """Feasible volume estimate [m^3] (feasible cells times the cell volume)."""
        return float(np.count_nonzero(self.mask)) * self.cell_volume

    @property
    def fraction(self):
        """Feasible fraction of the gridded cuboid [-]."""
        return float(np.count_nonzero(self.mask)) / self.mask.size

    def boundary_cell_volume(self):
        """
        Return the volume of the cells next to a feasibility change [m^3].

        A cell counts when a face neighbour differs from it; the volume error
        of :attr:`volume` is of the order of half this value.
        """
        mask = self.mask
        edge = np.zeros_like(mask)
        for axis in range(3):
            diff = np.diff(mask, axis=axis)
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis] = slice(0, -1)
            hi[axis] = slice(1, None)
            edge[tuple(lo)] |= diff
            edge[tuple(hi)] |= diff
        return float(np.count_nonzero(edge)) * self.cell_volume


def grid_points(bounds, spacing):
    """
    Return the cell centres of a cuboid split into cells of about ``spacing``.

    Parameters
    ----------
    bounds : array_like, shape (2, 3)
        Lower and upper corner [m].
    spacing : float or array_like, shape (3,)
        Requested cell edge [m] (rounded so that whole cells fill the cuboid).

    Returns
    -------
    axes : tuple of three ndarrays
        Cell-centre coordinates along x, y, z [m].
    cell_size : ndarray, shape (3,)
        Actual cell edges [m].

    """
    bounds = np.asarray(bounds, dtype=float)
    if bounds.shape != (2, 3) or not np.all(np.isfinite(bounds)) \
            or not np.all(bounds[1] > bounds[0]):
        raise WorkspaceError('grid bounds must be finite, shape (2, 3), lower < upper')
    spacing = np.broadcast_to(np.asarray(spacing, dtype=float), (3,))
    if not np.all(np.isfinite(spacing)) or np.any(spacing <= 0.0):
        raise WorkspaceError('grid spacing must be positive metres, got %r' % (spacing.tolist(),))
    counts = (bounds[1] - bounds[0]) / spacing
    if np.prod(np.maximum(counts, 1.0)) > 5e7:
        raise WorkspaceError('grid of %d cells is too fine (at most 5e7); increase the spacing'
                             % int(np.prod(counts)))
    axes, sizes = zip(*(_cell_centres(bounds[0, k], bounds[1, k], spacing[k])
                        for k in range(3)))
    return axes, np.array(sizes)


def evaluate_points(predicate, points):
    """Evaluate a vectorised predicate on points (N, 3) [m] in chunks; return bool (N,)."""
    points = np.asarray(points, dtype=float)
    out = np.empty(points.shape[0], dtype=bool)
    for start in range(0, points.shape[0], _CHUNK):
        chunk = points[start:start + _CHUNK]
        out[start:start + _CHUNK] = np.asarray(predicate(chunk), dtype=bool)
    return out


def grid_from_predicate(predicate, bounds, spacing):
    """
    Evaluate a point predicate on the cell centres of a cuboid.

    Parameters
    ----------
    predicate : callable
        ``predicate(points (N, 3)) -> bool (N,)`` [m].
    bounds : array_like, shape (2, 3)
        The cuboid [m].
    spacing : float or array_like, shape (3,)
        Cell edge [m].

    Returns
    -------
    GridWorkspace
        The feasibility mask.

    """
    (x, y, z), cell_size = grid_points(bounds, spacing)
    points = np.stack(np.meshgrid(x, y, z, indexing='ij'), axis=-1).reshape(-1, 3)
    mask = evaluate_points(predicate, points).reshape(len(x), len(y), len(z))
    return GridWorkspace(x=x, y=y, z=z, mask=mask, cell_size=cell_size,
                         bounds=np.asarray(bounds, dtype=float))


def slice_from_predicate(predicate, z, bounds, spacing):
    """
    Evaluate a point predicate on a horizontal slice at height ``z``.

    Parameters
    ----------
    predicate : callable
        ``predicate(points (N, 3)) -> bool (N,)`` [m].
    z : float
        Height of the slice [m].
    bounds : array_like, shape (2, 3)
        The cuboid whose x-y extent is sliced [m].
    spacing : float
        Cell edge in x and y [m].

    Returns
    -------
    x : ndarray, shape (nx,)
        Cell-centre x [m].
    y : ndarray, shape (ny,)
        Cell-centre y [m].
    mask : ndarray of bool, shape (nx, ny)
        True where feasible.

    """
    bounds = np.asarray(bounds, dtype=float)
    if not np.isfinite(z):
        raise WorkspaceError('slice height must be finite, got %r' % (z,))
    (x, y, _), _ = grid_points(
        np.array([[bounds[0, 0], bounds[0, 1], 0.0], [bounds[1, 0], bounds[1, 1], 1.0]]),
        [spacing, spacing, 1.0])
    xx, yy = np.meshgrid(x, y, indexing='ij')
    points = np.stack([xx, yy, np.full_like(xx, float(z))], axis=-1).reshape(-1, 3)
    return x, y, evaluate_points(predicate, points).reshape(len(x), len(y))
