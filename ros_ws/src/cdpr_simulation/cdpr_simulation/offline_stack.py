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
The whole stack without ROS, in simulated time: planning -> controller -> plant -> FK.

Same cores as the nodes:

- planning (:mod:`cdpr_planning`): the paper's circle (Eq. 65), or a
  point-to-point move to a goal checked before any motion
  (:func:`~cdpr_planning.goal_check.plan_checked_move`; a rejected
  goal raises :class:`~cdpr_planning.goal_check.GoalRejected` and
  nothing moves);
- controller (:class:`cdpr_control.controller.JointSpaceController`) at the
  control rate, with the MODEL parameters;
- plant (:class:`cdpr_simulation.simulated_robot.SimulatedRobot`) with the PLANT
  parameters of a mismatch preset (``none`` or ``default``), homed at the
  start pose with the model's inverse kinematics (what homing the real robot
  at a known pose does);
- forward kinematics of the encoder lengths at ``fk_rate`` (default: every
  cycle), warm-started Gauss-Newton from the last FK pose with the closed form
  at the start and as fallback (:class:`cdpr_kinematics.fk_tracking.FkTracker`);
  the end-effector IMU at ``imu_rate``.

Sequence: engage (hold the start pose) for ``settle_time``, track the
trajectory, hold its end for ``final_hold_time``. The loop is unpaced (it
runs as fast as it can): there are no overruns by construction (reported as
0); the controller's compute time per cycle is measured instead.

