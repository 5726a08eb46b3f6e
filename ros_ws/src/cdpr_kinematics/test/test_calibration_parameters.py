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
Calibration parameters (robot.calibration.*) in every model path.

The reference is re-derived here from the 12 physical cables with plain
numpy: the nominal points of Eq. (1)-(2), a pair's offsets on both of its
cables and a single's on a_i3/b_i3, rotation matrices R_z(theta_sub) (Eq. 3),
lengths |a - p - R b| (Eq. 9) plus the length offsets.
"""

import functools
import math

from cdpr_kinematics import fk_refinement, params as robot_params, testing
from cdpr_kinematics.dynamics import gravity_vector
from cdpr_kinematics.fk_refinement import cable_rows, lengths_and_jacobian
from cdpr_kinematics.forward_kinematics import (forward_kinematics, forward_kinematics_batch,
                                                forward_kinematics_candidates)
from cdpr_kinematics.geometry import (actuated_cable_geometry, base_attachment_points,
                                      platform_attachment_points,
                                      platform_attachment_points_local)
from cdpr_kinematics.inverse_kinematics import (cable_accelerations, cable_lengths,
                                                cable_unit_vectors, cable_velocities,
                                                physical_cable_lengths)
from cdpr_kinematics.jacobian import (jacobian, jacobian_dot, physical_cable_jacobian,
                                      POSE_COLUMNS, pose_jacobian)
from cdpr_kinematics.params import (load_robot_params, PARAMETER_SCHEMA,
                                    params_from_parameter_dict, robot_parameter_dict,
                                    RobotParams, RobotParamsError, write_robot_params)
from cdpr_kinematics.tension_distribution import distribute_tensions
from cdpr_kinematics.workspace.collision import CollisionModel
import numpy as np
import pytest
import yaml

NOMINAL = RobotParams()
#: (i, j) of the actuated cables (0-based), names.JOINT_NAMES order; j None: pair j = 1, 2.
ACTUATED = ((0, None), (1, None), (2, None), (3, None), (0, 2), (1, 2), (2, 2), (3, 2))
SIGMA_OF_ROW = (-0.5, 0.5, -0.5, 0.5)        # i = 1, 3 on theta1; i = 2, 4 on theta2


def calibrated(seed, size=3e-3):
    """Return parameters with uniform random offsets of up to ``size`` [m] everywhere."""
    rng = np.random.default_rng(seed)
    return NOMINAL.replace(base_anchor_offsets=rng.uniform(-size, size, (8, 3)),
                           platform_anchor_offsets=rng.uniform(-size, size, (8, 3)),
                           length_offsets=rng.uniform(-size, size, 8))


#: The pose box of these tests (narrower than the default of testing.random_poses).
random_poses = functools.partial(testing.random_poses, low=(-0.4, -0.4, -0.3, -0.6, 0.5),
                                 high=(0.4, 0.4, 0.15, 0.6, 2.6))


def reference_points(params):
    """Return the 12 cables' points a (4, 3, 3) in T_A and 0b (4, 3, 3), with the offsets."""
    a = base_attachment_points(params).copy()
    b = platform_attachment_points_local(params).copy()
    for k, (i, j) in enumerate(ACTUATED):
        for m in ((0, 1) if j is None else (j,)):
            a[i, m] += params.base_anchor_offsets[k]
            b[i, m] += params.platform_anchor_offsets[k]
    return a, b


def reference_physical(q, params):
    """Return (d (4, 3, 3) = a - p - R b, R b (4, 3, 3)) at one pose."""
    a, b = reference_points(params)
    x, y, z, psi, theta = q
    d = np.empty((4, 3, 3))
    rb = np.empty((4, 3, 3))
    for i in range(4):
        angle = psi + 2.0 * SIGMA_OF_ROW[i] * 0.5 * theta          # Eq. (4)-(5)
        rot = np.array([[math.cos(angle), -math.sin(angle), 0.0],
                        [math.sin(angle), math.cos(angle), 0.0], [0.0, 0.0, 1.0]])
        for j in range(3):
            rb[i, j] = rot @ b[i, j]
            d[i, j] = a[i, j] - np.array([x, y, z]) - rb[i, j]
    return d, rb


