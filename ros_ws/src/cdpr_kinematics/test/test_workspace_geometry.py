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
"""Geometry of the workspace tools: icosphere, mesh measures, ray search, grid, mesh files."""

from cdpr_kinematics.workspace.errors import CentreError, WorkspaceError
from cdpr_kinematics.workspace.grid import grid_from_predicate, slice_from_predicate
from cdpr_kinematics.workspace.hull import box_exit_distances, hull_from_predicate
from cdpr_kinematics.workspace.icosphere import icosphere, icosphere_level
from cdpr_kinematics.workspace.mesh_geometry import (
    mesh_bounding_box, mesh_centroid, mesh_surface_area, mesh_volume, tetrahedron_volumes)
from cdpr_kinematics.workspace.mesh_io import read_ply, read_stl, write_ply, write_stl
import numpy as np
import pytest


def _unit_cube():
    vertices = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = []
    for a, b, c, d in quads:
        faces += [(a, b, c), (a, c, d)]
    return vertices, np.array(faces)


def _ball(centre, radius):
    def inside(points):
        return np.linalg.norm(points - centre, axis=-1) <= radius
    return inside


@pytest.mark.parametrize('level', range(5))
def test_icosphere_counts_unit_length_and_closed_outward_surface(level):
    vertices, faces = icosphere(level)
    assert vertices.shape == (10 * 4 ** level + 2, 3)
    assert faces.shape == (20 * 4 ** level, 3)
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 1.0, rtol=1e-12)
    # Euler characteristic of a sphere and every edge shared by exactly two faces.
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), 1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    assert len(vertices) - len(counts) + len(faces) == 2
    assert np.all(tetrahedron_volumes(vertices, faces, np.zeros(3)) > 0.0)
    assert icosphere_level(len(vertices)) == level


def test_icosphere_rejects_bad_levels_and_counts():
    with pytest.raises(WorkspaceError, match='level'):
        icosphere(-1)
    with pytest.raises(WorkspaceError, match='level'):
        icosphere(2.0)
    with pytest.raises(WorkspaceError, match='642'):
        icosphere_level(600)


def test_unit_cube_volume_area_centroid_independent_of_origin():
    vertices, faces = _unit_cube()
    rng = np.random.default_rng(1)
    for origin in rng.uniform(-2.0, 3.0, size=(5, 3)):
        assert mesh_volume(vertices, faces, origin) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(mesh_centroid(vertices, faces, origin), 0.5, atol=1e-12)
    assert mesh_surface_area(vertices, faces) == pytest.approx(6.0, abs=1e-12)
    np.testing.assert_array_equal(mesh_bounding_box(vertices), [[0, 0, 0], [1, 1, 1]])
    # Reversing the orientation flips the sign of the volume.
    assert mesh_volume(vertices, faces[:, ::-1]) == pytest.approx(-1.0, abs=1e-12)


def test_mesh_measures_reject_malformed_meshes():
    vertices, faces = _unit_cube()
    with pytest.raises(WorkspaceError, match='shape'):
        mesh_volume(vertices[:, :2], faces)
    with pytest.raises(WorkspaceError, match='indices'):
        mesh_volume(vertices, faces + 8)
    with pytest.raises(WorkspaceError, match='finite'):
        mesh_volume(np.where(vertices > 0.5, np.nan, vertices), faces)


def test_hull_of_a_ball_converges_to_its_volume_from_below():
    centre, radius = np.array([0.05, -0.02, 0.01]), 0.3
    bounds = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    exact = 4.0 / 3.0 * np.pi * radius ** 3
    errors = []
    for n in (162, 642, 2562):
        hull = hull_from_predicate(_ball(centre, radius), centre + 0.01, bounds,
                                   n_directions=n, step=0.02, accuracy=1e-4)
        # Every boundary point is within the accuracy of the sphere.
        np.testing.assert_allclose(np.linalg.norm(hull.vertices - centre, axis=1), radius,
                                   atol=1e-4)
        assert not hull.clipped.any()
        errors.append((exact - hull.volume) / exact)
        np.testing.assert_allclose(hull.centroid, centre, atol=2e-3)
        assert hull.surface == pytest.approx(4.0 * np.pi * radius ** 2, rel=0.02)
        assert hull.fraction == pytest.approx(hull.volume / 8.0)
    # An inscribed polyhedron: relative error positive, shrinking about 4x per level.
    assert errors[0] > errors[1] > errors[2] > -1e-3
    assert errors[2] < 0.003


def test_hull_is_clipped_to_the_bounding_cuboid():
    bounds = np.array([[-0.6, -0.6, -0.4], [0.6, 0.6, 0.4]])
    hull = hull_from_predicate(lambda p: np.ones(len(p), bool), np.zeros(3), bounds,
                               n_directions=2562, step=0.05, accuracy=0.001)
    assert hull.clipped.all()
    assert np.all(hull.vertices >= bounds[0] - 1e-12)
    assert np.all(hull.vertices <= bounds[1] + 1e-12)
    # The star-shaped triangulation cuts the cuboid's edges: slightly below 1.
    assert 0.97 < hull.fraction <= 1.0
    np.testing.assert_allclose(hull.bbox, bounds, atol=1e-12)


