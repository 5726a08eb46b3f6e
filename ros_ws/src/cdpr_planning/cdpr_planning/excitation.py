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

__all__ = ['DEFAULT_POSES', 'DEFAULT_TENSION_HEADROOM', 'EXCITATION_BOX', 'ExcitationError',
           'SegmentedTrajectory', 'excitation_poses', 'plan_excitation']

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


def _segments(start, poses, dwell, limits, rate):
    """Return the moves and dwells, each lasting a whole number of samples at ``rate``."""
    def samples(duration):
        return max(1, int(math.ceil(duration * rate - 1e-6))) / rate

    segments = []
    current = start
    for pose in list(poses) + [start]:
        duration = samples(max(min_move_duration(current, pose, limits), MIN_MOVE_DURATION))
        segments.append(point_to_point(current, pose, limits, duration=duration,
                                       name='excitation move'))
        if len(segments) < 2 * len(poses) + 1:
            segments.append(HoldTrajectory(pose, samples(dwell), name='excitation dwell'))
        current = pose
    return segments


def _sample(segments, params, rate):
    """
    Sample the segments into one CableTrajectory on the grid k / rate.

    Each move is sampled on its own (its duration is a whole number of samples);
    a dwell repeats one sample, so that its tension distribution is solved once.
    """
    parts = []
    for k, segment in enumerate(segments):
        if isinstance(segment, HoldTrajectory):
            one = sample_cable_trajectory(HoldTrajectory(segment.start_pose, 0.0), params,
                                          rate=rate)
            count = int(round(segment.duration * rate))
            parts.append({f: np.repeat(getattr(one, f), count, axis=0) for f in _FIELDS})
        else:
            cable = sample_cable_trajectory(segment, params, rate=rate)
            parts.append({f: getattr(cable, f)[0 if k == 0 else 1:] for f in _FIELDS})
    arrays = {f: np.concatenate([part[f] for part in parts]) for f in _FIELDS}
    n = len(arrays['q'])
    return CableTrajectory(t=np.arange(n) / rate, rate=rate, name=EXCITATION_NAME, **arrays)


def plan_excitation(params, n_poses=DEFAULT_POSES, dwell=0.8, seed=0,
                    start_pose=DEFAULT_START_POSE, limits=None, min_margin=2.0, rate=1000.0,
                    max_attempts=20, tension_headroom=DEFAULT_TENSION_HEADROOM):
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
    cap = np.asarray(params.f_max, dtype=float) - tension_headroom
    failed = -1
    for _ in range(max_attempts + 1):
        segments = _segments(start, poses, dwell, limits, rate)
        trajectory = SegmentedTrajectory(segments, name=EXCITATION_NAME)
        cable = _sample(segments, params, rate)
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
            # Segment 2j is the move to pose j, 2j + 1 its dwell, the last the return.
            # The move to pose j fails: drop pose j; if the move to its successor
            # (now the same segment) fails too, the start of the move is the
            # problem (a pose that every neighbour reaches through a cable
            # collision): drop pose j - 1 instead.
            j = min(k // 2, len(poses) - 1)
            if j == failed and j > 0:
                j -= 1
            failed = j
            poses.pop(j)
    raise ExcitationError('no excitation passed the checks after dropping %d poses'
                          % max_attempts)