Everything is kept in arrays during the loop and written afterwards to
``run.mcap`` (:func:`write_recording`) with the topics and types of the ROS
graph, so that the recording does not slow the loop down.
"""

import dataclasses
import math
import pathlib
import threading
import time

from cdpr_common import controller_status, names
from cdpr_control.controller import ControllerState, DriveMode, JointSpaceController
from cdpr_control.controller_config import load_controller_config
from cdpr_kinematics import geometry, inverse_kinematics
from cdpr_kinematics.fk_tracking import FkTracker
from cdpr_kinematics.forward_kinematics import NoRealSolutionError
from cdpr_kinematics.params import load_robot_params
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.circle import circle_trajectory
from cdpr_planning.goal_check import (check_cable_trajectory, GoalRejected, GoalRequest,
                                      plan_checked_move, Reason)
from cdpr_planning.goal_supervisor import (DEFAULT_GOAL_TOLERANCE, DEFAULT_SETTLE_TIME,
                                           DEFAULT_START_TIMEOUT, GoalSupervisor, Status)
from cdpr_recording import _message_dicts as md
from cdpr_recording.mcap_recording import McapRecorder
from cdpr_simulation.sim_imu import quaternion_from_yaw
from cdpr_simulation.simulated_robot import physical_tensions, PlantStateError, SimulatedRobot
from cdpr_simulation.simulation_config import apply_mismatch, load_simulation_config
from cdpr_simulation.simulation_truth import simulation_truth, TRUTH_METADATA, truth_metadata
import numpy as np

__all__ = ['OfflineRun', 'OfflineStackError', 'plan_circle', 'plan_goal', 'run_offline',
           'write_recording', 'HOME_POSE']

#: Start pose of goal runs: centre of the circle of Eq. (65), psi = 0, theta = 90 deg.
HOME_POSE = (0.0, 0.0, 0.1, 0.0, 0.5 * math.pi)

#: Rate of the sample batches, joint states and desired pose in a recording [Hz]
#: (the controller's and planner's publish rates of nodes.yaml).
PUBLISH_RATE = 100.0


class OfflineStackError(ValueError):
    """The offline run was asked something impossible (bad duration, preset, ...)."""


@dataclasses.dataclass(eq=False)
class OfflineRun:
    """
    Everything an offline run produced; arrays at the control rate unless noted.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time of each control cycle [s] (simulated).
    lengths, velocities : ndarray, shape (N, 8)
        Encoder cable lengths [m] and drive rates [m/s] fed to the controller.
    torques : ndarray, shape (N, 8)
        Commanded motor torques [N m].
    modes : ndarray of int, shape (N,)
        Drive mode of each command (cdpr_msgs/ControlSamples MODE_*).
    states : ndarray of int, shape (N,)
        ControllerState after each cycle.
    reference_lengths : ndarray, shape (N, 8)
        Cable lengths the controller tracked [m].
    reference_pose, true_pose : ndarray, shape (N, 5)
        Desired and true platform pose [m, m, m, rad, rad].
    compute_time : ndarray, shape (N,)
        Wall time of each controller update [s].
    fk_index, imu_index, tension_index : ndarray of int
        Cycles at which FK, IMU and ground-truth tensions were sampled.
    fk_pose : ndarray, shape (M, 5)
        FK pose of the encoder lengths (NaN where FK failed).
    fk_rms : ndarray, shape (M,)
        FK residual RMS [m].
    imu_yaw : ndarray, shape (K,)
        IMU yaw [rad].
    tensions : ndarray, shape (J, 12)
        Ground-truth physical cable tensions [N].
    actuated_tensions : ndarray, shape (J, 8)
        Ground-truth actuated tensions [N] (pairs summed).
    trajectory : CableTrajectory
        The planned motion.
    trajectory_start : float
        Time at which the controller started it [s].
    goal_statuses : list of (time [s], status, reason, message)
        ``status`` and ``reason`` as int: the values of
        :class:`cdpr_planning.goal_supervisor.Status` and
        :class:`cdpr_planning.goal_check.Reason` (cdpr_msgs/GoalStatus).
    info : dict
        Run description (preset, feedforward, seeds, wall times).
    model_params, plant_params : RobotParams
        The controller's model and the plant's parameters.
    truth : dict
        The plant's true geometry, :func:`cdpr_simulation.simulation_truth.simulation_truth`.

    """

    t: np.ndarray
    lengths: np.ndarray
    velocities: np.ndarray
    torques: np.ndarray
    modes: np.ndarray
    states: np.ndarray
    reference_lengths: np.ndarray
    reference_pose: np.ndarray
    true_pose: np.ndarray
    compute_time: np.ndarray
    fk_index: np.ndarray
    fk_pose: np.ndarray
    fk_rms: np.ndarray
    imu_index: np.ndarray
    imu_yaw: np.ndarray
    tension_index: np.ndarray
    tensions: np.ndarray
    actuated_tensions: np.ndarray
    trajectory: object
    trajectory_start: float
    goal_statuses: list
    info: dict
    model_params: object = None
    plant_params: object = None
    truth: dict = None


def plan_circle(params, period=5.0):
    """
    Plan the paper's test circle, Eq. (65), sampled at 1 kHz and checked.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    period : float
        Period T of Eq. (65) [s], in [1, 60].

    Returns
    -------
    CableTrajectory

    Raises
    ------
    OfflineStackError
        Period out of range.
    GoalRejected
        The circle leaves the workspace or the tension limits for these parameters.

    """
    period = float(period)
    if not math.isfinite(period) or not 1.0 <= period <= 60.0:
        raise OfflineStackError('circle period must be within [1, 60] s, got %r' % period)
    trajectory = sample_cable_trajectory(circle_trajectory(period=period), params)
    check_cable_trajectory(trajectory, params)
    return trajectory


def plan_goal(params, goal, duration=0.0, start_pose=HOME_POSE):
    """
    Plan a checked point-to-point move from ``start_pose`` to ``goal``.

    Parameters
    ----------
    params : RobotParams
        Model parameters.
    goal : array_like, shape (5,)
        Goal pose (x, y, z, psi, theta) [m, m, m, rad, rad].
    duration : float
        Motion time [s]; 0 derives it from the configured limits.
    start_pose : array_like, shape (5,)
        Where the platform starts.

    Returns
    -------
    CableTrajectory

    Raises
    ------
    GoalRejected
        The goal fails a check (reason and message say which); nothing moves.

    """
    request = GoalRequest(pose=tuple(float(v) for v in np.asarray(goal, dtype=float).ravel()),
                          duration=float(duration))
    return plan_checked_move(np.asarray(start_pose, dtype=float), request, params)


def _run_paced(cycle, n_cycles, dt):
    """Run ``cycle(k)`` for k = 0..n_cycles-1 on a RealtimeLoop at period dt; return its stats."""
    from cdpr_control.realtime_loop import RealtimeLoop
    done = threading.Event()
    counter = [0]

    def callback(now, deadline):
        k = counter[0]
        if done.is_set():
            return
        if k >= n_cycles or not cycle(k):
            done.set()
            return
        counter[0] = k + 1

    # realtime=False: no SCHED_FIFO for a demo on a shared machine.
    loop = RealtimeLoop(callback, period=dt, realtime=False, name='cdpr_offline_stack')
    loop.start()
    try:
        while not done.wait(0.1):
            if not loop.running:
                break
    finally:
        loop.stop()
    if loop.error is not None:
        raise loop.error
    return loop.stats()


@dataclasses.dataclass(eq=False)
class _Stack:
    """
    The simulated robot and the controller of one run, set up (:func:`_build_stack`).

    Attributes
    ----------
    params, nominal, plant_params : RobotParams
        The controller's model, the nominal parameters and the plant's (mismatched) ones.
    plant_config : PlantConfig
        The plant's configuration (noise, substeps, ...).
    mismatch_seed : int
        Seed the mismatch was drawn with.
    config : ControllerConfig
        The controller's configuration (feedforward switched off if asked).
    rate, dt : float
        Control rate [Hz] and period [s].
    robot : SimulatedRobot
        The plant, homed, at the start pose.
    truth : dict
        Its true geometry (:func:`cdpr_simulation.simulation_truth.simulation_truth`).
    controller : JointSpaceController
        Engaged, holding the start pose.
    tracker : FkTracker
        Forward kinematics of the encoder lengths (model parameters).

    """

    params: object
    nominal: object
    plant_params: object
    plant_config: object
    mismatch_seed: int
    config: object
    rate: float
    dt: float
    robot: object
    truth: dict
    controller: object
    tracker: object


@dataclasses.dataclass(frozen=True)
class _Schedule:
    """
    Cycle numbers of a run (:func:`_schedule`): settle, track, hold; sampling periods.

    Attributes
    ----------
    settle : int
        Cycle at which the controller loads the trajectory (after ``settle_time``).
    n_cycles : int
        Cycles of the run: settle, trajectory, ``final_hold_time``.
    estop_cycle : int or None
        Cycle of the emergency stop request (None: none).
    fk_every, imu_every, tension_every : int
        FK, IMU and ground-truth tensions every that many cycles.

    """

    settle: int
    n_cycles: int
    estop_cycle: object
    fk_every: int
    imu_every: int
    tension_every: int


class _Logs:
    """
    Arrays the loop fills, allocated once for the whole run (``N = n_cycles``).

    The plant's sensors of cycle k are written into row k of ``sensor`` by the
    step of cycle k - 1 (``SimulatedRobot.step(..., sensors=row)``, columns
    ``plant_kernel.SENSOR_COLUMNS``): no copies in the loop. ``lengths``,
    ``velocities``, ``true_pose`` and ``actuated`` are views of its columns.
    """

    def __init__(self, n_cycles):
        self.sensor = np.full((n_cycles + 1, 29), np.nan)
        self.lengths, self.velocities = self.sensor[:, 0:8], self.sensor[:, 8:16]
        self.true_pose, self.actuated = self.sensor[:, 16:21], self.sensor[:, 21:29]
        self.torques = np.full((n_cycles + 1, 8), np.nan)
        self.reference_lengths = np.full((n_cycles + 1, 8), np.nan)
        self.reference_index = np.zeros(n_cycles, dtype=int)    # trajectory sample per cycle
        self.reference_pose = np.full((n_cycles, 5), np.nan)
        self.compute_time = np.zeros(n_cycles)
        self.modes = np.zeros(n_cycles, dtype=int)
        self.states = np.zeros(n_cycles, dtype=int)
        self.fk_pose = np.full((n_cycles, 5), np.nan)
        self.fk_rms = np.full(n_cycles, np.nan)
        self.imu_index, self.imu_yaw = [], []


@dataclasses.dataclass(frozen=True)
class _LoopOutcome:
    """
    How the loop ended (:func:`_run_loop`).

    Attributes
    ----------
    executed : int
        Cycles run.
    start_cycle : int or None
        Cycle at which the controller started tracking (None: never).
    failure : str
        Why the plant stopped ('' if it did not).
    wall : float
        Wall time of the loop [s].
    loop_stats : dict or None
        RealtimeLoop statistics of a paced run.

    """

    executed: int
    start_cycle: object
    failure: str
    wall: float
    loop_stats: object


def _build_stack(trajectory, params, mismatch, feedforward, sim_config, controller_config,
                 seed, nominal_params, mismatch_seed):
    """Make the plant (mismatch preset, homed) and the engaged controller; see run_offline."""
    preset = sim_config.preset(mismatch)
    nominal = params if nominal_params is None else nominal_params
    mismatch_seed = (sim_config.offline.mismatch_seed if mismatch_seed is None
                     else int(mismatch_seed))
    plant_params, plant_config = apply_mismatch(nominal, sim_config.plant, preset,
                                                seed=mismatch_seed)
    config = load_controller_config() if controller_config is None else controller_config
    if not feedforward:
        config = config.replace(drive_feedforward=False, tension_feedforward=False)
    rate = config.rate
    if abs(trajectory.rate - rate) > 1e-9 * rate:
        raise OfflineStackError('trajectory rate %g Hz differs from the control rate %g Hz'
                                % (trajectory.rate, rate))
    start_pose = np.array(trajectory.q[0])
    homing_pose = start_pose if preset.homing_pose is None else np.array(preset.homing_pose)
    home = inverse_kinematics.cable_lengths(homing_pose, nominal)       # Eq. (9), nominal
    robot = SimulatedRobot(plant_params, plant_config, initial_pose=start_pose, seed=seed,
                           home_lengths=home, homing_pose=preset.homing_pose)
    truth = simulation_truth(robot, nominal, mismatch, mismatch_seed)
    controller = JointSpaceController(params, config)
    controller.engage(start_pose, robot.cable_lengths)
    return _Stack(params=params, nominal=nominal, plant_params=plant_params,
                  plant_config=plant_config, mismatch_seed=mismatch_seed, config=config,
                  rate=rate, dt=1.0 / rate, robot=robot, truth=truth, controller=controller,
                  tracker=FkTracker(params))


def _schedule(offline, rate, n_samples, estop_at):
    """Cycle numbers of a run of a trajectory of ``n_samples`` samples; see run_offline."""
    dt = 1.0 / rate
    settle = int(round(offline.settle_time * rate))
    hold = int(round(offline.final_hold_time * rate))
    n_cycles = settle + n_samples + hold
    estop_cycle = None
    if estop_at is not None:
        estop_at = float(estop_at)
        if not (math.isfinite(estop_at) and 0.0 <= estop_at < n_cycles * dt):
            raise OfflineStackError('estop_at must be in [0, %g) s (the run), got %r'
                                    % (n_cycles * dt, estop_at))
        estop_cycle = min(n_cycles - 1, int(round(estop_at * rate)))
    return _Schedule(settle=settle, n_cycles=n_cycles, estop_cycle=estop_cycle,
                     fk_every=max(1, int(round(rate / offline.fk_rate))),
                     imu_every=max(1, int(round(rate / offline.imu_rate))),
                     tension_every=max(1, int(round(rate / offline.tension_rate))))


def _run_loop(stack, trajectory, schedule, logs, supervision, paced):
    """
    Run the control cycles; fill ``logs``; return a :class:`_LoopOutcome`.

    Row 0 of the sensors is filled from the plant and FK warmed up on it first.
    The trajectory goes to the controller at cycle ``schedule.settle``: loaded
    directly, or, with a :class:`_GoalSupervision`, submitted to the goal
    supervisor, which hands it over (or rejects it), and which then sees the
    controller and the FK pose every ``supervision.every`` cycles. Everything the
    cycle uses is bound to a local name of this function before the loop (no
    attribute lookups per cycle: it runs at 1 kHz simulated).
    """
    controller, robot, tracker = stack.controller, stack.robot, stack.tracker
    dt = stack.dt
    settle, estop_cycle = schedule.settle, schedule.estop_cycle
    fk_every, imu_every = schedule.fk_every, schedule.imu_every
    sensor_log, torques_log = logs.sensor, logs.torques
    reference_log, reference_index = logs.reference_lengths, logs.reference_index
    compute_time, modes, states = logs.compute_time, logs.modes, logs.states
    fk_pose, fk_rms = logs.fk_pose, logs.fk_rms
    imu_index, imu_yaw = logs.imu_index, logs.imu_yaw
    lengths_log, velocities_log = logs.lengths, logs.velocities
    true_pose_log, actuated_log = logs.true_pose, logs.actuated
    last_sample = len(trajectory) - 1
    tracking, torque_mode = ControllerState.TRACKING, DriveMode.TORQUE
    fk_update = tracker.update_into
    robot_step = robot.step
    clock = time.perf_counter
    if supervision is not None:
        submit, supervise, supervise_every = (supervision.submit, supervision.update,
                                              supervision.every)

    def sense(k):
        """Fill sensor row k from the plant's properties (start, after a braked step)."""
        lengths_log[k] = robot.cable_lengths
        velocities_log[k] = robot.cable_velocities
        true_pose_log[k] = robot.true_pose
        actuated_log[k] = robot.actuated_tensions

    # The loop's named state, written by cycle().
    start_cycle = None      # cycle at which the controller started tracking
    executed = 0            # cycles run
    failure = ''            # why the plant stopped

    def cycle(k):
        """Run control cycle k; return False when the plant stopped."""
        nonlocal start_cycle, executed, failure
        t = k * dt
        if k == settle:
            if supervision is None:
                controller.load(trajectory)             # starts at this cycle's update
            else:
                submit(k)                               # the supervisor loads it, or not
        if k == estop_cycle:
            controller.estop()                          # quick stop at this cycle's update
        row = sensor_log[k]
        lengths = row[0:8]
        tick = clock()
        torque = controller.update(t, lengths, row[8:16])
        compute_time[k] = clock() - tick
        state = controller.state
        if start_cycle is None and state is tracking:
            start_cycle = k
        torques_log[k] = torque
        reference_log[k] = controller.reference_lengths
        if start_cycle is not None:
            # The trajectory sample the controller is at (held after the end).
            reference_index[k] = min(last_sample, k - start_cycle)
        mode = controller.drive_mode
        modes[k] = mode
        states[k] = state
        if k % fk_every == 0:
            try:
                fk_rms[k] = fk_update(lengths, fk_pose[k])
            except NoRealSolutionError:
                tracker.reset()
        if k % imu_every == 0:
            imu_index.append(k)
            imu_yaw.append(robot.imu_yaw)
        if supervision is not None and k % supervise_every == 0:
            supervise(k)
        executed = k + 1
        try:
            if mode is torque_mode:
                robot_step(torque, dt, sensor_log[k + 1])
            else:   # HOLD, QUICK_STOP, DISABLED: the brakes hold, as the simulated drives do
                robot.hold_step(dt)
                sense(k + 1)
        except PlantStateError as error:
            failure = 'plant stopped at t = %.3f s: %s' % (t, error)
            return False
        return True

    sense(0)
    tracker.warm_up(lengths_log[0])
    wall0 = clock()
    loop_stats = None
    if paced:
        loop_stats = _run_paced(cycle, schedule.n_cycles, dt)
    else:
        for k in range(schedule.n_cycles):
            if not cycle(k):
                break
    logs.reference_pose[:] = np.asarray(trajectory.q)[reference_index]
    wall = clock() - wall0
    return _LoopOutcome(executed=executed, start_cycle=start_cycle, failure=failure,
                        wall=wall, loop_stats=loop_stats)