def reference_lengths(q, params):
    """Return the encoder lengths of the 8 actuated cables from the 12-cable geometry."""
    d, _ = reference_physical(q, params)
    length = np.linalg.norm(d, axis=-1)
    np.testing.assert_allclose(length[:, 0], length[:, 1], rtol=0, atol=1e-14)  # pair kept
    out = [length[i, 0 if j is None else j] for i, j in ACTUATED]
    return np.array(out) + params.length_offsets


def reference_jacobian(q, params):
    """
    Return J (8, 7) of Eq. (32) from the reference unit vectors and lever arms.

    A pair's two parallel cables pull along the same s with the lever arms
    b_i1, b_i2; the actuated row (tension f_i1 + f_i2 shared equally) has
    their mean, the midpoint of Eq. (30).
    """
    d, rb = reference_physical(q, params)
    out = np.empty((8, 7))
    for k, (i, j) in enumerate(ACTUATED):
        jj = 0 if j is None else j
        s = d[i, jj] / np.linalg.norm(d[i, jj])
        lever = 0.5 * (rb[i, 0] + rb[i, 1]) if j is None else rb[i, j]
        m = np.cross(lever, s)
        out[k] = np.concatenate([-s, -m, [-SIGMA_OF_ROW[i] * m[2]]])
    return out


def test_ik_matches_the_12_cable_re_derivation():
    for seed in range(5):
        params = calibrated(seed)
        poses = random_poses(np.random.default_rng(100 + seed), 40)
        batch = cable_lengths(poses, params)
        physical = physical_cable_lengths(poses, params)
        for q, lengths, phys in zip(poses, batch, physical):
            expected = reference_lengths(q, params)
            np.testing.assert_allclose(cable_lengths(q, params), expected, rtol=0, atol=1e-14)
            np.testing.assert_allclose(lengths, expected, rtol=0, atol=1e-14)
            d, _ = reference_physical(q, params)
            np.testing.assert_allclose(phys, np.linalg.norm(d, axis=-1), rtol=0, atol=1e-14)
        # the offsets matter: millimetres from the nominal lengths
        assert np.abs(batch - cable_lengths(poses, NOMINAL)).max() > 1e-3


def test_unit_vectors_and_physical_jacobian_use_the_calibrated_points():
    params = calibrated(7)
    q = np.array([0.1, -0.05, -0.1, 0.3, 1.2])
    d, rb = reference_physical(q, params)
    np.testing.assert_allclose(cable_unit_vectors(q, params),
                               d / np.linalg.norm(d, axis=-1, keepdims=True), atol=1e-15)
    np.testing.assert_allclose(platform_attachment_points(q, params), rb, atol=1e-15)
    j12 = physical_cable_jacobian(q, params)
    eps = 1e-6
    for c, column in enumerate(POSE_COLUMNS):
        e = np.zeros(5)
        e[c] = eps
        fd = (physical_cable_lengths(q + e, params)
              - physical_cable_lengths(q - e, params)).reshape(12) / (2 * eps)
        np.testing.assert_allclose(j12[:, column], fd, atol=1e-8)


def test_jacobian_matches_finite_differences_of_ik():
    eps = 1e-6
    for seed in range(4):
        params = calibrated(seed)
        poses = random_poses(np.random.default_rng(200 + seed), 25)
        batch = pose_jacobian(poses, params)
        for q, jac_batch in zip(poses, batch):
            fd = np.empty((8, 5))
            for c in range(5):
                e = np.zeros(5)
                e[c] = eps
                fd[:, c] = (cable_lengths(q + e, params)
                            - cable_lengths(q - e, params)) / (2 * eps)
            single = pose_jacobian(q, params)
            np.testing.assert_allclose(single, fd, atol=2e-9)
            np.testing.assert_allclose(jac_batch, single, rtol=0, atol=1e-14)
            np.testing.assert_allclose(jacobian(q, params), reference_jacobian(q, params),
                                       rtol=0, atol=1e-14)