def test_box_exit_distances_hit_the_faces():
    rng = np.random.default_rng(2)
    d = rng.normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    lower, upper = np.array([-1.0, -2.0, -0.5]), np.array([1.5, 2.0, 0.5])
    centre = np.array([0.2, 0.1, -0.1])
    t = box_exit_distances(centre, d, lower, upper)
    exit_points = centre + t[:, None] * d
    on_face = np.isclose(exit_points, lower) | np.isclose(exit_points, upper)
    assert np.all(on_face.any(axis=1))
    assert np.all(exit_points >= lower - 1e-12) and np.all(exit_points <= upper + 1e-12)


def test_hull_rejects_bad_centres_and_settings():
    bounds = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    ball = _ball(np.zeros(3), 0.5)
    with pytest.raises(CentreError, match='outside the base'):
        hull_from_predicate(ball, [0.0, 0.0, 1.5], bounds)
    with pytest.raises(CentreError, match='not feasible'):
        hull_from_predicate(ball, [0.0, 0.0, 0.8], bounds)
    with pytest.raises(CentreError, match='finite'):
        hull_from_predicate(ball, [0.0, np.nan, 0.0], bounds)
    with pytest.raises(WorkspaceError, match='accuracy'):
        hull_from_predicate(ball, np.zeros(3), bounds, accuracy=0.0)
    with pytest.raises(WorkspaceError, match='accuracy'):
        hull_from_predicate(ball, np.zeros(3), bounds, step=0.01, accuracy=0.02)
    with pytest.raises(WorkspaceError, match='directions'):
        hull_from_predicate(ball, np.zeros(3), bounds, n_directions=100)
    with pytest.raises(WorkspaceError, match='bounds'):
        hull_from_predicate(ball, np.zeros(3), bounds[::-1])


def test_grid_volume_of_a_ball_within_its_boundary_cells():
    centre, radius = np.array([0.1, 0.0, -0.05]), 0.35
    bounds = np.array([[-0.6, -0.6, -0.4], [0.6, 0.6, 0.4]])
    grid = grid_from_predicate(_ball(centre, radius), bounds, 0.02)
    exact = 4.0 / 3.0 * np.pi * radius ** 3
    assert grid.mask.shape == (60, 60, 40)
    assert abs(grid.volume - exact) <= 0.5 * grid.boundary_cell_volume()
    assert abs(grid.volume - exact) / exact < 0.01
    x, y, mask = slice_from_predicate(_ball(centre, radius), -0.05, bounds, 0.01)
    area = np.count_nonzero(mask) * 1e-4
    assert area == pytest.approx(np.pi * radius ** 2, rel=0.01)
    assert mask.shape == (len(x), len(y)) == (120, 120)


def test_grid_rejects_bad_spacing():
    bounds = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    with pytest.raises(WorkspaceError, match='spacing'):
        grid_from_predicate(_ball(np.zeros(3), 0.5), bounds, -0.1)
    with pytest.raises(WorkspaceError, match='too fine'):
        grid_from_predicate(_ball(np.zeros(3), 0.5), bounds, 1e-4)


def test_stl_and_ply_round_trip_keep_the_volume(tmp_path):
    directions, faces = icosphere(2)
    rng = np.random.default_rng(3)
    vertices = directions * rng.uniform(0.2, 0.3, size=(len(directions), 1)) + [0.1, 0, 0.2]
    write_stl(tmp_path / 'hull.stl', vertices, faces)
    triangles, normals = read_stl(tmp_path / 'hull.stl')
    assert (tmp_path / 'hull.stl').stat().st_size == 84 + 50 * len(faces)
    np.testing.assert_allclose(triangles, vertices[faces], atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    # Stored normals point outwards: along the facet's offset from the centre.
    outward = np.einsum('fi,fi->f', normals, triangles.mean(axis=1) - [0.1, 0, 0.2])
    assert np.all(outward > 0)
    write_ply(tmp_path / 'hull.ply', vertices, faces)
    v2, f2 = read_ply(tmp_path / 'hull.ply')
    np.testing.assert_array_equal(f2, faces)
    np.testing.assert_allclose(v2, vertices, rtol=1e-8)
    assert mesh_volume(v2, f2) == pytest.approx(mesh_volume(vertices, faces), rel=1e-7)


def test_mesh_readers_reject_truncated_files(tmp_path):
    directions, faces = icosphere(1)
    write_stl(tmp_path / 'a.stl', directions, faces)
    data = (tmp_path / 'a.stl').read_bytes()
    (tmp_path / 'b.stl').write_bytes(data[:-10])
    with pytest.raises(WorkspaceError, match='bytes'):
        read_stl(tmp_path / 'b.stl')
    (tmp_path / 'c.ply').write_text('solid nothing\n')
    with pytest.raises(WorkspaceError, match='PLY'):
        read_ply(tmp_path / 'c.ply')