class _GoalSupervision:
    """
    The goal's life cycle in the offline run: the planner's supervisor on simulated time.

    The same :class:`~cdpr_planning.goal_supervisor.GoalSupervisor` as the planner
    node, with the planner's default tolerances; its ports are the simulated clock,
    the newest FK pose of the run, the planned trajectory (already checked by
    :func:`plan_goal`), the run's status list and the controller's ``load``.
    :meth:`update` gives it the controller's report and a tick at the publish rate
    (the planner sees the controller status when it changes and ticks at 20 Hz).
    """

    def __init__(self, goal_id, trajectory, controller, logs, dt, every, fk_every):
        """Create the supervisor of goal ``goal_id`` (statuses in :attr:`statuses`)."""
        self.goal_id = str(goal_id)
        self.every = int(every)
        self.statuses = []
        self._trajectory = trajectory
        self._controller = controller
        self._logs = logs
        self._dt = dt
        self._fk_every = int(fk_every)
        self._now_ns = 0
        self._pose = None
        self.supervisor = GoalSupervisor(
            clock=lambda: self._now_ns, current_pose=lambda: self._pose,
            plan=lambda pose, request: trajectory, publish_status=self._publish_status,
            publish_trajectory=lambda trajectory, stamp_ns: controller.load(trajectory),
            goal_tolerance=DEFAULT_GOAL_TOLERANCE, settle_time=DEFAULT_SETTLE_TIME,
            start_timeout=DEFAULT_START_TIMEOUT)

    def _publish_status(self, goal_id, status, reason, message):
        self.statuses.append((self._now_ns * 1e-9, int(status), int(reason), str(message)))

    def _at(self, k):
        self._now_ns = int(round(k * self._dt * 1e9))
        # The newest FK cycle (a plant that stops in the last cycle ends at n_cycles).
        newest = min(k, len(self._logs.fk_rms) - 1)
        newest -= newest % self._fk_every
        if math.isfinite(self._logs.fk_rms[newest]):
            self._pose = self._logs.fk_pose[newest].copy()

    def submit(self, k):
        """Submit the goal at cycle ``k``: ACCEPTED, EXECUTING and the load, or REJECTED."""
        self._at(k)
        self.supervisor.controller_status(controller_status.report_of(self._controller))
        request = GoalRequest(pose=tuple(float(v) for v in self._trajectory.q[-1]),
                              duration=float(self._trajectory.duration))
        try:
            self.supervisor.submit(self.goal_id, request)
        except GoalRejected as error:
            self._publish_status(self.goal_id, Status.REJECTED, error.reason, error.message)

    def update(self, k):
        """Give the supervisor the controller's report of cycle ``k``, then a tick."""
        self._at(k)
        self.supervisor.controller_status(controller_status.report_of(self._controller))
        self.supervisor.tick()

    def finish(self, outcome, last_cycle):
        """End a motion the run did not see end: the plant stopped, or the run is over."""
        if outcome.failure:
            self._at(outcome.executed)
            self.supervisor.abort(Reason.FAULT, outcome.failure)
            return self.statuses
        self.update(last_cycle)
        motion = self.supervisor.motion
        if motion is not None:
            error = motion.position_error(self._pose)
            self.supervisor.abort(Reason.TIMEOUT, (
                'the run ended %.3f s after the planned end of the motion, before the goal '
                'was reached (position error %.4g m, tolerance %g m)'
                % (motion.elapsed(self._now_ns * 1e-9) - motion.trajectory.duration, error,
                   self.supervisor.goal_tolerance)))
        return self.statuses


