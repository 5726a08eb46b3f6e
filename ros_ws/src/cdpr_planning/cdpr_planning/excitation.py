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
Excitation motion of the self-calibration: dwells at poses that make the geometry visible.

The motion starts and ends at ``start_pose`` and visits ``n_poses`` dwell poses
with straight quintic moves (zero rate and acceleration at both ends, Eq. 65's
time law, :func:`~cdpr_planning.point_to_point.point_to_point`), each
followed by a hold of ``dwell`` seconds, during which the calibration averages
the encoder lengths and torques (:func:`cdpr_kinematics.calibration.dwell_samples`).

The dwell poses are chosen among quasi-random candidates (a scrambled Halton
sequence over x, y, z, psi, theta in ``EXCITATION_BOX``, which spans the frame:
the far poses are the ones that separate the vertical anchor coordinates from
the length offsets) that are in the dynamic feasible workspace at rest with a
tension margin of at least ``min_margin`` (the static box of Eq. 63, cable
diameter as clearance) and whose feedforward tensions at rest stay
``tension_headroom`` below f_max. The headroom is for the robot being calibrated:
its geometry is off, so its position loop pulls the redundant cables against each
other (in the ``geometry-3mm`` simulation up to 13 N above the planned tension at
a dwell), and a dwell planned at 41 N of a 50 N limit faulted the controller
(TENSION_LIMIT). From the candidates, a greedy D-optimal design picks the poses
one at a time, each maximising ``log det(I_0 + sum_i J_i^T J_i)`` of the reduced
identification Jacobian (:func:`cdpr_kinematics.calibration.reduced_problem`)
restricted to the 42 parameter directions that are not gauges; the rank-3
update of each candidate uses the matrix determinant lemma. The poses are then
visited in nearest-neighbour order from the start pose.

The sampled motion passes :func:`~cdpr_planning.goal_check.check_cable_trajectory`
(cable lengths, dynamic feasible workspace along the path, tension limits), as the
circle and the goals do, and its feedforward tensions stay ``tension_headroom``
below f_max on the moves too; a move that fails has its dwell pose removed and
the motion is planned again.

