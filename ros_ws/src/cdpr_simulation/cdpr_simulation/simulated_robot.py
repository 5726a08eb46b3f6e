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
Simulated robot: the plant behind the simulated drives and the offline stack.

Model
-----
State: platform pose q = (x, y, z, psi, theta) [m, m, m, rad, rad] with its
rate q_dot, and the 8 motor angles theta_m [rad] with their rates.

* Schoenflies constraint. The four parallelograms of pair cables are assumed
  to hold the platform level, as in the paper's model: the platform has the 5
  coordinates of q, tilt about x and y is NOT simulated. The x/y-rotation rows
  of the 7-coordinate equations (Eq. 7, 55) are the moments that this
  constraint absorbs, so the equations of motion are rows/columns
  (0, 1, 2, 5, 6) of the model library's:

      M(q) q_ddot + c(q, q_dot) + G(q) = -J12^T f12          (Eq. 55-58, physical sign)

  (printed Eq. 55 has +J^T f; the cable wrench on the platform is -J^T f.)
  M, c and G come from cdpr_kinematics (``dynamics_terms``) with the PLANT's
  parameters, refreshed every ``rigid_body_period`` (10 ms; 0 = every step):
  they vary on the time scale of the motion, the cable forces on a much
  shorter one, which the substeps resolve. The pair rows of J12 restricted to
  these 5 columns are equal (parallelograms), so only the pair sums matter.
* Cables: elastic and unilateral, per strand
  ``f = max(0, k (l - l0) + d (l_dot - l0_dot))`` with ``k = EA / (l0 + l_dead)``
  (the cable between drum and exit point, ``l_dead``, stretches too) and
  Kelvin-Voigt damping ``d = beta k``; a slack cable carries no force, and
  damping never pushes. ``k`` is refreshed once per step. The unstretched
  length is ``l0 = r_w theta_m + offset``. The two cables of a pair are wound
  by one motor on two identical winches and stay parallel (the attachment-point
  errors of a mismatch move a pair as a unit), so they have the same length and
  tension: each pair is one actuated cable of two strands (force 2f) at the
  midpoints a_i, b_i of Eq. (30). ``tensions`` reports the 12 strands.
* Motors (Eq. 59 per axis): ``I_m theta_m_ddot = tau_m + tau_f + r_w f_c`` with
  f_c the pair sum (Eq. 33) and ``tau_f = -K_c sign(theta_m_dot) - K_v
  theta_m_dot``. Coulomb friction is set-valued (true stick-slip): it is
  integrated implicitly, so a motor whose other torques stay below K_c sticks,
  with no regularisation and no stiffness.
* Holding brakes (:meth:`SimulatedRobot.hold_step`): ideal, they lock the
  motors at their angles while the platform moves on the elastic cables; the
  simulated drive node and the offline stack use them whenever a drive
  applies no commanded torque (hold, quick stop, disabled, watchdog).
* Integration: semi-implicit (symplectic) Euler at a fixed substep h: velocities
  from the forces at the current state (friction implicit), then positions from
  the new velocities. h = dt / n with n chosen so that h <= ``max_substep`` and
  omega_max h <= ``substep_omega_dt`` (1 - damping correction), omega_max the
  highest natural frequency of the linearised plant at the initial pose
  (stable for omega h < 2). The energy error of this method stays bounded (no
  drift) with friction and damping off.
* Sensors: encoder-quantised motor angles (``encoder_counts_per_revolution``),
  cable lengths ``r_w theta_m + delta_k`` (zero set by homing: at
  ``homing_pose``, default the initial pose, in static equilibrium the
  encoders read ``home_lengths``; ``delta_k`` = ``home_length_offsets`` of the
  plant config, the encoder zero errors of a mismatch). Since ``r_w theta_m =
  l0 - offset``, the reading is ``l_enc = l0 + c_k`` with the constant ``c_k =``
  :attr:`SimulatedRobot.encoder_length_offsets`: for unstretched cables
  (l0 = the geometric length) ``l_enc_k(q) = |a_k - p - R_z(theta_sub) 0b_k| + c_k``
  exactly, exact motor velocities (the drives' velocity
  estimate), and the end-effector IMU yaw (:mod:`cdpr_simulation.sim_imu`: Eq. 6
  of the TRUE pose plus bias and noise), one sample per plant state, taken
  when read.
* Speed: the substeps and the tensions run as compiled kernels
  (:mod:`cdpr_simulation.plant_kernel`, numba), a few microseconds per 1 ms step;
  their constants are float64 arrays prepared at construction (the drive rows
  again when the step, and so the substep, changes), and the constructor runs
  them once so that nothing compiles inside the control loop. The plain-float
  functions :func:`_cable_forces` and :func:`_integrate` are their reference
  implementation (same operations, same order), which the tests compare them
  with. The numpy kernel :meth:`_PlantGeometry.vectors` serves the Jacobian,
  energies and checks; a test compares both with the model library's IK and
  Jacobian.
* Defaults (``config/simulation.yaml``): EA = 5e4 N (1.5 mm Dyneema braid),
  1 m of cable between drum and exit point, damping time 1.5e-4 s (about 5 %
  damping at 100 Hz), 10000 encoder counts per revolution, IMU noise 0.1 deg,
  bias 0.5 deg.
* Initial state: the platform at rest at ``initial_pose`` in static
  equilibrium: tensions from the tension distribution of the plant's
  gravity wrench, unstretched lengths set so that the cables carry them, motors
  at rest at the corresponding angles (they need the holding torque
  ``-r_w f_c`` to stay there, which :attr:`holding_torques` gives).