def run_offline(trajectory, params=None, mismatch='default', feedforward=True,
                sim_config=None, controller_config=None, seed=0, goal_id='', paced=False,
                estop_at=None, nominal_params=None, mismatch_seed=None):
    """
    Run trajectory -> controller -> plant -> FK at the control rate.

    Unpaced by default (as fast as it can: no overruns by construction); with
    ``paced=True`` each cycle waits for its wall-clock deadline on a
    :class:`cdpr_control.realtime_loop.RealtimeLoop` (overruns counted, missed
    deadlines skipped: simulated time then runs behind the wall clock).

    Parameters
    ----------
    trajectory : CableTrajectory
        Planned motion (from :func:`plan_circle` or :func:`plan_goal`), model parameters.
    params : RobotParams, optional
        The controller's model (default: the shipped robot.yaml).
    mismatch : str
        Mismatch preset of simulation.yaml: the plant's parameters.
    feedforward : bool
        False runs the PID alone (drive-train and tension feedforward off).
    sim_config : SimulationConfig, optional
        Default: the shipped simulation.yaml.
    controller_config : ControllerConfig, optional
        Default: the shipped controller.yaml.
    seed : int
        Seed of the IMU noise.
    goal_id : str
        Goal identifier for the goal statuses ('' for the circle: no statuses).
    paced : bool
        Pace the loop at the control rate in wall-clock time.
    estop_at : float, optional
        Time of an emergency stop request [s] (simulated, from the start of the
        run, within it); None: no e-stop. The run goes on to its planned end with
        the controller in QUICK_STOP (the drives hold, see below).
    nominal_params : RobotParams, optional
        The nominal parameters the PLANT is made from with the mismatch preset
        (default: ``params``). ``cdpr sim`` passes the shipped robot.yaml (or
        ``--plant-params``), so that a calibrated ``params`` changes the
        controller's model, not the truth.
    mismatch_seed : int, optional
        Seed of the mismatch (default: ``offline.mismatch_seed`` of the configuration).

    The plant's encoders are homed at the preset's ``homing_pose`` (default:
    the start pose) with the NOMINAL parameters' inverse kinematics (Eq. 9).
    ``info['truth']`` holds the true geometry (:mod:`cdpr_simulation.simulation_truth`).

    Drive modes other than TORQUE (HOLD, QUICK_STOP, DISABLED) engage the
    holding brakes of the plant (:meth:`SimulatedRobot.hold_step`), as the
    simulated drive node and the simulated CiA 402 drives do.

    With a ``goal_id``, the goal runs through the planner's goal supervisor
    (:class:`~cdpr_planning.goal_supervisor.GoalSupervisor`, the planner's default
    tolerances, on simulated time, :class:`_GoalSupervision`): ACCEPTED and
    EXECUTING when the motion is handed to the controller (after the settle
    time), then SUCCEEDED once the controller holds and the FK pose is within
    ``goal_tolerance`` of the goal, or ABORTED: FAULT when the controller stops
    (fault, quick stop) or the plant stops, TIMEOUT when the run ends before the
    goal is reached.

    Returns
    -------
    OfflineRun

    """
    params = load_robot_params() if params is None else params
    sim_config = load_simulation_config() if sim_config is None else sim_config
    stack = _build_stack(trajectory, params, mismatch, feedforward, sim_config,
                         controller_config, seed, nominal_params, mismatch_seed)
    rate, dt = stack.rate, stack.dt
    schedule = _schedule(sim_config.offline, rate, len(trajectory), estop_at)
    logs = _Logs(schedule.n_cycles)
    supervision = None
    if goal_id:
        supervision = _GoalSupervision(goal_id, trajectory, stack.controller, logs, dt,
                                       max(1, int(round(rate / PUBLISH_RATE))),
                                       schedule.fk_every)
    outcome = _run_loop(stack, trajectory, schedule, logs, supervision, paced)
    statuses = [] if supervision is None else supervision.finish(
        outcome, min(outcome.executed, schedule.n_cycles - 1))
    return _collect(trajectory, stack, schedule, logs, outcome, statuses,
                    {'mismatch': mismatch, 'feedforward': feedforward, 'seed': seed,
                     'paced': paced, 'goal_id': goal_id})