Creep samples (``creep_speed`` > 0)
-----------------------------------
At rest, a drive's friction torque is anywhere in the Coulomb band [-K_c, K_c]
(Eq. 60), so the tension ``-tau / r_w`` is uncertain by up to ``K_c / r_w``. While
the drive turns at a steady rate, its friction is ``K_c sign(w) + K_v w``, known
to the error of the model's K_c and K_v. With ``creep_speed``, the dwell at each
pose P is replaced by two creeps through it: at constant velocity from
``P - h d`` to ``P + h d`` and back, ``creep_time`` seconds each
(``h = creep_speed creep_time / 2``), where the direction d (:func:`creep_directions`)
makes every one of the 8 cable rates ``J_q(P) d`` nonzero, with ``|J_q d|`` at
most 1 and its smallest component as large as possible; the fastest cable
creeps at ``creep_speed``. The velocity steps at the start and at the reversal
are left to the position loop; the calibration samples the end of each creep,
where the platform moves at a constant rate (no acceleration, so the statics of
:func:`cdpr_kinematics.calibration.static_tensions` hold) and every drive
slides in a known direction (:func:`cdpr_kinematics.calibration.dwell_samples`
with ``creep=True``).
"""

import math

from cdpr_kinematics import calibration
from cdpr_kinematics.validation import integer, real, real_array
from cdpr_planning.cable_trajectory import CableTrajectory, sample_cable_trajectory
from cdpr_planning.goal_check import check_cable_trajectory, GoalRejected, Reason
from cdpr_planning.limits import MotionLimits
from cdpr_planning.point_to_point import MIN_MOVE_DURATION, min_move_duration, point_to_point
from cdpr_planning.pose_trajectory import HoldTrajectory, PoseTrajectory, TrajectoryError
import numpy as np

__all__ = ['CreepTrajectory', 'DEFAULT_POSES', 'DEFAULT_TENSION_HEADROOM', 'EXCITATION_BOX',
           'ExcitationError', 'SegmentedTrajectory', 'creep_directions', 'excitation_poses',
           'plan_excitation']

#: Sampled fields of a CableTrajectory (besides t, rate, name).
_FIELDS = ('q', 'qd', 'qdd', 'lengths', 'velocities', 'accelerations', 'tensions',
           'tension_feasible', 'tension_margin')
#: Name of the excitation trajectory.
EXCITATION_NAME = 'excitation'
#: Candidate box (low, high) of (x, y, z, psi, theta) [m, m, m, rad, rad], clipped to
#: the frame (|x|, |y|, |z| <= L_A / 2) and to [theta_min, theta_max]; the feasibility
#: filter cuts it to the workspace (the shipped robot: |x|, |y| <= 0.53 m,
#: z in [-0.35, 0.31] m, |psi| <= 0.75 rad).
EXCITATION_BOX = ((-0.6, -0.6, -0.45, -0.8, 0.0), (0.6, 0.6, 0.4, 0.8, math.pi))
#: Default number of dwell poses: 120 (213 s of motion with the default limits and dwell).
#: With 60, the weakest identified directions left 0.12-0.43 mm of static pose error on
#: the circle in the geometry-3mm simulation, up to +38 % of its true Cartesian error.
DEFAULT_POSES = 120
#: Default number of quasi-random candidates (about 1900 of them feasible in the box).
DEFAULT_CANDIDATES = 20000
#: Default distance of the planned tensions below f_max [N] (module docstring).
DEFAULT_TENSION_HEADROOM = 15.0
#: Start and end of the motion: the home pose of the offline stack.
DEFAULT_START_POSE = (0.0, 0.0, 0.1, 0.0, 0.5 * math.pi)
#: Random directions tried per pose by :func:`creep_directions` before its linear program.
CREEP_TRIALS = 4000


class CreepTrajectory(PoseTrajectory):
    """
    Straight motion at a constant pose rate: ``q(t) = start + velocity t``.

    Parameters
    ----------
    start : array_like, shape (5,)
        Pose at t = 0 [m, m, m, rad, rad].
    velocity : array_like, shape (5,)
        Pose rate [m/s, m/s, m/s, rad/s, rad/s].
    duration : float
        [s].
    name : str

    """

    def __init__(self, start, velocity, duration, name='excitation creep'):
        """Store the start pose and the rate."""
        super().__init__(duration, name)
        self._start = real_array('creep start pose', start, shape=(5,), error=TrajectoryError)
        self._velocity = real_array('creep velocity', velocity, shape=(5,),
                                    error=TrajectoryError)

    def _evaluate(self, t):
        t = np.asarray(t, dtype=float)[..., None]
        q = self._start + self._velocity * t
        qd = np.broadcast_to(self._velocity, q.shape).copy()
        return q, qd, np.zeros_like(q)


class ExcitationError(ValueError):
    """The excitation cannot be planned (bad arguments, too few feasible poses)."""


class SegmentedTrajectory(PoseTrajectory):
    """
    Pose trajectories played one after the other.

    Parameters
    ----------
    segments : sequence of PoseTrajectory
        Each starts where the previous one ends (checked to 1e-9).
    name : str

    """

    def __init__(self, segments, name=EXCITATION_NAME):
        """Store the segments and their start times."""
        segments = list(segments)
        if not segments:
            raise TrajectoryError('a segmented trajectory needs at least one segment')
        for k in range(1, len(segments)):
            gap = np.max(np.abs(segments[k].start_pose - segments[k - 1].end_pose))
            if gap > 1e-9:
                raise TrajectoryError('segment %d starts %.3g away from the end of segment %d'
                                      % (k, gap, k - 1))
        durations = np.array([s.duration for s in segments])
        super().__init__(float(np.sum(durations)), name)
        self.segments = segments
        self.starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])

    def _evaluate(self, t):
        shape = np.shape(t)
        flat = np.ravel(t)
        index = np.clip(np.searchsorted(self.starts, flat, side='right') - 1, 0,
                        len(self.segments) - 1)
        q, qd, qdd = (np.empty((flat.size, 5)) for _ in range(3))
        for k in np.unique(index):
            rows = index == k
            local = np.clip(flat[rows] - self.starts[k], 0.0, self.segments[k].duration)
            q[rows], qd[rows], qdd[rows] = self.segments[k].evaluate(local)
        return tuple(a.reshape(shape + (5,)) for a in (q, qd, qdd))


def _candidates(params, n_candidates, seed, min_margin, box, headroom=0.0):
    """Feasible candidates (C, 5) and their feedforward tensions at rest (C, 8) [N]."""
    from scipy.stats import qmc
    from cdpr_planning.cable_trajectory import feedforward_tensions
    from cdpr_kinematics.workspace import trajectory_feasibility
    low, high = (np.asarray(b, dtype=float) for b in box)
    high = high.copy()
    high[4] = min(high[4], params.theta_max)
    low = low.copy()
    low[4] = max(low[4], params.theta_min)
    half = 0.5 * np.array([params.L_A1, params.L_A2, params.L_A3])
    low[:3] = np.maximum(low[:3], -half)
    high[:3] = np.minimum(high[:3], half)
    x = qmc.scale(qmc.Halton(5, seed=seed).random(n_candidates), low, high)
    zero = np.zeros_like(x)
    batch = trajectory_feasibility(x, zero, zero, params, clearance=params.cable_diameter)
    keep = batch.feasible & (batch.margin >= min_margin)
    x = x[keep]
    zero = np.zeros_like(x)
    tensions, feasible, _ = feedforward_tensions(x, zero, zero, params)
    keep = feasible & np.all(tensions <= np.asarray(params.f_max) - headroom, axis=1)
    return x[keep], tensions[keep]


def excitation_poses(params, n_poses=DEFAULT_POSES, n_candidates=DEFAULT_CANDIDATES, seed=0,
                     min_margin=2.0, box=EXCITATION_BOX, start_pose=DEFAULT_START_POSE,
                     tension_headroom=DEFAULT_TENSION_HEADROOM):
    """
    Choose the dwell poses: feasible at rest, greedy D-optimal, nearest-neighbour order.

    Parameters
    ----------
    params : RobotParams
        Nominal model.
    n_poses : int
        Number of dwell poses, in [12, 400].
    n_candidates : int
        Number of quasi-random candidates before the feasibility filter.
    seed : int
        Seed of the scrambled Halton sequence.
    min_margin : float
        Smallest tension margin at rest of a candidate [N].
    box : ((5,), (5,))
        Candidate box (low, high) [m, m, m, rad, rad].
    start_pose : array_like, shape (5,)
        Where the tour starts.
    tension_headroom : float
        Smallest distance of the feedforward tensions at rest below f_max [N].

    Returns
    -------
    ndarray, shape (n_poses, 5)

    Raises
    ------
    ExcitationError
        Bad arguments, or fewer feasible candidates than poses.

    """
    n_poses = integer('n_poses', n_poses, ExcitationError, low=12, high=400)
    n_candidates = integer('n_candidates', n_candidates, ExcitationError, low=n_poses,
                           high=10 ** 6)
    seed = integer('seed', seed, ExcitationError, low=0, high=2 ** 32 - 1)
    min_margin = real('min_margin', min_margin, ExcitationError, low=0.0)
    start = real_array('start_pose', start_pose, shape=(5,), error=ExcitationError)
    headroom = real('tension_headroom [N]', tension_headroom, ExcitationError, low=0.0)
    pool, _ = _candidates(params, n_candidates, seed, min_margin, box, headroom)
    if len(pool) < n_poses:
        raise ExcitationError('only %d of %d candidates are feasible at rest with a %.1f N '
                              'margin and tensions %.1f N below f_max; %d poses asked'
                              % (len(pool), n_candidates, min_margin, headroom, n_poses))
    lengths, jac_q, jac_theta = calibration.model_jacobians(
        pool, np.zeros(calibration.N_PARAMETERS), params)
    gauges = calibration.gauge_basis(params)
    full, _ = np.linalg.qr(gauges, mode='complete')
    seen = full[:, gauges.shape[1]:]                          # (56, 42) not gauges
    _, j_red = calibration.reduced_problem(np.zeros_like(lengths), jac_q, jac_theta @ seen)
    rows = j_red.reshape(len(pool), 3, -1)                    # (C, 3, 42)
    # Greedy D-optimal design: information I = eps I + sum J_i^T J_i, each step the
    # candidate with the largest det(I_3 + J_c I^-1 J_c^T) (determinant lemma).
    inverse = np.eye(rows.shape[-1]) / 1e-6
    chosen = []
    available = np.ones(len(pool), dtype=bool)
    for _ in range(n_poses):
        gain = np.einsum('cik,kl,cjl->cij', rows, inverse, rows)
        score = np.linalg.slogdet(np.eye(3)[None] + gain)[1]
        score[~available] = -np.inf
        best = int(np.argmax(score))
        chosen.append(best)
        available[best] = False
        jb = rows[best]
        middle = np.linalg.inv(np.eye(3) + jb @ inverse @ jb.T)
        inverse = inverse - inverse @ jb.T @ middle @ jb @ inverse       # Woodbury
    poses = pool[chosen]
    # Visit in nearest-neighbour order (angles weighted by 0.2 m/rad).
    weight = np.array([1.0, 1.0, 1.0, 0.2, 0.2])
    order = []
    current = start
    left = list(range(len(poses)))
    while left:
        dist = [np.linalg.norm((poses[k] - current) * weight) for k in left]
        k = left.pop(int(np.argmin(dist)))
        order.append(k)
        current = poses[k]
    return poses[order]


def creep_directions(poses, params, trials=CREEP_TRIALS, seed=0, max_pose_rate=3.0):
    """
    Pose directions in which all 8 cables move, the slowest as fast as possible.

    For each pose, the direction d maximises ``min_k s_k (J_q d)_k`` subject to
    ``s_k (J_q d)_k <= 1`` (every cable rate at most 1 per unit rate along d, in
    the sign pattern s) and ``|d_i| <= max_pose_rate`` (the platform does not move
    far where the cables barely change), J_q (8, 5) the Jacobian of the cable lengths (Eq. 9, 30)
    of the nominal model: the best of ``trials`` random directions picks s, a
    linear program (scipy ``linprog``) refines d within it.

    Parameters
    ----------
    poses : array_like, shape (N, 5)
        [m, m, m, rad, rad].
    params : RobotParams
        Nominal model.
    trials : int
        Random directions per pose.
    seed : int
        Seed of the random directions.
    max_pose_rate : float
        Bound of each component of d before its scaling [m/m, rad/m].

    Returns
    -------
    directions : ndarray, shape (N, 5)
        d, with ``max_k |J_q d|_k = 1`` [m/m, rad/m].
    slowest : ndarray, shape (N,)
        ``min_k |J_q d|_k`` (the slowest cable relative to the fastest), in (0, 1].

    Raises
    ------
    ExcitationError
        Bad arguments, or a pose where no direction moves all 8 cables.

    """
    from scipy.optimize import linprog
    poses = real_array('poses', poses, error=ExcitationError)
    if poses.ndim != 2 or poses.shape[1] != 5:
        raise ExcitationError('poses must have shape (N, 5), got %s' % (poses.shape,))
    trials = integer('trials', trials, ExcitationError, low=1, high=10 ** 6)
    bound = real('max_pose_rate', max_pose_rate, ExcitationError, low=0.0, low_open=True)
    _, jac_q, _ = calibration.model_jacobians(poses, np.zeros(calibration.N_PARAMETERS),
                                              params)
    rng = np.random.default_rng(seed)
    directions = np.empty_like(poses)
    slowest = np.empty(len(poses))
    for i, jac in enumerate(jac_q):
        trial = rng.uniform(-bound, bound, (trials, 5))
        rates = trial @ jac.T                                          # (T, 8)
        score = np.min(np.abs(rates), axis=1) / np.max(np.abs(rates), axis=1)
        signs = np.sign(rates[int(np.argmax(score))])
        # Variables (d (5), m): maximise m, s_k (J d)_k >= m, s_k (J d)_k <= 1.
        signed = signs[:, None] * jac
        a_ub = np.block([[-signed, np.ones((8, 1))], [signed, np.zeros((8, 1))]])
        b_ub = np.concatenate([np.zeros(8), np.ones(8)])
        lp = linprog(np.r_[np.zeros(5), -1.0], A_ub=a_ub, b_ub=b_ub,
                     bounds=[(-bound, bound)] * 5 + [(0.0, 1.0)], method='highs')
        if not lp.success or lp.x[5] <= 1e-6:
            raise ExcitationError('pose %d (%s): no direction moves all 8 cables'
                                  % (i, np.array2string(poses[i], precision=3)))
        d = lp.x[:5]
        rate = np.abs(jac @ d)
        directions[i] = d / np.max(rate)
        slowest[i] = np.min(rate) / np.max(rate)
    return directions, slowest


def _segments(start, poses, dwell, limits, rate, creep=None):
    """
    Return the moves and dwells, each lasting a whole number of samples at ``rate``.

    ``creep`` (directions (N, 5), speed [m/s], time [s]): the dwell at each pose is
    two creeps through it instead (module docstring); the move goes to the
    start of the first.
    """
    def samples(duration):
        return max(1, int(math.ceil(duration * rate - 1e-6))) / rate

    segments = []
    current = start
    for j, pose in enumerate(list(poses) + [start]):
        last = j == len(poses)
        target = pose
        if creep is not None and not last:
            directions, speed, creep_time = creep
            creep_time = samples(creep_time)
            velocity = speed * directions[j]
            target = pose - 0.5 * creep_time * velocity
        duration = samples(max(min_move_duration(current, target, limits), MIN_MOVE_DURATION))
        segments.append(point_to_point(current, target, limits, duration=duration,
                                       name='excitation move'))
        current = target
        if last:
            break
        if creep is None:
            segments.append(HoldTrajectory(pose, samples(dwell), name='excitation dwell'))
            continue
        forward = CreepTrajectory(target, velocity, creep_time)
        segments.append(forward)
        segments.append(CreepTrajectory(forward.end_pose, -velocity, creep_time))
        current = segments[-1].end_pose
    return segments


def _sample(segments, params, rate, cache=None):
    """
    Sample the segments into one CableTrajectory on the grid k / rate.

    Each move is sampled on its own (its duration is a whole number of samples);
    a dwell repeats one sample, so that its tension distribution is solved once.
    ``cache`` (dict) keeps each move's and creep's samples for the next attempt of
    :func:`plan_excitation` (the segments away from a dropped pose are the same).
    """
    parts = []
    cache = {} if cache is None else cache
    for k, segment in enumerate(segments):
        key = (type(segment).__name__, segment.start_pose.tobytes(),
               segment.end_pose.tobytes(), segment.duration, k == 0)
        if key in cache:
            parts.append(cache[key])
        elif isinstance(segment, HoldTrajectory):
            one = sample_cable_trajectory(HoldTrajectory(segment.start_pose, 0.0), params,
                                          rate=rate)
            count = int(round(segment.duration * rate))
            parts.append({f: np.repeat(getattr(one, f), count, axis=0) for f in _FIELDS})
        else:
            cable = sample_cable_trajectory(segment, params, rate=rate)
            parts.append({f: getattr(cable, f)[0 if k == 0 else 1:] for f in _FIELDS})
        cache[key] = parts[-1]
    arrays = {f: np.concatenate([part[f] for part in parts]) for f in _FIELDS}
    n = len(arrays['q'])
    return CableTrajectory(t=np.arange(n) / rate, rate=rate, name=EXCITATION_NAME, **arrays)


def plan_excitation(params, n_poses=DEFAULT_POSES, dwell=0.8, seed=0,
                    start_pose=DEFAULT_START_POSE, limits=None, min_margin=2.0, rate=1000.0,
                    max_attempts=20, tension_headroom=DEFAULT_TENSION_HEADROOM,
                    creep_speed=None, creep_time=0.6):
    """
    Plan the checked excitation motion of the self-calibration (module docstring).

    Parameters
    ----------
    params : RobotParams
        Nominal model (the one the robot runs when it is calibrated).
    n_poses : int
        Number of dwell poses (56 parameters, 3 redundant lengths per pose: at
        least 19 see every direction once; more average the noise down, the weak
        directions with it: ``DEFAULT_POSES``).
    dwell : float
        Hold at each pose [s], in [0.2, 10] (the calibration averages the last 0.1 s).
    seed : int
        Seed of the candidate poses.
    start_pose : array_like, shape (5,)
        Start and end of the motion [m, m, m, rad, rad].
    limits : MotionLimits, optional
        Velocity and acceleration limits of the moves (default ``MotionLimits()``).
    min_margin : float
        Smallest tension margin at rest of a dwell pose [N].
    rate : float
        Sample rate [Hz] (the control rate).
    max_attempts : int
        Dwell poses that may be dropped because a move fails the checks.
    tension_headroom : float
        Smallest distance of the feedforward tensions below f_max [N], at the dwell
        poses and along the moves (module docstring).
    creep_speed : float, optional
        Rate of the fastest cable in the creeps through each pose [m/s], in
        (0, 0.05]; None: rest dwells of ``dwell`` seconds (module docstring).
    creep_time : float
        Duration of each of the two creeps per pose [s], in [0.2, 10] (the
        calibration averages the last 0.1 s; the position loop needs about 0.3 s
        to settle into the creep after the velocity step).

    Returns
    -------
    CableTrajectory
        The checked motion (same type as ``offline_stack.plan_circle``).

    Raises
    ------
    ExcitationError
        Bad arguments, or no checked motion after ``max_attempts`` drops.
    GoalRejected
        The start pose itself is not feasible.

    """
    dwell = real('dwell [s]', dwell, ExcitationError, low=0.2, high=10.0)
    limits = MotionLimits() if limits is None else limits
    if not isinstance(limits, MotionLimits):
        raise ExcitationError('limits must be MotionLimits, got %r' % (limits,))
    start = real_array('start_pose', start_pose, shape=(5,), error=ExcitationError)
    poses = list(excitation_poses(params, n_poses, seed=seed, min_margin=min_margin,
                                  start_pose=start, tension_headroom=tension_headroom))
    rate = real('rate [Hz]', rate, ExcitationError, low=1.0, high=1e5)
    if creep_speed is not None:
        creep_speed = real('creep_speed [m/s]', creep_speed, ExcitationError, low=0.0,
                           high=0.05, low_open=True)
        creep_time = real('creep_time [s]', creep_time, ExcitationError, low=0.2, high=10.0)
        directions = list(creep_directions(poses, params)[0])
    per_pose = 2 if creep_speed is None else 3
    cap = np.asarray(params.f_max, dtype=float) - tension_headroom
    failed = -1
    cache = {}
    for _ in range(max_attempts + 1):
        creep = None if creep_speed is None else (directions, creep_speed, creep_time)
        segments = _segments(start, poses, dwell, limits, rate, creep)
        trajectory = SegmentedTrajectory(segments, name=EXCITATION_NAME)
        cable = _sample(segments, params, rate, cache)
        try:
            check_cable_trajectory(cable, params)
            over = np.flatnonzero(np.any(cable.tensions > cap, axis=1))
            if not len(over):
                return cable
            raise GoalRejected(
                Reason.TENSION_LIMITS, 'feedforward tension %.2f N at t = %.3f s: less than '
                'the %.1f N headroom below f_max' % (np.max(cable.tensions[over[0]]),
                                                     cable.t[over[0]], tension_headroom),
                time=float(cable.t[over[0]]))
        except GoalRejected as rejection:
            if rejection.time is None or len(poses) <= 12:
                raise
            k = int(np.searchsorted(trajectory.starts, rejection.time, side='right') - 1)
            # Segment 2j is the move to pose j, 2j + 1 its dwell (3j: the move, 3j + 1,
            # 3j + 2 its creeps), the last the return. The move to pose j fails: drop
            # pose j; if the move to its successor (now the same segment) fails too,
            # the start of the move is the problem (a pose that every neighbour
            # reaches through a cable collision): drop pose j - 1 instead.
            j = min(k // per_pose, len(poses) - 1)
            if j == failed and j > 0:
                j -= 1
            failed = j
            poses.pop(j)
            if creep_speed is not None:
                directions.pop(j)
    raise ExcitationError('no excitation passed the checks after dropping %d poses'
                          % max_attempts)
