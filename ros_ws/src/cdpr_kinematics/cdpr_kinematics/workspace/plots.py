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
Pictures of the workspace: 3-D hulls (like Fig. 6 of the paper) and z-slices (PNG).

matplotlib with the non-interactive Agg backend; nothing is shown on screen.
Lengths are drawn in metres in the base frame T_A (origin at the centre of the
base cuboid, z up).
"""

from cdpr_kinematics.geometry import base_attachment_points
import matplotlib
matplotlib.use('Agg')
from matplotlib import pyplot  # noqa: E402  (after selecting the backend)
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
import numpy as np  # noqa: E402

_CUBOID_EDGES = ((0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4),
                 (0, 4), (1, 5), (2, 6), (3, 7))


def _cuboid_corners(bounds):
    return np.array([[x, y, z] for x in bounds[:, 0] for y in bounds[:, 1]
                     for z in bounds[:, 2]])


def _draw_hull(ax, hull, params, title):
    triangles = hull.vertices[hull.faces]
    heights = triangles[:, :, 2].mean(axis=1)
    span = np.ptp(heights) if np.ptp(heights) > 0 else 1.0
    colours = pyplot.get_cmap('viridis')((heights - heights.min()) / span)
    # Simple shading: darker where the facet faces away from a light above-left.
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    light = np.array([-0.4, -0.6, 0.7]) / np.linalg.norm([-0.4, -0.6, 0.7])
    shade = 0.55 + 0.45 * np.clip(normals @ light, 0.0, 1.0)
    colours[:, :3] *= shade[:, None]
    ax.add_collection3d(Poly3DCollection(triangles, facecolors=colours, edgecolors='none',
                                         alpha=0.95))
    corners = _cuboid_corners(hull.bounds)
    for a, b in _CUBOID_EDGES:
        ax.plot(*zip(corners[a], corners[b]), color='0.4', linewidth=0.8)
    if params is not None:
        anchors = base_attachment_points(params).reshape(-1, 3)
        ax.scatter(anchors[:, 0], anchors[:, 1], anchors[:, 2], color='crimson', s=10,
                   depthshade=False, label='cable anchors A_ij')
    lower, upper = hull.bounds
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    ax.set_zlim(lower[2], upper[2])
    ax.set_box_aspect(upper - lower)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.view_init(elev=22, azim=-58)
    ax.set_title('%s\nV = %.4f m$^3$ (%.1f %% of the base)'
                 % (title, hull.volume, 100.0 * hull.fraction), fontsize=10)


def plot_hull(hull, path, params=None, title='Dynamic feasible workspace'):
    """
    Write a 3-D rendering of one hull as PNG.

    Parameters
    ----------
    hull : WorkspaceHull
        The hull.
    path : str or path-like
        Output PNG.
    params : RobotParams, optional
        Draws the cable anchors when given.
    title : str
        Figure title.

    """
    figure = pyplot.figure(figsize=(7.0, 6.0), dpi=110)
    ax = figure.add_subplot(projection='3d')
    _draw_hull(ax, hull, params, title)
    figure.tight_layout()
    figure.savefig(path)
    pyplot.close(figure)


def plot_hulls(hulls, path, params=None, titles=None):
    """
    Write the hulls of several scenarios side by side (like Fig. 6) as PNG.

    Parameters
    ----------
    hulls : dict
        Name -> WorkspaceHull.
    path : str or path-like
        Output PNG.
    params : RobotParams, optional
        Draws the cable anchors when given.
    titles : dict, optional
        Name -> subplot title.

    """
    n = len(hulls)
    columns = 2 if n > 1 else 1
    rows = (n + columns - 1) // columns
    figure = pyplot.figure(figsize=(6.0 * columns, 5.2 * rows), dpi=100)
    for k, (name, hull) in enumerate(hulls.items()):
        ax = figure.add_subplot(rows, columns, k + 1, projection='3d')
        label = '(%s) %s' % ('abcdefghij'[k % 10], (titles or {}).get(name, name))
        _draw_hull(ax, hull, params, label)
    figure.tight_layout()
    figure.savefig(path)
    pyplot.close(figure)


def plot_slices(slices, bounds, path, title='Workspace z-slices', hull=None):
    """
    Write horizontal slices of the workspace as PNG.

    Parameters
    ----------
    slices : sequence of (z, x, y, mask)
        Height [m], cell-centre coordinates x (nx,), y (ny,) [m] and the feasibility
        mask (nx, ny).
    bounds : ndarray, shape (2, 3)
        Base cuboid [m] (drawn as the frame of each slice).
    path : str or path-like
        Output PNG.
    title : str
        Figure title.
    hull : WorkspaceHull, optional
        Its section at each height is drawn as a line for comparison.

    """
    n = len(slices)
    columns = min(n, 3)
    rows = (n + columns - 1) // columns
    figure, axes = pyplot.subplots(rows, columns, figsize=(4.2 * columns, 4.0 * rows + 0.6),
                                   dpi=100, squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax, (z, x, y, mask) in zip(axes.ravel(), slices):
        dx = x[1] - x[0] if len(x) > 1 else 1.0
        dy = y[1] - y[0] if len(y) > 1 else 1.0
        ax.imshow(mask.T, origin='lower', cmap='Greens', vmin=-0.3, vmax=1.3,
                  extent=(x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2),
                  interpolation='nearest')
        ax.plot([bounds[0, 0], bounds[1, 0], bounds[1, 0], bounds[0, 0], bounds[0, 0]],
                [bounds[0, 1], bounds[0, 1], bounds[1, 1], bounds[1, 1], bounds[0, 1]],
                color='0.3', linewidth=1.0)
        if hull is not None:
            _draw_hull_section(ax, hull, z)
        area = np.count_nonzero(mask) * dx * dy
        ax.set_title('z = %+.3f m: %.3f m$^2$ feasible' % (z, area), fontsize=10)
        ax.set_xlabel('x [m]')
        ax.set_ylabel('y [m]')
        ax.set_aspect('equal')
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path)
    pyplot.close(figure)


def _draw_hull_section(ax, hull, z):
    """Draw the intersection of the hull's triangles with the plane at height z."""
    triangles = hull.vertices[hull.faces]
    segments = []
    for tri in triangles:
        h = tri[:, 2] - z
        points = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (h[a] < 0.0) != (h[b] < 0.0):
                s = h[a] / (h[a] - h[b])
                points.append(tri[a] + s * (tri[b] - tri[a]))
        if len(points) == 2:
            segments.append(points)
    for p0, p1 in segments:
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color='navy', linewidth=1.0)