def test_rates_and_jacobian_dot_with_calibration():
    params = calibrated(11)
    rng = np.random.default_rng(12)
    eps = 1e-6
    for q in random_poses(rng, 10):
        qd = rng.normal(0.0, 0.3, 5)
        qdd = rng.normal(0.0, 1.0, 5)
        np.testing.assert_allclose(cable_velocities(q, qd, params),
                                   pose_jacobian(q, params) @ qd, atol=1e-14)
        fd_j = (pose_jacobian(q + eps * qd, params)
                - pose_jacobian(q - eps * qd, params)) / (2 * eps)
        np.testing.assert_allclose(jacobian_dot(q, qd, params)[:, POSE_COLUMNS], fd_j,
                                   atol=1e-8)
        fd_v = (cable_velocities(q + eps * qd, qd + eps * qdd, params)
                - cable_velocities(q - eps * qd, qd - eps * qdd, params)) / (2 * eps)
        np.testing.assert_allclose(cable_accelerations(q, qd, qdd, params), fd_v, atol=1e-8)


def test_kernel_rows_and_single_pose_paths_agree_bitwise():
    """The compiled rows kernel, its Python twin and the IK fast path: the same bits."""
    params = calibrated(3)
    rows = cable_rows(params)
    assert rows.shape == (8, 9) and not rows.flags.writeable
    np.testing.assert_array_equal(rows[:, 4], params.platform_anchor_offsets[:, 1])   # 0b_y
    np.testing.assert_array_equal(rows[:, 6], params.length_offsets)
    for q in random_poses(np.random.default_rng(4), 30):
        lengths, jac = lengths_and_jacobian(q, rows)
        np.testing.assert_array_equal(lengths, cable_lengths(q, params))
        np.testing.assert_array_equal(jac, jacobian(q, params)[:, POSE_COLUMNS])
        lengths_py, jac_py = lengths_and_jacobian.py_func(q, rows)
        np.testing.assert_array_equal(lengths_py, lengths)
        np.testing.assert_array_equal(jac_py, jac)


def test_fk_recovers_the_calibrated_pose_from_exact_lengths():
    for seed in range(5):
        params = calibrated(seed)
        poses = random_poses(np.random.default_rng(300 + seed), 40)
        lengths = cable_lengths(poses, params)
        for q, lengths_k in zip(poses, lengths):
            # The closed form solves the nominal structure: millimetres off ...
            start = forward_kinematics_candidates(lengths_k, params)[0].pose
            assert np.abs(start[:3] - q[:3]).max() > 1e-6
            # ... and Gauss-Newton on the calibrated rows converges onto the pose.
            for refine in (True, False):            # calibrated: always refined
                result = forward_kinematics(lengths_k, params, refine=refine)
                assert np.abs(result.pose - q).max() <= 1e-9, (seed, q, result.pose - q)
                assert result.rms < 1e-12
        batch = forward_kinematics_batch(lengths, params)
        assert batch.ok.all()
        assert np.abs(batch.pose - poses).max() <= 1e-9


def test_fk_least_squares_on_noisy_calibrated_lengths():
    """Noisy lengths: the refined pose has the residual orthogonal to the range of J."""
    params = calibrated(21)
    rng = np.random.default_rng(22)
    for q in random_poses(rng, 20):
        noisy = cable_lengths(q, params) + rng.normal(0.0, 1e-4, 8)
        result = forward_kinematics(noisy, params)
        np.testing.assert_allclose(result.residual, cable_lengths(result.pose, params) - noisy,
                                   atol=1e-15)
        gradient = pose_jacobian(result.pose, params).T @ result.residual
        assert np.abs(gradient).max() < 1e-9
        assert np.abs(result.pose[:3] - q[:3]).max() < 2e-3


