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
Rotation map: where the end-effector can turn, and how far (Section 5, Eq. 6, Eq. 63).

For every (x, y) of a grid over the base at height z (psi fixed), the feasible
set of the internal angle theta under the criterion of Eq. (63) (tensions for
every vertex of the acceleration box, Eq. 61-62, and n_c = 0) is computed on a
lattice of ``theta_cells + 1`` values spanning [theta_min, theta_max]. The
end-effector angle follows from Eq. (6), ``phi = psi + (eta - 1/2) theta +
const``, so a theta interval is a phi interval ``eta - 1/2`` times as wide.

Algorithm (all criterion calls are batched, a whole level at a time):

- M and G depend on (psi, theta) only (Eq. 56-58), so they are computed once
  per lattice value; a pose evaluation is then J (Eq. 32), one LU solve per
  pose (:func:`~.criterion.wrench_feasibility`) and, where the tensions are
  feasible, the compiled collision test. The result is that of
  :meth:`~.feasibility.WorkspaceCriterion.evaluate` at the lattice poses.
- Column of a point ("full"): theta at every ``coarse_theta_cells``-th lattice
  value, then bisection on the lattice between every two coarse samples that
  differ, so each interval end is exact on the lattice (a feasible or
  infeasible run shorter than the coarse step between two equal samples can
  be missed).
- Coarse to fine over (x, y): the grid of step ``spacing * 2**levels`` gets
  full columns. At each finer level, a new point whose parents (the 1, 2 or 4
  nodes of the coarser level around it) all have the same number of intervals
  takes brackets from them: the first index of a run within (min - 1, max] of
  the parents' first indices, the last within [min, max + 1). Two evaluations
  per end check the bracket (outside infeasible, inside feasible; one at the
  lattice's end), then bisection finds the end (no step where the parents
  agree); a failed check gives the point a full column. A point whose parents
  are all empty is empty without evaluation if no non-empty node of the
  coarser level lies within 1.5 of its steps in x and y, else it gets a full
  column.
- Cost at z = 0, 5 mm grid (58081 nodes), 257 theta values: about 2e5 to 3e5
  evaluations instead of 1.5e7 (``benchmarks/bench_workspace.py
  --rotation-map``).