def _collect(trajectory, stack, schedule, logs, outcome, statuses, request):
    """
    Cut the logs to the cycles run and describe the run: the :class:`OfflineRun`.

    ``request`` holds the arguments of :func:`run_offline` that name the run
    (mismatch, feedforward, seed, paced, goal_id).
    """
    dt, controller, tracker = stack.dt, stack.controller, stack.tracker
    executed, wall, loop_stats = outcome.executed, outcome.wall, outcome.loop_stats
    trajectory_start = (schedule.settle * dt if outcome.start_cycle is None
                        else outcome.start_cycle * dt)
    sl = slice(0, executed)
    simulated = executed * dt
    fk_index = np.arange(0, executed, schedule.fk_every)
    tension_index = np.arange(0, executed, schedule.tension_every)
    actuated = np.ascontiguousarray(logs.actuated[tension_index])
    fk_pose, fk_rms = logs.fk_pose[fk_index], logs.fk_rms[fk_index]
    info = {
        'trajectory': trajectory.name, 'mismatch': request['mismatch'],
        'feedforward': bool(request['feedforward']),
        'seed': request['seed'], 'mismatch_seed': stack.mismatch_seed,
        'control_rate': stack.rate,
        'cycles': executed, 'simulated_time': simulated, 'loop_wall_time': wall,
        'real_time_factor': simulated / wall if wall > 0 else math.inf,
        'plant_substep': stack.robot.substep,
        'plant_omega_max': stack.robot.highest_natural_frequency,
        'overruns': 0 if loop_stats is None else loop_stats['overruns'],
        'paced': bool(request['paced']), 'loop_stats': loop_stats, 'failure': outcome.failure,
        'controller_state': controller.state.name, 'controller_fault': controller.fault.name,
        'fk_failures': int(np.sum(~np.isfinite(np.asarray(fk_rms, dtype=float)))),
        'fk_closed_form_calls': tracker.closed_form_calls,
        'fk_tracked_calls': tracker.tracked_calls,
        'imu_noise_std': stack.plant_config.imu_noise_std, 'goal_id': request['goal_id'],
    }
    return OfflineRun(
        t=np.arange(schedule.n_cycles)[sl] * dt,
        lengths=np.ascontiguousarray(logs.lengths[sl]),
        velocities=np.ascontiguousarray(logs.velocities[sl]),
        torques=logs.torques[sl], modes=logs.modes[sl], states=logs.states[sl],
        reference_lengths=logs.reference_lengths[sl], reference_pose=logs.reference_pose[sl],
        true_pose=np.ascontiguousarray(logs.true_pose[sl]), compute_time=logs.compute_time[sl],
        fk_index=fk_index, fk_pose=fk_pose, fk_rms=fk_rms,
        imu_index=np.array(logs.imu_index, dtype=int),
        imu_yaw=np.array(logs.imu_yaw, dtype=float), tension_index=tension_index,
        tensions=physical_tensions(actuated), actuated_tensions=actuated, trajectory=trajectory,
        trajectory_start=float(trajectory_start), goal_statuses=statuses, info=info,
        model_params=stack.params, plant_params=stack.plant_params, truth=stack.truth)