def _planar_reference_rows(params):
    """Return rows for the pre-calibration kernel formulas (no 0b_y, no delta)."""
    geo = actuated_cable_geometry(params)
    return [(geo.a[k, 0], geo.a[k, 1], geo.a[k, 2], geo.b_local[k, 0], geo.b_local[k, 2],
             int(geo.sub[k]), geo.sigma[k]) for k in range(8)]


def _planar_lengths_and_jacobian(q, rows):
    x, y, z, psi, theta = q
    cs = ((math.cos(psi - 0.5 * theta), math.sin(psi - 0.5 * theta)),
          (math.cos(psi + 0.5 * theta), math.sin(psi + 0.5 * theta)))
    lengths, jac = [], []
    for ax, ay, az, bx0, bz, sub, sigma in rows:
        c, s = cs[sub]
        bx, by = bx0 * c, bx0 * s
        dx, dy, dz = ax - x - bx, ay - y - by, az - z - bz
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / length
        sx, sy, sz = dx * inv, dy * inv, dz * inv
        mx, my, mz = by * sz - bz * sy, bz * sx - bx * sz, bx * sy - by * sx
        lengths.append(length)
        jac.append([-sx, -sy, -sz, -mx, -my, -mz, -sigma * mz])
    return np.array(lengths), np.array(jac)


def test_zero_offsets_are_bitwise_the_nominal_model():
    zero = NOMINAL.replace(base_anchor_offsets=np.zeros((8, 3)),
                           platform_anchor_offsets=[0.0] * 24, length_offsets=np.zeros(8))
    assert not zero.calibrated and not NOMINAL.calibrated and calibrated(0).calibrated
    assert not calibrated(0).without_calibration().calibrated
    geo, geo_zero = actuated_cable_geometry(NOMINAL), actuated_cable_geometry(zero)
    assert not geo_zero.calibrated and geo_zero.planar
    for name in ('a', 'b_local', 'a_all', 'b_all', 'row_array'):
        np.testing.assert_array_equal(getattr(geo_zero, name), getattr(geo, name))
    np.testing.assert_array_equal(geo.a_all, base_attachment_points(NOMINAL))
    np.testing.assert_array_equal(geo.b_all, platform_attachment_points_local(NOMINAL))
    rows = _planar_reference_rows(NOMINAL)
    poses = random_poses(np.random.default_rng(400), 60)
    for params in (NOMINAL, zero):
        np.testing.assert_array_equal(cable_lengths(poses, params),
                                      cable_lengths(poses, NOMINAL.replace()))
        for q in poses[:20]:
            lengths, jac = _planar_lengths_and_jacobian(q.tolist(), rows)
            np.testing.assert_array_equal(cable_lengths(q, params), lengths)
            np.testing.assert_array_equal(jacobian(q, params), jac)
            result = forward_kinematics(lengths + 1e-5, params)
            again = forward_kinematics(lengths + 1e-5, NOMINAL)
            np.testing.assert_array_equal(result.pose, again.pose)
            assert result.iterations == again.iterations
            assert forward_kinematics(lengths, params, refine=False).iterations == 0


def test_tension_distribution_balances_the_wrench_with_the_calibrated_jacobian():
    params = calibrated(5)
    feasible = 0
    for q in random_poses(np.random.default_rng(500), 10):
        jac = jacobian(q, params)
        wrench = gravity_vector(q, params)
        result = distribute_tensions(jac, wrench, params.f_min + 1.0, params.f_max)
        if not result.feasible:
            continue
        feasible += 1
        np.testing.assert_allclose(-reference_jacobian(q, params).T @ result.tensions,
                                   wrench, atol=1e-9)
    assert feasible >= 5