"""

import math

from cdpr_kinematics import dynamics, geometry, tension_distribution
from cdpr_kinematics.jit import kernel_array
from cdpr_simulation import plant_kernel
from cdpr_simulation.sim_imu import SimulatedImu
from cdpr_simulation.simulation_config import (apply_mismatch, load_simulation_config,
                                               MismatchPreset, OfflineConfig, PlantConfig,
                                               SimulationConfig, SimulationConfigError)
import numpy as np

# Configuration API (defined in cdpr_simulation.simulation_config).
__all__ = ['MismatchPreset', 'OfflineConfig', 'PlantConfig', 'PlantStateError', 'SimulatedRobot',
           'SimulationConfig', 'SimulationConfigError', 'apply_mismatch',
           'load_simulation_config', 'physical_tensions']

#: Coordinates of X (Eq. 7) that are free in the Schoenflies model.
_POSE_COLUMNS = (0, 1, 2, 5, 6)
_POSE_INDEX = np.array(_POSE_COLUMNS)
#: Strands per actuated cable (names.JOINT_NAMES order): pairs have two (Eq. 33).
_STRANDS = np.array(geometry.STRANDS_PER_CABLE, dtype=float)
#: (i, j) of the physical cables behind each actuated cable (0-based, Eq. 33).
_ACTUATED_TO_PHYSICAL = geometry.ACTUATED_TO_PHYSICAL
#: Actuated cable of each physical cable l_ij, i-major (names.PHYSICAL_CABLE_NAMES).
_PHYSICAL_SOURCE = np.array(geometry.PHYSICAL_TO_ACTUATED)
_MAX_STEP = 0.1  # s, longest accepted step
_NOMINAL_STEP = 1e-3  # s, the step of the 1 kHz loop: drive rows prepared at construction


def physical_tensions(actuated):
    """
    Return the tensions of the 12 physical cables from the actuated ones.

    The two strands of a pair share its tension equally (Eq. 33).

    Parameters
    ----------
    actuated : ndarray, shape (..., 8)
        Actuated tensions f_c [N], pairs summed.

    Returns
    -------
    ndarray, shape (..., 12)
        Physical tensions [N], i-major (names.PHYSICAL_CABLE_NAMES), as
        :attr:`SimulatedRobot.tensions`.

    """
    return (np.asarray(actuated, dtype=float) / _STRANDS)[..., _PHYSICAL_SOURCE]


class PlantStateError(ValueError):
    """Bad input to the plant, or a state it cannot continue from (diverged, crashed)."""


def _vector(name, value, n):
    array = np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise PlantStateError('%s must have shape (%d,), got %s' % (name, n, array.shape))
    if not np.all(np.isfinite(array)):
        raise PlantStateError('%s must be finite, got %s' % (name, array))
    return array.copy()


class _PlantGeometry:
    """
    Attachment points of the plant's 8 actuated cables, with the mismatch offsets.

    Attributes
    ----------
    a, b_local : ndarray, shape (8, 3)
        Base anchors a_k in T_A and platform anchors 0b_k in the sub-platform
        frame [m] (pair midpoints, Eq. 30).
    sub : ndarray of int, shape (8,)
        Sub-platform 0 (theta1) or 1 (theta2) of each cable.
    sigma : ndarray, shape (8,)
        d(theta_sub)/d(theta): -1/2 or +1/2 (Eq. 4-5).

    """

    def __init__(self, params, config):
        a_all = geometry.base_attachment_points(params) + config.base_attachment_offsets
        b_all = (geometry.platform_attachment_points_local(params)
                 + config.platform_attachment_offsets)
        # A pair moves as a unit (parallelogram kept): its midpoints carry the
        # mean offset of its two points.
        self.a = np.empty((8, 3))
        self.b_local = np.empty((8, 3))
        for k, members in enumerate(_ACTUATED_TO_PHYSICAL):
            self.a[k] = np.mean([a_all[i, j] for i, j in members], axis=0)
            self.b_local[k] = np.mean([b_all[i, j] for i, j in members], axis=0)
        self.sub = np.array(geometry.SUBPLATFORM_OF_CABLE)
        self.sigma = np.array([geometry.THETA_RATE_COEFFICIENT[s] for s in self.sub])
        self._ax, self._ay, self._az = (self.a[:, 0].copy(), self.a[:, 1].copy(),
                                        self.a[:, 2].copy())
        self._bx, self._by, self._bz = (self.b_local[:, 0].copy(), self.b_local[:, 1].copy(),
                                        self.b_local[:, 2].copy())

    def vectors(self, q):
        """
        Cable vectors, lengths and lever arms at pose q.

        Parameters
        ----------
        q : ndarray, shape (5,)
            Pose [m, m, m, rad, rad].

        Returns
        -------
        length : ndarray, shape (8,)
            Cable lengths |a_k - p - b_k| [m] (Eq. 9).
        ux, uy, uz : ndarray, shape (8,)
            Unit vector s_k from B_k to A_k.
        rx, ry, rz : ndarray, shape (8,)
            Lever arm b_k = R_z(theta_sub) 0b_k [m] (Eq. 3).

        """
        t1 = q[3] - 0.5 * q[4]                                    # Eq. (4)
        t2 = q[3] + 0.5 * q[4]                                    # Eq. (5)
        cos = np.array([math.cos(t1), math.cos(t2)])[self.sub]
        sin = np.array([math.sin(t1), math.sin(t2)])[self.sub]
        rx = cos * self._bx - sin * self._by
        ry = sin * self._bx + cos * self._by
        rz = self._bz
        dx = self._ax - q[0] - rx
        dy = self._ay - q[1] - ry
        dz = self._az - q[2] - rz
        length = np.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / length
        return length, dx * inv, dy * inv, dz * inv, rx, ry, rz

    def rows(self, r_w, l0_offset, inertia, coulomb, viscous):
        """
        Per-cable constants as plain-float tuples for the scalar integrator.

        Each row: (a_x, a_y, a_z, 0b_x, 0b_y, 0b_z, sigma, strands, r_w, l0 offset,
        I_m, K_c, K_v) in SI units.
        """
        return tuple(
            tuple(float(v) for v in (*self.a[k], *self.b_local[k], self.sigma[k], _STRANDS[k],
                                     r_w[k], l0_offset[k], inertia[k], coulomb[k],
                                     viscous[k]))
            for k in range(8))

    def jacobian(self, q):
        """
        Jacobian of the plant's actuated cable lengths, l_dot = J X_dot (Eq. 32).

        Parameters
        ----------
        q : ndarray, shape (5,)
            Pose [m, m, m, rad, rad].

        Returns
        -------
        ndarray, shape (8, 7)
            Rows ``-[s, b x s, sigma (b x s) . z]``, columns of X (Eq. 7).

        """
        _, ux, uy, uz, rx, ry, rz = self.vectors(q)
        s = np.stack([ux, uy, uz], axis=-1)
        b = np.stack([rx, ry, rz], axis=-1)
        m = np.cross(b, s)
        out = np.empty((8, 7))
        out[:, :3] = -s
        out[:, 3:6] = -m
        out[:, 6] = -self.sigma * m[:, 2]
        return out


def _cable_forces(cables, k, d, q, qd, angle, rate, force):
    """
    Actuated cable tensions and the generalized cable force at one state (plain floats).

    Reference implementation of :func:`cdpr_simulation.plant_kernel.cable_forces`.

    Parameters
    ----------
    cables : tuple of 8 tuples
        (a_x, a_y, a_z, 0b_x, 0b_y, 0b_z, sigma, strands, r_w, l0 offset) [m, -, -, m, m].
    k, d : list of 8 floats
        Per-strand stiffness [N/m] and damping [N s/m].
    q, qd : sequence of 5 floats
        Pose and rate.
    angle, rate : list of 8 floats
        Motor angles [rad] and rates [rad/s].
    force : list of 8 floats
        Output: actuated tensions f_c [N] (strands summed, Eq. 33).

    Returns
    -------
    tuple of 5 floats
        Generalized cable force -J^T f_c on (x, y, z, psi, theta) [N, N, N, N m, N m].

    """
    x, y, z, psi, theta = q
    vx, vy, vz, vpsi, vtheta = qd
    c1, s1 = math.cos(psi - 0.5 * theta), math.sin(psi - 0.5 * theta)      # Eq. (4)
    c2, s2 = math.cos(psi + 0.5 * theta), math.sin(psi + 0.5 * theta)      # Eq. (5)
    w1, w2 = vpsi - 0.5 * vtheta, vpsi + 0.5 * vtheta                       # theta_sub rates
    gx = gy = gz = gpsi = gtheta = 0.0
    i = 0
    for ax, ay, az, bx, by, bz, sigma, strands, r_w, offset in cables:
        if sigma < 0.0:                             # b = R_z(theta_sub) 0b, Eq. (3)
            rx, ry, w = c1 * bx - s1 * by, s1 * bx + c1 * by, w1
        else:
            rx, ry, w = c2 * bx - s2 * by, s2 * bx + c2 * by, w2
        dx = ax - x - rx
        dy = ay - y - ry
        dz = az - z - bz
        length = math.sqrt(dx * dx + dy * dy + dz * dz)                    # Eq. (9)
        inv = 1.0 / length
        torsion = (dx * ry - dy * rx) * inv         # dl/dtheta_sub = -(b x s) . z
        stretch_rate = torsion * w - (dx * vx + dy * vy + dz * vz) * inv - r_w * rate[i]
        f = k[i] * (length - r_w * angle[i] - offset) + d[i] * stretch_rate
        if f > 0.0:                                 # unilateral: slack carries nothing
            f *= strands
            fi = f * inv
            gx += dx * fi                           # f s, s = d / |d| from B to A
            gy += dy * fi
            gz += dz * fi
            gpsi -= torsion * f
            gtheta -= sigma * torsion * f
        else:
            f = 0.0
        force[i] = f
        i += 1
    return gx, gy, gz, gpsi, gtheta


def _integrate(cables, drives, rigid, k, d, tau, n, h, q, qd, theta_m, theta_md):
    """
    Run ``n`` semi-implicit Euler substeps of length ``h`` on plain floats.

    Reference implementation of :func:`cdpr_simulation.plant_kernel.integrate`.

    Parameters
    ----------
    cables : tuple of 8 tuples
        Cable constants, see :func:`_cable_forces`.
    drives : tuple of 8 tuples
        Drive constants (r_w [m], h / I_m, h K_c / I_m [rad/s], 1 / (1 + h K_v / I_m)).
    rigid : (inverse mass (5, 5), bias (5,))
        Rigid-body terms of the 5 free coordinates (Eq. 56-58), frozen over the call.
    k, d : list of 8 floats
        Per-strand k [N/m] and d [N s/m].
    tau : list of 8 floats
        Motor torques [N m].
    n : int
        Number of substeps.
    h : float
        Substep [s].
    q, qd, theta_m, theta_md : list of floats
        State at the start: pose (5,), rate (5,), motor angles (8,), rates (8,).

    Returns
    -------
    tuple of lists
        q, qd, q_ddot (5,), theta_m, theta_m_dot (8,) at the end.

    """
    inv_mass, bias = rigid
    q, qd = list(q), list(qd)
    angle, rate = list(theta_m), list(theta_md)
    force = [0.0] * 8
    qdd = [0.0] * 5
    for _ in range(n):
        generalized = _cable_forces(cables, k, d, q, qd, angle, rate, force)
        residual = [g - b for g, b in zip(generalized, bias)]      # -J^T f - c - G, Eq. (55)
        for r in range(5):
            row = inv_mass[r]
            qdd[r] = (row[0] * residual[0] + row[1] * residual[1] + row[2] * residual[2]
                      + row[3] * residual[3] + row[4] * residual[4])
            qd[r] += h * qdd[r]
        # Eq. (59): I_m theta_m_ddot = tau_m + tau_f + r_w f_c, the Coulomb part
        # set-valued and implicit (stick if it can absorb the velocity change).
        for i in range(8):
            r_w, h_over_inertia, stick, viscous = drives[i]
            free = rate[i] + h_over_inertia * (tau[i] + r_w * force[i])
            if free > stick:
                rate[i] = (free - stick) * viscous
            elif free < -stick:
                rate[i] = (free + stick) * viscous
            else:
                rate[i] = 0.0
            angle[i] += h * rate[i]
        for r in range(5):
            q[r] += h * qd[r]
    return q, qd, qdd, angle, rate


class SimulatedRobot:
    """
    Plant of the Schoenflies CDPR: rigid articulated platform, elastic cables, drive trains.

    Parameters
    ----------
    params : RobotParams
        Parameters of the PLANT (possibly a perturbed copy of the model's, see
        :func:`cdpr_simulation.simulation_config.apply_mismatch`).
    config : PlantConfig, optional
        Cable, encoder, IMU and integration settings (None: the ``plant``
        section of the shipped simulation.yaml).
    initial_pose : array_like, shape (5,), optional
        Start pose [m, m, m, rad, rad] (default: centre, psi = 0, theta = pi/2).
        The platform starts there at rest, in static equilibrium.
    seed : int
        Seed of the IMU noise.
    home_lengths : array_like, shape (8,), optional
        What the encoders read at ``homing_pose`` in static equilibrium [m]
        (as after homing the robot there; the offline stack passes the nominal
        model's IK), before the encoder zero errors ``config.home_length_offsets``.
        Default: the plant's true cable lengths there.
    homing_pose : array_like, shape (5,), optional
        Pose of the homing [m, m, m, rad, rad] (default: ``initial_pose``); it
        needs feasible static tensions, like ``initial_pose``.

    Raises
    ------
    PlantStateError
        Bad shapes or values, or no feasible static tensions at ``initial_pose``.

    """

    def __init__(self, params, config=None, initial_pose=None, seed=0, home_lengths=None,
                 homing_pose=None):
        if config is None:
            config = load_simulation_config().plant
        if not isinstance(config, PlantConfig):
            raise PlantStateError('config must be a PlantConfig, got %r' % type(config).__name__)
        q0 = _vector('initial_pose', (0.0, 0.0, 0.0, 0.0, 0.5 * math.pi)
                     if initial_pose is None else initial_pose, 5)
        self._params = params
        self._config = config
        self._geometry = _PlantGeometry(params, config)
        self._r_w = np.array(params.r_w, dtype=float)
        self._inertia = np.array(params.I_m, dtype=float)
        self._coulomb = np.array(params.K_c, dtype=float)
        self._viscous = np.array(params.K_v, dtype=float)
        self._ea = float(config.cable_axial_stiffness)
        self._dead = float(config.cable_dead_length)
        self._beta = float(config.cable_damping_time)
        self._step_rad = 2.0 * math.pi / config.encoder_counts_per_revolution
        self._counts_per_rad = 1.0 / self._step_rad
        self._length_per_count = self._r_w * self._step_rad
        self._imu = SimulatedImu(params, config.imu_noise_std, config.imu_bias,
                                 config.imu_bias_random_walk, seed=seed)

        length, f_static, l0 = self._static_state(q0, 'initial_pose')
        if homing_pose is None:
            home_pose, home_length, home_l0 = q0, length, l0
        else:
            home_pose = _vector('homing_pose', homing_pose, 5)
            home_length, _, home_l0 = self._static_state(home_pose, 'homing_pose')
        if home_lengths is None:
            home = home_length.copy()
        else:
            home = _vector('home_lengths', home_lengths, 8)
        if np.any(home <= 0.0):
            raise PlantStateError('home_lengths must be > 0 m, got %s' % home)
        self._home_pose = home_pose
        self._delta = np.array(config.home_length_offsets, dtype=float)
        self._q = q0
        self._qd = np.zeros(5)
        self._qdd = np.zeros(5)
        # Homed: r_w theta_m = home at the homing pose (theta_m = l / r_w, Eq. 60),
        # r_w theta_m = l0 - offset everywhere.
        if homing_pose is None:
            self._theta_m = home / self._r_w
            self._l0_offset = l0 - self._r_w * self._theta_m
        else:
            self._l0_offset = home_l0 - home
            self._theta_m = (l0 - self._l0_offset) / self._r_w
        self._theta_md = np.zeros(8)
        self._time = 0.0
        self._static_tensions = f_static
        self._last_torque = -self._r_w * f_static
        self._substep = self._choose_substep(q0)
        self._rows = self._geometry.rows(self._r_w, self._l0_offset, self._inertia,
                                         self._coulomb, self._viscous)
        self._cables = tuple(row[:10] for row in self._rows)
        self._cable_rows = kernel_array(self._cables)              # (8, 10), plant_kernel
        self._r_w_list = self._r_w.tolist()
        self._offset_list = self._l0_offset.tolist()
        self._half = (0.5 * params.L_A1, 0.5 * params.L_A2, 0.5 * params.L_A3)
        self._half_array = kernel_array(self._half)
        self._encoder = None           # encoder lengths (8,) of the current state, or None
        self._rigid_period = config.rigid_body_period
        self._bodies = dynamics._body_array(params)      # rows of the compiled M, c, G
        self._gravity = dynamics._gravity(params)
        self._rigid = None
        self._rigid_time = 0.0
        self._rigid_packed_source = None
        self._tensions = None
        self._imu_yaw = None
        self._imu_time = 0.0
        self._brake_angles = None      # (8,) motor angles locked by the brakes, or None
        self._consts = None
        self._plan = self._step_plan(_NOMINAL_STEP)
        # The next state is written here, then swapped with the current one.
        self._spare = (np.empty(5), np.empty(5), np.empty(5), np.empty(8), np.empty(8))
        # The state as views of one of two packed buffers (plant_kernel.STATE_COLUMNS):
        # a step reads the current one and writes the other (plant_kernel.step_packed).
        self._buffers = (np.zeros(31), np.zeros(31))
        self._views = tuple(tuple(buffer[a:b] for a, b in plant_kernel.STATE_COLUMNS.values())
                            for buffer in self._buffers)
        self._current = 0
        self._pack()
        self._rigid_packed = np.empty((5, 6))
        self._encoder_consts = kernel_array([self._length_per_count, self._delta])
        self._warm_up()

    # ------------------------------------------------------------------ set-up

    def _pack(self):
        """Copy the state arrays into the current packed buffer and bind them to its views."""
        buffer = self._buffers[self._current]
        for (a, b), value in zip(plant_kernel.STATE_COLUMNS.values(),
                                 (self._q, self._qd, self._qdd, self._theta_m, self._theta_md)):
            buffer[a:b] = value
        self._q, self._qd, self._qdd, self._theta_m, self._theta_md = self._views[self._current]

    def _static_state(self, q, what):
        """Lengths, static tensions (8,) and unstretched lengths l0 (8,) at rest at ``q``."""
        params = self._params
        length = self._geometry.vectors(q)[0]
        if np.any(length <= 0.0) or not np.all(np.isfinite(length)):
            raise PlantStateError('%s %s puts a cable anchor on its base point' % (what, q))
        wrench = np.asarray(dynamics.gravity_vector(q, params), dtype=float)     # Eq. (58)
        solution = tension_distribution.distribute_tensions(
            self._geometry.jacobian(q), wrench, params.f_min, params.f_max)
        if not solution.feasible:
            raise PlantStateError(
                '%s %s: no static cable tensions within [f_min, f_max] '
                '(violated: %s); choose a pose inside the static workspace'
                % (what, np.round(q, 4).tolist(), solution.violated))
        f_static = np.array(solution.tensions, dtype=float)
        per_strand = f_static / _STRANDS
        # f = EA (l - l0) / (l0 + l_dead)  =>  l0 = (l - f l_dead / EA) / (1 + f / EA).
        l0 = (length - per_strand * self._dead / self._ea) / (1.0 + per_strand / self._ea)
        return length, f_static, l0

    def _strand_stiffness(self):
        l0 = self._r_w * self._theta_m + self._l0_offset
        return self._ea / (l0 + self._dead)

    def _choose_substep(self, q):
        """Substep h [s] from the highest natural frequency of the linearised plant."""
        jac = self._geometry.jacobian(q)[:, _POSE_COLUMNS]         # (8, 5)
        k = _STRANDS * self._strand_stiffness()                     # (8,) N/m
        g = np.hstack([jac, -np.diag(self._r_w)])                   # stretch rate per (q, theta_m)
        stiffness = g.T @ (k[:, None] * g)                          # (13, 13)
        mass = np.zeros((13, 13))
        mass[:5, :5] = np.asarray(dynamics.mass_matrix(q, self._params),
                                  dtype=float)[np.ix_(_POSE_COLUMNS, _POSE_COLUMNS)]
        mass[5:, 5:] = np.diag(self._inertia)
        # omega^2 = eig(M^-1 K); Cholesky keeps it symmetric.
        chol = np.linalg.cholesky(mass)
        inv = np.linalg.inv(chol)
        omega_max = math.sqrt(max(np.linalg.eigvalsh(inv @ stiffness @ inv.T)[-1], 0.0))
        zeta = 0.5 * self._beta * omega_max
        bound = self._config.substep_omega_dt * (math.sqrt(1.0 + zeta * zeta) - zeta)
        self._omega_max = omega_max
        return min(self._config.max_substep, bound / omega_max if omega_max > 0 else math.inf)

    def _step_plan(self, dt):
        """
        Return the substeps of a step ``dt`` [s]: (dt, n, h, drive rows).

        ``n`` substeps of ``h = dt / n <= substep``; the drive rows (8, 4) of
        Eq. (59) for this h, as :func:`cdpr_simulation.plant_kernel.integrate`
        takes them.
        """
        n = max(1, int(math.ceil(dt / self._substep - 1e-9)))
        h = dt / n
        drives = kernel_array([(row[8], h / row[10], h * row[11] / row[10],
                                1.0 / (1.0 + h * row[12] / row[10])) for row in self._rows])
        self._consts = kernel_array([self._ea, self._dead, self._beta, h, n,
                                     self._counts_per_rad, *self._half])
        return dt, n, h, drives

    def _warm_up(self):
        """
        Run the plant kernels once on copies of the initial state (results discarded).

        Compiles them, or loads them from numba's cache, here rather than at the
        first step inside the control loop. Keeps the rigid-body terms of the
        initial state, which the first step would compute anyway.
        """
        self._rigid = self._rigid_body_terms()
        self._rigid_time = self._time
        _, n, h, drives = self._plan
        plant_kernel.advance(self._cable_rows, drives, self._rigid[0], self._rigid[1], self._ea,
                             self._dead, self._beta, kernel_array(self._last_torque), n, h,
                             self._q, self._qd, self._theta_m, self._theta_md, *self._spare)
        plant_kernel.actuated_tensions(self._cable_rows, self._ea, self._dead, self._beta,
                                       self._q, self._qd, self._theta_m, self._theta_md,
                                       np.empty(8))
        plant_kernel.step(self._cable_rows, drives, self._rigid[0], self._rigid[1], self._ea,
                          self._dead, self._beta, kernel_array(self._last_torque), n, h,
                          self._q, self._qd, self._theta_m, self._theta_md, *self._spare,
                          self._half_array, self._counts_per_rad, self._length_per_count,
                          self._delta, np.empty(8), np.empty(8), np.empty(5), np.empty(8))
        plant_kernel.encoder_lengths(self._theta_m, self._counts_per_rad,
                                     self._length_per_count, self._delta, np.empty(8))
        rigid = np.empty((5, 6))
        rigid[:, :5], rigid[:, 5] = self._rigid
        plant_kernel.step_packed(self._cable_rows, drives, rigid, self._consts,
                                 self._encoder_consts, kernel_array(self._last_torque),
                                 self._buffers[self._current].copy(), np.empty(31), np.empty(29))

    # --------------------------------------------------------------- dynamics

    def _rigid_body_terms(self):
        """
        Inverse mass matrix (5, 5) and bias c + G (5,) at the current state (Eq. 56-58).

        Compiled (:func:`cdpr_simulation.plant_kernel.rigid_body_terms`); the numpy
        reference is :meth:`_rigid_body_terms_reference`.
        """
        inv, bias = np.empty((5, 5)), np.empty(5)
        if not plant_kernel.rigid_body_terms(self._q, self._qd, self._bodies, self._gravity,
                                             inv, bias):
            raise PlantStateError('the rigid-body terms are not finite at t = %.4f s '
                                  '(pose %s, rates %s)' % (self._time, self._q.tolist(),
                                                           self._qd.tolist()))
        return inv, bias

    def _rigid_body_terms_reference(self):
        """:meth:`_rigid_body_terms` with the model library's numpy interface."""
        idx = _POSE_INDEX
        mass, coriolis, gravity = dynamics.dynamics_terms(self._q, self._qd, self._params)
        inv = np.linalg.inv(mass.take(idx, 0).take(idx, 1))
        bias = (coriolis + gravity).take(idx)
        return kernel_array(inv), kernel_array(bias)

    def step(self, motor_torques, dt, sensors=None):
        """
        Advance the plant by ``dt`` under constant motor torques (brakes released).

        Parameters
        ----------
        motor_torques : array_like, shape (8,)
            Motor torques tau_m [N m] (names.JOINT_NAMES order; positive pays cable out).
        dt : float
            Duration [s], 0 < dt <= 0.1.
        sensors : ndarray, shape (29,), optional
            Float64 C-ordered array (e.g. a row of the offline stack's log) that
            receives the end state's encoder lengths :attr:`cable_lengths`, drive rates
            :attr:`cable_velocities`, true pose and actuated tensions
            :attr:`actuated_tensions`, columns ``plant_kernel.SENSOR_COLUMNS``; the
            plant keeps views of it as its cache of these values, so the caller must
            not write to it afterwards.

        Raises
        ------
        PlantStateError
            Non-finite or mis-shaped torques, bad dt, or a diverged / crashed state.

        """
        self._brake_angles = None
        self._advance(motor_torques, dt, sensors)

    def hold_step(self, dt, motor_torques=None):
        """
        Advance the plant by ``dt`` with the holding brakes engaged (ideal brakes).

        What a servo drive does whenever it does not apply a commanded torque
        (hold, quick stop, disabled, command watchdog): the brakes lock the
        motors at the angles they have at the first hold step after a
        :meth:`step` (at rest from then on), and the platform hangs on the
        cables. The platform is integrated over ``dt`` as by :meth:`step`, then
        the motors are put back at the locked angles, at rest: the brake
        carries whatever torque that takes. The simulated drive node and the
        offline stack both hold the winches with this method.

        Parameters
        ----------
        dt : float
            Duration [s], 0 < dt <= 0.1.
        motor_torques : array_like, shape (8,), optional
            Motor torques during the step [N m] (the effort a drive reports).
            Default: the cable load the brakes carry, -r_w f_c at the current
            state (Eq. 59 with the motor at rest), so that the motors stay put
            within the step too.

        Raises
        ------
        PlantStateError
            As :meth:`step`.

        """
        if self._brake_angles is None:
            self._brake_angles = self._theta_m.copy()
            self._theta_md[:] = 0.0
            self._tensions = None
        if motor_torques is None:
            motor_torques = -self._r_w * self._outputs()[0]
        self._advance(motor_torques, dt)
        self._theta_m[:] = self._brake_angles
        self._theta_md[:] = 0.0
        self._tensions = self._encoder = None

    @property
    def braked(self):
        """Whether the holding brakes lock the motors (since the last :meth:`hold_step`)."""
        return self._brake_angles is not None

    def _advance(self, motor_torques, dt, sensors=None):
        """Integrate the plant over ``dt`` under constant motor torques (see :meth:`step`)."""
        tau = kernel_array(motor_torques)
        if tau.shape != (8,):
            raise PlantStateError('motor_torques must have shape (8,), got %s' % (tau.shape,))
        dt = float(dt)
        if not math.isfinite(dt) or not 0.0 < dt <= _MAX_STEP:
            raise PlantStateError('dt must be in (0, %g] s, got %r' % (_MAX_STEP, dt))
        if self._plan[0] != dt:
            self._plan = self._step_plan(dt)
        _, n, h, drives = self._plan
        if self._rigid is None or self._time - self._rigid_time >= self._rigid_period - 1e-12:
            self._rigid = self._rigid_body_terms()
            self._rigid_time = self._time
        if self._rigid_packed_source is not self._rigid:
            self._rigid_packed[:, :5], self._rigid_packed[:, 5] = self._rigid
            self._rigid_packed_source = self._rigid
        if sensors is None:
            sensors = np.empty(29)
        current = self._current
        status = plant_kernel.step_packed(
            self._cable_rows, drives, self._rigid_packed, self._consts, self._encoder_consts, tau,
            self._buffers[current], self._buffers[1 - current], sensors)
        if status == plant_kernel.STEP_BAD_TORQUE:
            raise PlantStateError('motor_torques must be finite, got %s' % tau.tolist())
        if status == plant_kernel.STEP_DIVERGED:
            raise PlantStateError('the simulation diverged at t = %.4f s (substep %.3g s)'
                                  % (self._time, h))
        # The state arrays are never handed out (the properties copy): swap the buffers.
        self._current = current = 1 - current
        self._q, self._qd, self._qdd, self._theta_m, self._theta_md = self._views[current]
        self._time += dt
        self._last_torque = tau
        if status == plant_kernel.STEP_OUTSIDE:
            self._tensions = self._encoder = None
            self._check_inside_base()
        self._tensions = [sensors[21:29], None]
        self._encoder = sensors[0:8]

    def _check_inside_base(self):
        half = np.array(self._half)
        if np.any(np.abs(self._q[:3]) > half):
            raise PlantStateError('the platform left the base cuboid at t = %.4f s: '
                                  'position %s m, allowed |x|, |y|, |z| <= %s m'
                                  % (self._time, np.round(self._q[:3], 4).tolist(),
                                     half.tolist()))

    def _stiffness(self, theta_m):
        """
        Per-strand stiffness k = EA / (l0 + l_dead) [N/m] (list of 8) at motor angles theta_m.

        Reference implementation of :func:`cdpr_simulation.plant_kernel.strand_laws`.
        """
        return [self._ea / (r_w * angle + offset + self._dead)
                for r_w, angle, offset in zip(self._r_w_list, theta_m, self._offset_list)]

    def _outputs(self):
        """
        Tensions at the current state, computed once per state (lazily).

        Returns the list [actuated (8,), physical (12,) or None]: the physical
        tensions are filled in by :attr:`tensions` when first read.
        """
        if self._tensions is None:
            actuated = np.empty(8)
            plant_kernel.actuated_tensions(self._cable_rows, self._ea, self._dead, self._beta,
                                           self._q, self._qd, self._theta_m, self._theta_md,
                                           actuated)
            actuated.setflags(write=False)
            self._tensions = [actuated, None]
        return self._tensions

    # -------------------------------------------------------------- interface

    @property
    def params(self):
        """Parameters of the plant (RobotParams)."""
        return self._params

    @property
    def config(self):
        """Plant settings (PlantConfig)."""
        return self._config

    @property
    def time(self):
        """Time of the plant since construction [s]."""
        return self._time

    @property
    def substep(self):
        """Integration substep bound [s] (chosen at construction)."""
        return self._substep

    @property
    def highest_natural_frequency(self):
        """omega_max of the linearised plant at the initial pose [rad/s]."""
        return self._omega_max

    @property
    def motor_angles(self):
        """Encoder-quantised motor angles theta_m + delta / r_w (8,) [rad] (theta_m = l / r_w)."""
        return np.rint(self._theta_m * self._counts_per_rad) * self._step_rad \
            + self._delta / self._r_w

    @property
    def true_motor_angles(self):
        """Unquantised motor angles theta_m (8,) [rad] (ground truth)."""
        return self._theta_m.copy()

    @property
    def motor_velocities(self):
        """Motor angular velocities (8,) [rad/s] (the drives' estimate, exact here)."""
        return self._theta_md.copy()

    @property
    def cable_lengths(self):
        """Actuated cable lengths from the encoders, r_w theta_m + delta (8,) [m]."""
        if self._encoder is None:
            self._encoder = np.empty(8)
            plant_kernel.encoder_lengths(self._theta_m, self._counts_per_rad,
                                         self._length_per_count, self._delta, self._encoder)
        return self._encoder.copy()

    @property
    def encoder_length_offsets(self):
        """
        Constants c (8,) [m] with encoder length = unstretched length l0 + c, exactly.

        ``c = delta - offset`` (``l0 = r_w theta_m + offset``, encoder zero errors
        delta): for unstretched cables the encoders read ``|a_k - p - b_k| + c_k``
        (before the quantisation), what a calibration identifies as length offsets.
        """
        return self._delta - self._l0_offset

    @property
    def actuated_anchors(self):
        """Return the plant's anchors a_k (T_A) and 0b_k (sub-platform frames), (8, 3) each [m]."""
        return self._geometry.a.copy(), self._geometry.b_local.copy()

    @property
    def homing_pose(self):
        """Pose at which the encoders were homed (5,) [m, m, m, rad, rad]."""
        return self._home_pose.copy()

    @property
    def cable_velocities(self):
        """Actuated cable rates from the drives, r_w theta_m_dot (8,) [m/s]."""
        return self._r_w * self._theta_md

    @property
    def true_pose(self):
        """Return the true platform pose q (5,) [m, m, m, rad, rad]."""
        return self._q.copy()

    @property
    def true_pose_rates(self):
        """Return the true platform rate q_dot (5,) [m/s, m/s, m/s, rad/s, rad/s]."""
        return self._qd.copy()

    @property
    def true_pose_accelerations(self):
        """Platform acceleration q_ddot (5,) of the last substep [m/s^2, rad/s^2]."""
        return self._qdd.copy()

    @property
    def true_cable_lengths(self):
        """Geometric (stretched) actuated cable lengths (8,) [m]."""
        return self._geometry.vectors(self._q)[0]

    @property
    def tensions(self):
        """Ground-truth tensions of the 12 physical cables (12,) [N], i-major (read-only)."""
        outputs = self._outputs()
        if outputs[1] is None:
            physical = (outputs[0] / _STRANDS)[_PHYSICAL_SOURCE]
            physical.setflags(write=False)
            outputs[1] = physical
        return outputs[1]

    @property
    def actuated_tensions(self):
        """Ground-truth actuated tensions f_c (8,) [N], pairs summed (Eq. 33; read-only)."""
        actuated = self._outputs()[0]
        if actuated.flags.writeable:
            actuated = actuated.view()
            actuated.setflags(write=False)
        return actuated

    @property
    def static_tensions(self):
        """Actuated tensions (8,) [N] of the initial static equilibrium."""
        return self._static_tensions.copy()

    @property
    def holding_torques(self):
        """Motor torques (8,) [N m] that hold the initial equilibrium, -r_w f_c (Eq. 59)."""
        return -self._r_w * self._static_tensions

    @property
    def imu_yaw(self):
        """
        End-effector IMU yaw [rad] in [-pi, pi) (Eq. 6 of the true pose, bias, noise).

        One sample per plant state: reading it again before the next step gives
        the same value.
        """
        if self._imu_time != self._time or self._imu_yaw is None:
            self._imu_yaw = self._imu.measure(float(self._q[3]), float(self._q[4]),
                                              max(self._time - self._imu_time, 0.0))
            self._imu_time = self._time
        return self._imu_yaw

    @property
    def true_end_effector_angle(self):
        """End-effector angle phi of the true pose [rad], Eq. (6), not wrapped."""
        return self._imu.true_angle(float(self._q[3]), float(self._q[4]))

    def set_state(self, pose=None, pose_rates=None, motor_angles=None, motor_velocities=None):
        """
        Overwrite parts of the state (tests, resets); the others are kept.

        Parameters
        ----------
        pose, pose_rates : array_like, shape (5,), optional
            Platform pose [m, m, m, rad, rad] and rate.
        motor_angles, motor_velocities : array_like, shape (8,), optional
            Motor angles theta_m [rad] (unquantised) and rates [rad/s]. New motor
            angles release the brakes (the next :meth:`hold_step` locks them there).

        """
        if pose is not None:
            self._q = _vector('pose', pose, 5)
            self._check_inside_base()
        if pose_rates is not None:
            self._qd = _vector('pose_rates', pose_rates, 5)
        if motor_angles is not None:
            self._theta_m = _vector('motor_angles', motor_angles, 8)
            self._brake_angles = None
        if motor_velocities is not None:
            self._theta_md = _vector('motor_velocities', motor_velocities, 8)
        self._pack()
        self._tensions = self._encoder = None
        self._rigid = None
        self._imu_yaw = None

    def gravity_potential_energy(self):
        """
        Gravity potential of the platform's three bodies [J].

        ``-sum m g . r_com`` with r_p1 = p + R_z(theta1) c_p1, r_p2 = p + R_z(theta2)
        c_p2, r_ee = p + R_z(phi) c_ee (Eq. 35 and its analogues for the other
        bodies); its gradient over the 5 free coordinates is G of Eq. (58).
        """
        p = self._params
        q = self._q
        t1, t2 = geometry.subplatform_angles(q[3], q[4])                 # Eq. (4)-(5)
        phi = geometry.end_effector_angle(q[3], q[4], p)                 # Eq. (6)
        energy = 0.0
        for mass, com, angle in ((p.m_p1, p.c_p1, t1), (p.m_p2, p.c_p2, t2),
                                 (p.m_ee, p.c_ee, phi)):
            r = q[:3] + geometry.rotation_z(angle) @ np.asarray(com, dtype=float)
            energy -= mass * float(np.dot(p.g, r))
        return energy

    def elastic_energy(self):
        """Strain energy of the taut cables, sum EA (l - l0)^2 / (2 (l0 + l_dead)) [J]."""
        length = self._geometry.vectors(self._q)[0]
        l0 = self._r_w * self._theta_m + self._l0_offset
        stretch = np.maximum(length - l0, 0.0)
        return float(np.sum(_STRANDS * self._ea * stretch ** 2 / (2.0 * (l0 + self._dead))))

    def kinetic_energy(self):
        """Kinetic energy of platform (Eq. 56) and motors [J]."""
        mass = np.asarray(dynamics.mass_matrix(self._q, self._params),
                          dtype=float)[np.ix_(_POSE_COLUMNS, _POSE_COLUMNS)]
        return float(0.5 * self._qd @ mass @ self._qd
                     + 0.5 * np.sum(self._inertia * self._theta_md ** 2))