"""

import dataclasses
import math
import time

from cdpr_kinematics.geometry import end_effector_angle
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.workspace.collision import DEFAULT_CLEARANCE
from cdpr_kinematics.workspace.criterion import required_wrench_terms, wrench_feasibility
from cdpr_kinematics.workspace.errors import WorkspaceError
from cdpr_kinematics.workspace.feasibility import WorkspaceCriterion
import numpy as np
from scipy.ndimage import maximum_filter

#: Poses per criterion call (bounds the memory of the 32-vertex boxes).
_CHUNK = 8192
#: Most intervals per column kept for the brackets of the finer levels.
_MAX_INTERVALS = 8
#: Fewest cells per axis of the coarsest grid of the coarse-to-fine scheme.
_MIN_COARSE_CELLS = 8
#: Largest mask (nodes times theta values) of a map (100 MB of booleans).
_MAX_CELLS = 1.0e8
#: Full +-180 deg turn of phi [rad].
FULL_TURN = 2.0 * math.pi


class LatticeCriterion:
    """
    The criterion of Eq. (63) at poses (x, y, z, psi, theta_k) of a theta lattice.

    Parameters
    ----------
    criterion : WorkspaceCriterion
        Box, tension limits, collisions and clearance.
    psi : float
        Platform orientation [rad].
    thetas : ndarray, shape (T,)
        Lattice of internal angles within [theta_min, theta_max] [rad].

    """

    def __init__(self, criterion, psi, thetas):
        """Precompute M and G (Eq. 56-58) per lattice angle."""
        self.criterion = criterion
        self.params = criterion.params
        self.psi = float(psi)
        self.thetas = np.asarray(thetas, dtype=float)
        q0 = np.zeros((self.thetas.size, 5))
        q0[:, 3] = self.psi
        q0[:, 4] = self.thetas
        # M X_dd + c + G with c = 0 at rest; depends on (psi, theta) only.
        self.wrench0, self.wrench_matrix = required_wrench_terms(q0, self.params)
        self.vertices = criterion.box.vertices()
        self.n_evaluations = 0

    def poses(self, x, y, z, k):
        """Return the (N, 5) lattice poses at x, y (N,) [m], height z [m], indices k (N,)."""
        q = np.empty((np.size(k), 5))
        q[:, 0] = x
        q[:, 1] = y
        q[:, 2] = z
        q[:, 3] = self.psi
        q[:, 4] = self.thetas[k]
        return q

    def __call__(self, x, y, z, k):
        """
        Return the criterion at (x, y, z, psi, thetas[k]).

        Parameters
        ----------
        x, y : ndarray, shape (N,)
            Positions inside the base [m].
        z : float
            Height [m].
        k : ndarray of int, shape (N,)
            Lattice indices.

        Returns
        -------
        ndarray of bool, shape (N,)
            True where feasible.

        """
        k = np.asarray(k, dtype=np.intp)
        out = np.zeros(k.size, dtype=bool)
        self.n_evaluations += k.size
        c = self.criterion
        for start in range(0, k.size, _CHUNK):
            part = slice(start, start + _CHUNK)
            q = self.poses(np.asarray(x)[part], np.asarray(y)[part], z, k[part])
            inside = np.all(np.abs(q[:, :3]) <= c.half_base, axis=-1)
            tension = wrench_feasibility(jacobian(q, self.params), self.wrench0[k[part]],
                                         self.wrench_matrix[k[part]], self.vertices,
                                         c.f_min, c.f_max)
            ok = tension.feasible & inside
            if c.collisions is not None and np.any(ok):
                index = np.flatnonzero(ok)
                ok[index] = ~c.collisions.check(q[index]).collides
            out[part] = ok
        return out


def _bisect(evaluate, i, j, low, high, value_low):
    """
    Narrow lattice brackets [low, high] with f(low) = value_low != f(high) to width 1.

    Indices -1 and T stand for virtual values outside the lattice and are never
    evaluated (the midpoint of a bracket of width >= 2 lies strictly inside).

    Returns
    -------
    low, high : ndarray of int, shape (N,)
        ``high - low == 1``.

    """
    low = low.copy()
    high = high.copy()
    while True:
        open_ = np.flatnonzero(high - low > 1)
        if open_.size == 0:
            return low, high
        mid = (low[open_] + high[open_]) // 2
        value = evaluate(i[open_], j[open_], mid)
        same = value == value_low[open_]
        low[open_[same]] = mid[same]
        high[open_[~same]] = mid[~same]


def _intervals(columns):
    """
    Return the feasible runs of lattice columns.

    Parameters
    ----------
    columns : ndarray of bool, shape (N, T)
        Feasibility on the theta lattice per point.

    Returns
    -------
    starts, ends : ndarray of int, shape (N, _MAX_INTERVALS)
        First and last feasible index of each run (-1 past the last run).
    count : ndarray of int, shape (N,)
        Number of runs (more than _MAX_INTERVALS: only the first ones kept).

    """
    n = columns.shape[0]
    padded = np.zeros((n, columns.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = columns
    change = np.diff(padded, axis=1)
    rows_s, pos_s = np.nonzero(change == 1)
    rows_e, pos_e = np.nonzero(change == -1)
    count = np.bincount(rows_s, minlength=n)
    rank = np.arange(rows_s.size) - np.repeat(np.cumsum(count) - count, count)
    keep = rank < _MAX_INTERVALS
    starts = np.full((n, _MAX_INTERVALS), -1, dtype=np.intp)
    ends = np.full((n, _MAX_INTERVALS), -1, dtype=np.intp)
    starts[rows_s[keep], rank[keep]] = pos_s[keep]
    ends[rows_e[keep], rank[keep]] = pos_e[keep] - 1
    return starts, ends, count


@dataclasses.dataclass(frozen=True)
class RotationMap:
    """
    Feasible internal angles theta (and end-effector angles phi) over a grid at one z.

    Attributes
    ----------
    x, y : ndarray, shapes (nx,), (ny,)
        Grid nodes [m].
    z, psi : float
        Height [m] and platform orientation [rad].
    thetas : ndarray, shape (T,)
        Lattice of theta [rad]; phis (T,) the end-effector angles of Eq. (6) [rad].
    mask : ndarray of bool, shape (nx, ny, T)
        True where (x, y, z, psi, thetas[k]) is feasible.
    eta : float
        Gearbox ratio of Eq. (6) [-].
    n_evaluations : int
        Criterion evaluations used.
    elapsed : float
        Computation time [s].
    full_columns : int
        Points that got a full column (the rest were bracketed or skipped).
    cpu_time : float
        Processor time of the computation [s] (``elapsed`` includes waiting
        for a shared processor).

    """

    x: np.ndarray
    y: np.ndarray
    z: float
    psi: float
    thetas: np.ndarray
    phis: np.ndarray
    mask: np.ndarray
    eta: float
    n_evaluations: int
    elapsed: float
    full_columns: int
    cpu_time: float = float('nan')

    @property
    def theta_step(self):
        """Lattice step of theta [rad]."""
        return float(self.thetas[1] - self.thetas[0])

    def widest_run(self):
        """
        Return the widest feasible run of theta per point.

        Returns
        -------
        ndarray of int, shape (nx, ny, 2)
            First and last lattice index of the widest run ((-1, -2): none).

        """
        nx, ny, t = self.mask.shape
        starts, ends, count = _intervals(self.mask.reshape(nx * ny, t))
        width = np.where(starts >= 0, ends - starts, -1)
        best = np.argmax(width, axis=1)
        rows = np.arange(nx * ny)
        out = np.stack([starts[rows, best], ends[rows, best]], axis=-1)
        out[count == 0] = (-1, -2)
        return out.reshape(nx, ny, 2)

    def phi_range(self):
        """
        Return the reachable phi range per point [rad], shape (nx, ny).

        The width of the widest feasible interval of phi (a continuous turn of
        the end-effector at this position), ``(eta - 1/2)`` times the width of
        the theta run, Eq. (6); NaN where no theta is feasible.
        """
        run = self.widest_run()
        width = (run[..., 1] - run[..., 0]) * self.theta_step * (self.eta - 0.5)
        return np.where(run[..., 0] >= 0, np.abs(width), np.nan)

    def full_turn_area(self):
        """Return the area [m^2] where a full +-180 deg turn of phi is feasible."""
        span = self.phi_range()
        dx = self.x[1] - self.x[0] if self.x.size > 1 else 0.0
        dy = self.y[1] - self.y[0] if self.y.size > 1 else 0.0
        return float(np.count_nonzero(span >= FULL_TURN - 1e-12)) * dx * dy

    def intervals(self, i, j):
        """
        Return the feasible intervals at node (i, j).

        Returns
        -------
        list of dict
            ``theta_rad`` [lo, hi] and ``phi_rad`` [lo, hi] (Eq. 6), ascending.

        """
        starts, ends, count = _intervals(self.mask[i, j][None, :])
        out = []
        for k in range(min(int(count[0]), _MAX_INTERVALS)):
            lo, hi = self.thetas[starts[0, k]], self.thetas[ends[0, k]]
            a, b = self.phis[starts[0, k]], self.phis[ends[0, k]]
            out.append({'theta_rad': [float(lo), float(hi)],
                        'phi_rad': [float(min(a, b)), float(max(a, b))]})
        return out

    def as_dict(self):
        """Return the map as JSON-ready lists (SI, plus the phi range in degrees)."""
        span = np.degrees(self.phi_range())
        nx, ny, t = self.mask.shape
        starts, ends, count = _intervals(self.mask.reshape(nx * ny, t))
        theta_lo, theta_hi = self.thetas[starts], self.thetas[ends]
        phi_a, phi_b = self.phis[starts], self.phis[ends]
        phi_lo, phi_hi = np.minimum(phi_a, phi_b), np.maximum(phi_a, phi_b)
        points = []
        for flat in np.flatnonzero(count):
            n = min(int(count[flat]), _MAX_INTERVALS)
            points.append({
                'x_m': float(self.x[flat // ny]), 'y_m': float(self.y[flat % ny]),
                'theta_rad': np.stack([theta_lo[flat, :n], theta_hi[flat, :n]], -1).tolist(),
                'phi_rad': np.stack([phi_lo[flat, :n], phi_hi[flat, :n]], -1).tolist()})
        return {
            'z_m': self.z, 'psi_rad': self.psi, 'x_m': self.x.tolist(), 'y_m': self.y.tolist(),
            'theta_step_rad': self.theta_step,
            'phi_step_deg': math.degrees(self.theta_step * (self.eta - 0.5)),
            'phi_range_deg': np.where(np.isfinite(span), np.round(span, 3), None).tolist(),
            'full_turn_area_m2': self.full_turn_area(),
            'feasible_area_m2': self.feasible_area(),
            'n_evaluations': self.n_evaluations, 'full_columns': self.full_columns,
            'time_s': self.elapsed, 'cpu_time_s': self.cpu_time,
            'points': points,
        }

    def feasible_area(self):
        """Return the area [m^2] where some theta of the lattice is feasible."""
        dx = self.x[1] - self.x[0] if self.x.size > 1 else 0.0
        dy = self.y[1] - self.y[0] if self.y.size > 1 else 0.0
        return float(np.count_nonzero(np.any(self.mask, axis=-1))) * dx * dy


def theta_lattice(params, theta_cells):
    """Return ``theta_cells + 1`` angles from theta_min to theta_max [rad], shape (T,)."""
    return np.linspace(params.theta_min, params.theta_max, int(theta_cells) + 1)


def _grid_cells(width, spacing):
    """Return the number of grid cells of about ``spacing`` over ``width`` [m]."""
    return max(1, int(round(width / spacing)))


def _usable_levels(cells, levels):
    """
    Return the coarse-to-fine levels that fit grids of ``cells`` cells per axis.

    A level halves the cell count, which must stay whole, and the coarsest
    grid keeps at least :data:`_MIN_COARSE_CELLS` cells per axis (a coarser
    one would see too little of the workspace to bracket the rest).
    """
    while levels > 0 and any(n % 2 ** levels or n // 2 ** levels < _MIN_COARSE_CELLS
                             for n in cells):
        levels -= 1
    return levels


class _ColumnSolver:
    """Full and bracketed columns of lattice points (i, j) at one height."""

    def __init__(self, lattice, x, y, z, coarse):
        self.lattice = lattice
        self.x, self.y, self.z = x, y, z
        self.t = lattice.thetas.size
        self.coarse = coarse

    def evaluate(self, i, j, k):
        return self.lattice(self.x[i], self.y[j], self.z, k)

    def full(self, i, j):
        """Return the columns (N, T) of points (i, j) from coarse samples and bisection."""
        samples = np.arange(0, self.t, self.coarse)
        if samples[-1] != self.t - 1:
            samples = np.append(samples, self.t - 1)
        n, s = i.size, samples.size
        value = self.evaluate(np.repeat(i, s), np.repeat(j, s),
                              np.tile(samples, n)).reshape(n, s)
        # Lattice value between samples: that of the sample at or before it.
        owner = np.searchsorted(samples, np.arange(self.t), side='right') - 1
        columns = value[:, owner]
        point, seg = np.nonzero(value[:, :-1] != value[:, 1:])
        if point.size:
            low, high = _bisect(self.evaluate, i[point], j[point], samples[seg],
                                samples[seg + 1], value[point, seg])
            after = value[point, seg + 1]
            for p, h, stop, v in zip(point, high, samples[seg + 1], after):
                columns[p, h:stop] = v
        return columns

    def bracketed(self, i, j, lo_min, lo_max, hi_min, hi_max):
        """
        Return columns of points whose runs are bracketed, and the failed points.

        Parameters
        ----------
        i, j : ndarray of int, shape (N,)
            Grid node indices.
        lo_min, lo_max, hi_min, hi_max : ndarray of int, shape (N, n)
            Bracket of the first and last index of each of the n runs.

        Returns
        -------
        columns : ndarray of bool, shape (N, T)
        failed : ndarray of bool, shape (N,)
            Brackets that did not hold (columns meaningless there).

        """
        t = self.t
        n_points, n_runs = lo_min.shape
        a = lo_min - 1                          # infeasible (or virtual -1)
        b = lo_max                              # feasible
        c = hi_min                              # feasible
        d = hi_max + 1                          # infeasible (or virtual t)
        order_ok = np.ones(n_points, dtype=bool)
        if n_runs > 1:
            order_ok &= np.all(d[:, :-1] <= a[:, 1:], axis=1)
        ii = np.repeat(i, n_runs)
        jj = np.repeat(j, n_runs)
        checks = [(a.ravel(), False), (b.ravel(), True), (c.ravel(), True), (d.ravel(), False)]
        failed = ~order_ok
        for index, expected in checks:
            real = (index >= 0) & (index < t)
            value = np.full(index.size, expected)
            if np.any(real):
                value[real] = self.evaluate(ii[real], jj[real], index[real])
            failed |= np.any((value != expected).reshape(n_points, n_runs), axis=1)
        keep = np.repeat(~failed, n_runs)
        columns = np.zeros((n_points, t), dtype=bool)
        if np.any(keep):
            _, first = _bisect(self.evaluate, ii[keep], jj[keep], a.ravel()[keep],
                               b.ravel()[keep], np.zeros(int(keep.sum()), dtype=bool))
            last, _ = _bisect(self.evaluate, ii[keep], jj[keep], c.ravel()[keep],
                              d.ravel()[keep], np.ones(int(keep.sum()), dtype=bool))
            k = np.arange(t)
            rows = np.repeat(np.arange(n_points), n_runs)[keep]
            inside = (k >= first[:, None]) & (k <= last[:, None])
            if n_runs == 1:
                columns[rows] = inside
            else:
                np.logical_or.at(columns, rows, inside)
        return columns, failed


def rotation_map(params, z=0.0, box=None, psi=0.0, spacing=0.005, collisions=True,
                 clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None, reference_pose=None,
                 theta_cells=256, coarse_theta_cells=16, levels=3, bounds=None):
    """
    Compute the feasible theta (and phi, Eq. 6) intervals over a grid at height z.

    Parameters
    ----------
    params : RobotParams
        Model parameters (base, theta range, eta of Eq. 6).
    z : float
        Height of the map [m], inside the base.
    box : AccelerationBox, optional
        Required accelerations, Eq. (61); default static.
    psi : float
        Platform orientation [rad].
    spacing : float
        Grid step over x and y [m] (rounded to whole cells).
    collisions, clearance, f_min, f_max, reference_pose
        As :class:`~.feasibility.WorkspaceCriterion` (clearance None: the
        cable diameter; 0: the paper's centre lines).
    theta_cells : int
        Lattice cells over [theta_min, theta_max] (resolution of the ends).
    coarse_theta_cells : int
        Lattice cells between the coarse samples of a full column.
    levels : int
        Coarse-to-fine levels over (x, y): the coarsest grid has step
        ``spacing * 2**levels``; 0 gives every point a full column. Fewer are
        used where the cell count is not divisible or the coarsest grid would
        have fewer than 8 cells per axis.
    bounds : array_like, shape (2, 2), optional
        (x, y) lower and upper corner of the grid [m] (clipped to the base);
        default the base.

    Returns
    -------
    RotationMap
        The lattice mask per grid node.

    Raises
    ------
    WorkspaceError
        For bad settings.

    """
    started = time.perf_counter()
    cpu_started = time.process_time()
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
    for name, value in (('z', z), ('psi', psi), ('spacing', spacing)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
            raise WorkspaceError('rotation map %s must be a finite number, got %r'
                                 % (name, value))
    if abs(z) > half[2]:
        raise WorkspaceError('rotation map height z = %g m outside the base [%g, %g] m'
                             % (z, -half[2], half[2]))
    if not 1e-4 <= spacing <= 0.5:
        raise WorkspaceError('rotation map spacing must be in [1e-4, 0.5] m, got %g' % spacing)
    if not (int(theta_cells) >= 2 and 1 <= int(coarse_theta_cells) <= int(theta_cells)
            and 0 <= int(levels) <= 6):
        raise WorkspaceError('need theta_cells >= 2, 1 <= coarse_theta_cells <= theta_cells '
                             'and 0 <= levels <= 6')
    criterion = WorkspaceCriterion(params, box, f_min, f_max, collisions, clearance,
                                   reference_pose)
    thetas = theta_lattice(params, theta_cells)
    lattice = LatticeCriterion(criterion, psi, thetas)
    if bounds is None:
        bounds = -half[None, :2] * [[1.0], [-1.0]]
    bounds = np.clip(np.asarray(bounds, dtype=float).reshape(2, 2), -half[:2], half[:2])
    if not np.all(bounds[1] > bounds[0]):
        raise WorkspaceError('rotation map bounds must have lower < upper inside the base')
    cells = [_grid_cells(bounds[1, k] - bounds[0, k], spacing) for k in (0, 1)]
    x, y = (np.linspace(bounds[0, k], bounds[1, k], cells[k] + 1) for k in (0, 1))
    levels = _usable_levels(cells, int(levels))
    t = thetas.size
    if x.size * y.size * t > _MAX_CELLS:
        raise WorkspaceError('rotation map of %d x %d nodes and %d theta values is too large '
                             '(at most %g cells); increase the spacing or reduce theta_cells'
                             % (x.size, y.size, t, _MAX_CELLS))
    solver = _ColumnSolver(lattice, x, y, float(z), int(coarse_theta_cells))
    mask = np.zeros((x.size, y.size, t), dtype=bool)
    starts = np.full((x.size, y.size, _MAX_INTERVALS), -1, dtype=np.intp)
    ends = np.full_like(starts, -1)
    count = np.zeros((x.size, y.size), dtype=np.intp)
    full_columns = 0

    def store(i, j, columns):
        mask[i, j] = columns
        s, e, c = _intervals(columns)
        starts[i, j], ends[i, j], count[i, j] = s, e, c

    step = 2 ** levels
    ii, jj = np.meshgrid(np.arange(0, x.size, step), np.arange(0, y.size, step),
                         indexing='ij')
    i0, j0 = ii.ravel(), jj.ravel()
    store(i0, j0, solver.full(i0, j0))
    full_columns += i0.size
    done = np.zeros((x.size, y.size), dtype=bool)
    done[i0, j0] = True
    while step > 1:
        parent_step, step = step, step // 2
        ii, jj = np.meshgrid(np.arange(0, x.size, step), np.arange(0, y.size, step),
                             indexing='ij')
        new = ~done[ii, jj]
        i, j = ii[new], jj[new]
        # Parents: the nodes of the coarser level around (i, j).
        pi = np.stack([(i // parent_step) * parent_step,
                       -(-i // parent_step) * parent_step], axis=1)
        pj = np.stack([(j // parent_step) * parent_step,
                       -(-j // parent_step) * parent_step], axis=1)
        pi4 = np.repeat(pi, 2, axis=1)
        pj4 = np.tile(pj, (1, 2))
        counts = count[pi4, pj4]                                 # (N, 4)
        same = np.all(counts == counts[:, :1], axis=1) & (counts[:, 0] <= _MAX_INTERVALS)
        n_runs = counts[:, 0]
        # Empty parents: skip unless a non-empty coarser node is within one coarse step.
        coarse_nonempty = np.zeros_like(done)
        coarse_nonempty[::parent_step, ::parent_step] = count[::parent_step,
                                                              ::parent_step] > 0
        near = _dilate(coarse_nonempty, parent_step + step)[i, j]
        empty = same & (n_runs == 0) & ~near
        full = ~same | ((n_runs == 0) & near)
        for runs in np.unique(n_runs[same & (n_runs > 0)]):
            group = np.flatnonzero(same & (n_runs == runs))
            s = starts[pi4[group], pj4[group], :runs]            # (G, 4, runs)
            e = ends[pi4[group], pj4[group], :runs]
            columns, failed = solver.bracketed(i[group], j[group], s.min(axis=1),
                                               s.max(axis=1), e.min(axis=1), e.max(axis=1))
            ok = ~failed
            store(i[group[ok]], j[group[ok]], columns[ok])
            full[group[failed]] = True
        index = np.flatnonzero(full)
        if index.size:
            store(i[index], j[index], solver.full(i[index], j[index]))
            full_columns += index.size
        store(i[empty], j[empty], np.zeros((int(empty.sum()), t), dtype=bool))
        done[ii, jj] = True
    phis = end_effector_angle(np.full(t, float(psi)), thetas, params)
    return RotationMap(x=x, y=y, z=float(z), psi=float(psi), thetas=thetas, phis=phis,
                       mask=mask, eta=float(params.eta), n_evaluations=lattice.n_evaluations,
                       elapsed=time.perf_counter() - started, full_columns=full_columns,
                       cpu_time=time.process_time() - cpu_started)


def _dilate(marks, radius):
    """Return marks (nx, ny) grown by ``radius`` nodes in x and y (square neighbourhood)."""
    return maximum_filter(marks.astype(np.uint8), size=2 * radius + 1, mode='constant') > 0


def feasible_theta_intervals(params, position, psi, box=None, collisions=True,
                             clearance=DEFAULT_CLEARANCE, f_min=None, f_max=None,
                             reference_pose=None, theta_cells=256, coarse_theta_cells=16):
    """
    Return the feasible theta intervals at one position (the column of :func:`rotation_map`).

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    position : array_like, shape (3,)
        P inside the base [m].
    psi : float
        Platform orientation [rad].
    box, collisions, clearance, f_min, f_max, reference_pose, theta_cells, coarse_theta_cells
        As :func:`rotation_map`.

    Returns
    -------
    theta : ndarray, shape (n, 2)
        Feasible intervals [rad] (lattice values), ascending.
    phi : ndarray, shape (n, 2)
        The same as end-effector angles, Eq. (6) [rad], each [low, high].

    """
    position = np.asarray(position, dtype=float)
    criterion = WorkspaceCriterion(params, box, f_min, f_max, collisions, clearance,
                                   reference_pose)
    thetas = theta_lattice(params, theta_cells)
    lattice = LatticeCriterion(criterion, psi, thetas)
    solver = _ColumnSolver(lattice, position[:1], position[1:2], float(position[2]),
                           int(coarse_theta_cells))
    column = solver.full(np.zeros(1, dtype=np.intp), np.zeros(1, dtype=np.intp))
    s, e, c = _intervals(column)
    n = min(int(c[0]), _MAX_INTERVALS)
    theta = np.stack([thetas[s[0, :n]], thetas[e[0, :n]]], axis=-1).reshape(n, 2)
    phi = end_effector_angle(np.full(theta.shape, float(psi)), theta, params)
    return theta, np.sort(phi, axis=-1)


def brute_force_columns(params, points, psi, thetas, box=None, collisions=True,
                        clearance=DEFAULT_CLEARANCE, reference_pose=None):
    """
    Return the criterion at every (point, theta) by :meth:`WorkspaceCriterion.evaluate`.

    The reference of the tests: no lattice shortcuts, no brackets.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    points : array_like, shape (N, 3)
        Positions [m].
    psi : float
        Orientation [rad].
    thetas : array_like, shape (T,)
        Internal angles [rad].
    box, collisions, clearance, reference_pose
        As :func:`rotation_map`.

    Returns
    -------
    ndarray of bool, shape (N, T)

    """
    points = np.asarray(points, dtype=float)
    thetas = np.asarray(thetas, dtype=float)
    criterion = WorkspaceCriterion(params, box, None, None, collisions, clearance,
                                   reference_pose)
    q = np.zeros((points.shape[0], thetas.size, 5))
    q[..., :3] = points[:, None, :]
    q[..., 3] = psi
    q[..., 4] = thetas
    return criterion.evaluate(q).feasible


__all__ = ['FULL_TURN', 'LatticeCriterion', 'RotationMap', 'brute_force_columns',
           'feasible_theta_intervals', 'rotation_map', 'theta_lattice']