def test_collision_model_uses_the_calibrated_cable_ends():
    params = calibrated(8)
    model = CollisionModel(params)               # centre still collision-free at 3 mm
    a, _ = reference_points(params)
    np.testing.assert_allclose(model.anchors, a.reshape(12, 3), rtol=0, atol=0)
    q = np.array([0.05, 0.02, -0.1, 0.1, 1.4])
    start, vector = model.cable_segments(q)
    d, _ = reference_physical(q, params)
    np.testing.assert_allclose(vector, d.reshape(12, 3), atol=1e-15)
    # Cables sharing an end point in the nominal structure are still not a colliding pair.
    np.testing.assert_array_equal(model.pairs, CollisionModel(NOMINAL).pairs)
    nominal_distance = CollisionModel(NOMINAL).check(q).cable_distance
    calibrated_distance = model.check(q).cable_distance
    assert abs(calibrated_distance - nominal_distance) < 1e-2


def test_fk_refinement_rows_change_with_the_parameters():
    params = calibrated(9)
    assert fk_refinement.cable_rows(params) is cable_rows(params)
    assert not np.array_equal(cable_rows(params), cable_rows(NOMINAL))


# ---- parameters: file, dict, validation ----------------------------------------------


def test_parameter_dict_and_file_round_trip(tmp_path):
    params = calibrated(13)
    flat = robot_parameter_dict(params)
    assert len(flat['robot.calibration.base_anchor_offsets']) == 24
    assert len(flat['robot.calibration.length_offsets']) == 8
    assert all(type(v) is float for v in flat['robot.calibration.platform_anchor_offsets'])
    again = params_from_parameter_dict(flat, allow_missing=False)
    path = tmp_path / 'robot_calibrated.yaml'
    write_robot_params(params, path, comment='made by a test\nsecond line')
    text = path.read_text()
    assert text.startswith('# made by a test\n# second line\n')
    loaded = load_robot_params(path, allow_missing=False)
    for other in (again, loaded):
        for spec in PARAMETER_SCHEMA:
            np.testing.assert_array_equal(getattr(other, spec.attr), getattr(params, spec.attr))
    np.testing.assert_array_equal(cable_lengths(np.array([0.0, 0.0, 0.0, 0.0, 1.5]), loaded),
                                  cable_lengths(np.array([0.0, 0.0, 0.0, 0.0, 1.5]), params))
    # Row-major: row k of the (8, 3) array is values [3k, 3k + 3) of the file.
    document = yaml.safe_load(text)['/**']['ros__parameters']['robot']['calibration']
    np.testing.assert_array_equal(np.reshape(document['base_anchor_offsets'], (8, 3)),
                                  params.base_anchor_offsets)


def test_nominal_file_has_no_calibration_section_and_reads_back(tmp_path):
    path = tmp_path / 'robot.yaml'
    write_robot_params(NOMINAL, path)
    tree = yaml.safe_load(path.read_text())['/**']['ros__parameters']['robot']
    assert 'calibration' not in tree
    loaded = load_robot_params(path, allow_missing=False)   # calibration is optional
    assert not loaded.calibrated
    for spec in PARAMETER_SCHEMA:
        np.testing.assert_array_equal(getattr(loaded, spec.attr), getattr(NOMINAL, spec.attr))
    shipped = load_robot_params(allow_missing=False)
    assert not shipped.calibrated