def plot_rotation_map(rotation_map, bounds, path, title='Rotation map'):
    """
    Write the reachable end-effector rotation over a grid at one height as PNG.

    Parameters
    ----------
    rotation_map : RotationMap
        The map (:func:`cdpr_kinematics.workspace.rotation_map.rotation_map`).
    bounds : ndarray, shape (2, 3)
        Base cuboid [m] (drawn as the frame).
    path : str or path-like
        Output PNG.
    title : str
        Figure title.

    """
    span = np.degrees(rotation_map.phi_range())                   # (nx, ny), NaN: none
    x, y = rotation_map.x, rotation_map.y
    dx = x[1] - x[0] if len(x) > 1 else 1.0
    dy = y[1] - y[0] if len(y) > 1 else 1.0
    figure, ax = pyplot.subplots(figsize=(6.4, 5.4), dpi=110)
    cmap = pyplot.get_cmap('viridis').with_extremes(bad='0.85')
    top = max(360.0, float(np.nanmax(span)) if np.any(np.isfinite(span)) else 360.0)
    image = ax.imshow(np.ma.masked_invalid(span).T, origin='lower', cmap=cmap, vmin=0.0,
                      vmax=top, interpolation='nearest',
                      extent=(x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2))
    if np.any(span >= 360.0 - 1e-9):
        ax.contour(x, y, (np.nan_to_num(span, nan=0.0) >= 360.0 - 1e-9).T.astype(float),
                   levels=[0.5], colors='white', linewidths=1.0)
    ax.plot([bounds[0, 0], bounds[1, 0], bounds[1, 0], bounds[0, 0], bounds[0, 0]],
            [bounds[0, 1], bounds[0, 1], bounds[1, 1], bounds[1, 1], bounds[0, 1]],
            color='0.3', linewidth=1.0)
    bar = figure.colorbar(image, ax=ax)
    bar.set_label('widest feasible phi interval [deg] (white line: 360 deg)')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_aspect('equal')
    ax.set_title('%s\nz = %+.3f m, psi = %.3g rad; full turn on %.3f m$^2$ (grey: none)'
                 % (title, rotation_map.z, rotation_map.psi, rotation_map.full_turn_area()),
                 fontsize=9)
    figure.tight_layout()
    figure.savefig(path)
    pyplot.close(figure)