def _topic(name):
    """Fully qualified topic name, as rosbag2 records it."""
    return name if name.startswith('/') else '/' + name


def _ns(seconds):
    return int(round(seconds * 1e9))


def write_recording(run, path, check='first'):
    """
    Write an offline run to an MCAP file with the ROS graph's topics and types.

    Topics (fully qualified, as rosbag2 records them), as the ROS graph publishes
    them: every control cycle in ``control_samples`` batches, the joint states and
    the desired pose at :data:`PUBLISH_RATE`, FK pose at
    ``fk_rate``, IMU and end-effector angle at ``imu_rate``, ground-truth
    tensions at ``tension_rate`` (``estimated = false``), diagnostics at 1 Hz,
    the cable trajectory once (``header.stamp`` = the time the controller
    started it, points ``time_from_start`` after it), goal statuses; and, beyond
    the graph's topics, the plant's true pose ``cdpr/sim/true_pose`` at the
    publish rate and the metadata ``cdpr_simulation_truth`` (the true geometry).

    Parameters
    ----------
    run : OfflineRun
        The run to record.
    path : str or pathlib.Path
        Output file.
    check : {'all', 'first', 'none'}
        Message checks of :class:`McapRecorder`.

    Returns
    -------
    dict
        Messages written per topic.

    """
    params = run.model_params
    path = pathlib.Path(path)
    rate = run.info['control_rate']
    with McapRecorder(path, check=check) as recorder:
        for name, type_name in md.TOPIC_TYPES.items():
            if name == names.TOPIC_GOAL_STATUS and not run.goal_statuses:
                continue
            recorder.add_topic(_topic(name), type_name)
        for name, type_name in md.SIMULATION_TOPIC_TYPES.items():
            recorder.add_topic(_topic(name), type_name)
        recorder.add_metadata('cdpr_offline_run', run.info)
        if run.truth is not None:
            recorder.add_metadata(TRUTH_METADATA, truth_metadata(run.truth))
        write = recorder.write
        for status in run.goal_statuses:
            stamp = _ns(status[0])
            write(_topic(names.TOPIC_GOAL_STATUS),
                  md.goal_status_dict(stamp, run.info.get('goal_id', 'goal'), status[1],
                                      status[2], status[3]), stamp)
        start = _ns(run.trajectory_start)
        write(_topic(names.TOPIC_CABLE_TRAJECTORY),
              md.joint_trajectory_dict(start, run.trajectory), start)
        phi_ref = geometry.end_effector_angle(run.reference_pose[:, 3],
                                              run.reference_pose[:, 4], params)    # Eq. (6)
        phi_true = geometry.end_effector_angle(run.true_pose[:, 3], run.true_pose[:, 4],
                                               params if run.plant_params is None
                                               else run.plant_params)
        t_list = run.t.tolist()
        # As the controller process publishes: every cycle in ControlSamples batches of
        # `batch` cycles, the newest measurement on joint_states, the desired pose, all
        # at the publish rate (rate / batch).
        batch = max(1, int(round(rate / PUBLISH_RATE)))
        zero = np.zeros(len(t_list))
        for k in range(0, len(t_list), batch):
            rows = slice(k, min(k + batch, len(t_list)))
            stamp = _ns(t_list[k])
            write(_topic(names.TOPIC_CONTROL_SAMPLES), md.control_samples_dict(
                stamp, k, 1.0 / rate, run.t[rows] - run.t[k], zero[rows], run.lengths[rows],
                run.velocities[rows], run.torques[rows], run.torques[rows],
                run.reference_lengths[rows], run.modes[rows], run.states[rows]), stamp)
            write(_topic(names.TOPIC_DESIRED_POSE),
                  md.pose_stamped_dict(stamp, run.reference_pose[k], phi_ref[k]), stamp)
            write(_topic(md.TOPIC_SIM_TRUE_POSE),
                  md.pose_stamped_dict(stamp, run.true_pose[k], phi_true[k]), stamp)
            last = rows.stop - 1
            stamp = _ns(t_list[last])
            write(_topic(names.TOPIC_JOINT_STATES),
                  md.joint_state_dict(stamp, run.lengths[last], run.velocities[last],
                                      run.torques[last]), stamp)
        fk_phi = geometry.end_effector_angle(run.fk_pose[:, 3], run.fk_pose[:, 4], params)
        for j, k in enumerate(run.fk_index.tolist()):
            if not np.isfinite(run.fk_rms[j]):
                continue                          # FK failed: nothing published
            stamp = _ns(t_list[k])
            write(_topic(names.TOPIC_POSE),
                  md.pose_stamped_dict(stamp, run.fk_pose[j], fk_phi[j], run.fk_rms[j]), stamp)
        stats = md.RunningAngleError()
        noise = float(run.info.get('imu_noise_std', 0.0))
        quaternions = quaternion_from_yaw(run.imu_yaw).tolist()
        pose_rates = np.gradient(run.true_pose, axis=0) * rate if len(run.t) > 1 else \
            np.zeros_like(run.true_pose)
        eta = float(run.plant_params.eta) if run.plant_params is not None else params.eta
        for j, k in enumerate(run.imu_index.tolist()):
            stamp = _ns(t_list[k])
            yaw_rate = pose_rates[k, 3] + (eta - 0.5) * pose_rates[k, 4]     # d/dt Eq. (6)
            write(_topic(names.TOPIC_IMU),
                  md.imu_dict(stamp, quaternions[j], yaw_rate, noise ** 2), stamp)
            measured = float(run.imu_yaw[j])
            desired = float(geometry.wrap_angle(phi_ref[k]))
            error = float(geometry.wrap_angle(measured - desired))
            stats.add(error)
            write(_topic(names.TOPIC_EE_ANGLE),
                  md.end_effector_angle_dict(stamp, measured, desired, error, stats), stamp)
        actuated, physical = run.actuated_tensions.tolist(), run.tensions.tolist()
        for j, k in enumerate(run.tension_index.tolist()):
            stamp = _ns(t_list[k])
            write(_topic(names.TOPIC_CABLE_TENSIONS),
                  md.cable_tensions_dict(stamp, actuated[j], physical[j], False), stamp)
        per_second = int(round(rate))
        for k in range(0, len(t_list), per_second):
            stamp = _ns(t_list[k])
            done = run.compute_time[:k + 1]
            values = {'cycles': k + 1, 'overruns': int(run.info['overruns']),
                      'paced': 'true' if run.info['paced'] else 'false',
                      'compute_time_mean_us': float(np.mean(done) * 1e6),
                      'compute_time_max_us': float(np.max(done) * 1e6),
                      'controller_state': ControllerState(int(run.states[k])).name,
                      'real_time_factor': float(run.info['real_time_factor'])}
            write(_topic(names.TOPIC_DIAGNOSTICS), md.diagnostic_array_dict(
                stamp, [(0, 'cdpr offline stack: controller loop',
                         'paced' if run.info['paced'] else 'unpaced, simulated time',
                         'simulated_robot', values)]), stamp)
        return recorder.counts