def test_only_some_offsets_and_flat_or_shaped_arrays():
    flat = [0.001 * k for k in range(24)]
    a = NOMINAL.replace(base_anchor_offsets=flat)
    b = NOMINAL.replace(base_anchor_offsets=np.reshape(flat, (8, 3)))
    assert a.base_anchor_offsets.shape == (8, 3) and not a.base_anchor_offsets.flags.writeable
    np.testing.assert_array_equal(a.base_anchor_offsets, b.base_anchor_offsets)
    assert a.calibrated and not np.any(a.length_offsets)
    delta = NOMINAL.replace(length_offsets=[0.002] * 8)
    q = np.array([0.1, 0.0, -0.1, 0.0, 1.5])
    np.testing.assert_allclose(cable_lengths(q, delta) - cable_lengths(q, NOMINAL), 0.002,
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(jacobian(q, delta), jacobian(q, NOMINAL))
    assert np.abs(forward_kinematics(cable_lengths(q, delta), delta).pose - q).max() < 1e-9


@pytest.mark.parametrize('field, value, match', [
    ('base_anchor_offsets', [math.nan] + [0.0] * 23,
     r'robot\.calibration\.base_anchor_offsets\[0\] = nan is not finite'),
    ('platform_anchor_offsets', [0.0] * 23,
     r'robot\.calibration\.platform_anchor_offsets must be a list of 24 numbers'),
    ('platform_anchor_offsets', np.zeros((3, 8)),
     r'robot\.calibration\.platform_anchor_offsets must be a list of 24 numbers'),
    ('length_offsets', [0.0] * 7 + [0.1],
     r'robot\.calibration\.length_offsets\[7\] = 0\.1 is out of range: allowed '
     r'\[-0\.05, 0\.05\] m'),
    ('length_offsets', [0.0] * 9, r'robot\.calibration\.length_offsets must be a list of 8'),
    ('base_anchor_offsets', [0.0] * 3 + [0.04, -0.04, 0.0] + [0.0] * 18,
     r'robot\.calibration\.base_anchor_offsets row 1 .*\|offset\| = 0\.0565685 m'),
    ('base_anchor_offsets', [math.inf] * 24, r'base_anchor_offsets\[0\] = inf is not finite'),
    ('base_anchor_offsets', 'zero', r'base_anchor_offsets must be a list of 24 numbers'),
])
def test_bad_offsets_are_rejected_naming_the_key(field, value, match):
    with pytest.raises(RobotParamsError, match=match):
        NOMINAL.replace(**{field: value})


def test_bad_offsets_in_a_file_name_the_file_and_key(tmp_path):
    flat = robot_parameter_dict()
    for name, value, match in (
            ('robot.calibration.length_offsets', [0.0] * 7 + [0.1], r'length_offsets\[7\]'),
            ('robot.calibration.base_anchor_offsets', [0.0] * 23, r'list of 24 numbers'),
            ('robot.calibration.platform_anchor_offsets', [0.0] * 23 + ['.nan'], 'not'),
            ('robot.calibration.length_offsets', [0] * 8, r'is an integer'),
            ('robot.calibration.offsets', [0.0] * 8, r'unknown robot parameter')):
        tree = {}
        for key, item in dict(flat, **{name: value}).items():
            node = tree
            parts = key.split('.')
            for part in parts[:-1]:
                node = node.setdefault(part, {})
            node[parts[-1]] = item
        text = yaml.safe_dump({'/**': {'ros__parameters': tree}}).replace("'.nan'", '.nan')
        path = tmp_path / 'bad.yaml'
        path.write_text(text)
        with pytest.raises(RobotParamsError, match=match) as error:
            load_robot_params(path)
        assert 'bad.yaml' in str(error.value) and 'calibration' in str(error.value)


def test_write_refuses_what_is_not_robot_params(tmp_path):
    with pytest.raises(RobotParamsError, match='needs a RobotParams'):
        write_robot_params({'robot.base.L_A1': 1.2}, tmp_path / 'x.yaml')


def test_schema_declares_the_calibration_as_double_arrays():
    specs = {spec.name: spec for spec in PARAMETER_SCHEMA}
    for name, n in (('robot.calibration.base_anchor_offsets', 24),
                    ('robot.calibration.platform_anchor_offsets', 24),
                    ('robot.calibration.length_offsets', 8)):
        spec = specs[name]
        assert spec.optional and spec.length() == n and spec.unit == 'm'
        assert spec.high == robot_params.MAX_CALIBRATION_OFFSET == 0.05
        default = robot_parameter_dict()[name]
        assert default == [0.0] * n and all(type(v) is float for v in default)
