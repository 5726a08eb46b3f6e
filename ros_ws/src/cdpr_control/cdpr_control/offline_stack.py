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

- planning (:mod:`cdpr_kinematics.planning`): the paper's circle (Eq. 65), or a
  point-to-point move to a goal checked before any motion
  (:func:`~cdpr_kinematics.planning.goal_check.plan_checked_move`; a rejected
  goal raises :class:`~cdpr_kinematics.planning.goal_check.GoalRejected` and
  nothing moves);
- controller (:class:`cdpr_control.controller.JointSpaceController`) at the
  control rate, with the MODEL parameters;
- plant (:class:`cdpr_control.simulated_robot.SimulatedRobot`) with the PLANT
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

from cdpr_control import _message_dicts as md
from cdpr_control.controller import ControllerState, DriveMode, JointSpaceController
from cdpr_control.controller_config import load_controller_config
from cdpr_control.mcap_recording import McapRecorder
from cdpr_control.sim_imu import quaternion_from_yaw, wrap_angle
from cdpr_control.simulated_robot import physical_tensions, PlantStateError, SimulatedRobot
from cdpr_control.simulation_config import apply_mismatch, load_simulation_config
from cdpr_control.simulation_truth import simulation_truth, TRUTH_METADATA, truth_metadata
from cdpr_kinematics import geometry, inverse_kinematics, names
from cdpr_kinematics.fk_tracking import FkTracker
from cdpr_kinematics.forward_kinematics import NoRealSolutionError
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.planning.cable_trajectory import sample_cable_trajectory
from cdpr_kinematics.planning.circle import circle_trajectory
from cdpr_kinematics.planning.goal_check import check_cable_trajectory
from cdpr_kinematics.planning.goal_check import GoalRequest, plan_checked_move
import numpy as np

__all__ = ['OfflineRun', 'OfflineStackError', 'plan_circle', 'plan_goal', 'run_offline',
           'write_recording', 'HOME_POSE', 'GOAL_STATUS']

#: Start pose of goal runs: centre of the circle of Eq. (65), psi = 0, theta = 90 deg.
HOME_POSE = (0.0, 0.0, 0.1, 0.0, 0.5 * math.pi)

#: Rate of the sample batches, joint states and desired pose in a recording [Hz]
#: (the controller's and planner's publish rates of nodes.yaml).
PUBLISH_RATE = 100.0

#: cdpr_msgs/GoalStatus STATUS_* values used here.
GOAL_STATUS = {'ACCEPTED': 0, 'REJECTED': 1, 'EXECUTING': 2, 'SUCCEEDED': 3, 'ABORTED': 4}
_REASON_FAULT = 7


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
    info : dict
        Run description (preset, feedforward, seeds, wall times).
    model_params, plant_params : RobotParams
        The controller's model and the plant's parameters.
    truth : dict
        The plant's true geometry, :func:`cdpr_control.simulation_truth.simulation_truth`.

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
    ``info['truth']`` holds the true geometry (:mod:`cdpr_control.simulation_truth`).

    Drive modes other than TORQUE (HOLD, QUICK_STOP, DISABLED) engage the
    holding brakes of the plant (:meth:`SimulatedRobot.hold_step`), as the
    simulated drive node and the simulated CiA 402 drives do.

    Returns
    -------
    OfflineRun

    """
    params = load_robot_params() if params is None else params
    sim_config = load_simulation_config() if sim_config is None else sim_config
    offline = sim_config.offline
    preset = sim_config.preset(mismatch)
    nominal = params if nominal_params is None else nominal_params
    mismatch_seed = offline.mismatch_seed if mismatch_seed is None else int(mismatch_seed)
    plant_params, plant_config = apply_mismatch(nominal, sim_config.plant, preset,
                                                seed=mismatch_seed)
    config = load_controller_config() if controller_config is None else controller_config
    if not feedforward:
        config = config.replace(drive_feedforward=False, tension_feedforward=False)
    rate = config.rate
    if abs(trajectory.rate - rate) > 1e-9 * rate:
        raise OfflineStackError('trajectory rate %g Hz differs from the control rate %g Hz'
                                % (trajectory.rate, rate))
    dt = 1.0 / rate
    start_pose = np.array(trajectory.q[0])
    homing_pose = start_pose if preset.homing_pose is None else np.array(preset.homing_pose)
    home = inverse_kinematics.cable_lengths(homing_pose, nominal)       # Eq. (9), nominal
    robot = SimulatedRobot(plant_params, plant_config, initial_pose=start_pose, seed=seed,
                           home_lengths=home, homing_pose=preset.homing_pose)
    truth = simulation_truth(robot, nominal, mismatch, mismatch_seed)
    controller = JointSpaceController(params, config)
    controller.engage(start_pose, robot.cable_lengths)
    tracker = FkTracker(params)

    settle = int(round(offline.settle_time * rate))
    hold = int(round(offline.final_hold_time * rate))
    n_cycles = settle + len(trajectory) + hold
    estop_cycle = None
    if estop_at is not None:
        estop_at = float(estop_at)
        if not (math.isfinite(estop_at) and 0.0 <= estop_at < n_cycles * dt):
            raise OfflineStackError('estop_at must be in [0, %g) s (the run), got %r'
                                    % (n_cycles * dt, estop_at))
        estop_cycle = min(n_cycles - 1, int(round(estop_at * rate)))
    fk_every = max(1, int(round(rate / offline.fk_rate)))
    imu_every = max(1, int(round(rate / offline.imu_rate)))
    tension_every = max(1, int(round(rate / offline.tension_rate)))

    # The plant's sensors of cycle k are written into row k by the step of cycle k - 1
    # (SimulatedRobot.step(..., sensors=row), columns plant_kernel.SENSOR_COLUMNS): no
    # copies in the loop.
    sensor_log = np.full((n_cycles + 1, 29), np.nan)
    lengths_log, velocities_log = sensor_log[:, 0:8], sensor_log[:, 8:16]
    true_pose, actuated_log = sensor_log[:, 16:21], sensor_log[:, 21:29]
    buffers = {name: np.full((n_cycles + 1, 8), np.nan) for name in
               ('torques', 'reference_lengths')}
    buffers.update(lengths=lengths_log, velocities=velocities_log)
    reference_pose = np.full((n_cycles, 5), np.nan)
    t_axis = np.arange(n_cycles) * dt
    compute_time = np.zeros(n_cycles)
    modes = np.zeros(n_cycles, dtype=int)
    states = np.zeros(n_cycles, dtype=int)
    fk_pose = np.full((n_cycles, 5), np.nan)
    fk_rms = np.full(n_cycles, np.nan)
    imu_index, imu_yaw = [], []
    statuses = []
    if goal_id:
        statuses.append((0.0, GOAL_STATUS['ACCEPTED'], 0, 'planned %.3f s' % trajectory.duration))
    last_sample = len(trajectory) - 1
    torques_log, reference_log = buffers['torques'], buffers['reference_lengths']

    def sense(k):
        """Fill sensor row k from the plant's properties (start, after a braked step)."""
        lengths_log[k] = robot.cable_lengths
        velocities_log[k] = robot.cable_velocities
        true_pose[k] = robot.true_pose
        actuated_log[k] = robot.actuated_tensions

    sense(0)
    tracker.warm_up(lengths_log[0])
    wall0 = time.perf_counter()
    clock = time.perf_counter
    reference_index = np.zeros(n_cycles, dtype=int)
    tracking, torque_mode = ControllerState.TRACKING, DriveMode.TORQUE
    state_box = {'start_cycle': None, 'failure': '', 'executed': 0}
    fk_update = tracker.update_into
    robot_step = robot.step

    def cycle(k):
        """Run control cycle k; return False when the plant stopped."""
        t = k * dt
        if k == settle:
            controller.load(trajectory)                 # starts at this cycle's update
        if k == estop_cycle:
            controller.estop()                          # quick stop at this cycle's update
        row = sensor_log[k]
        lengths = row[0:8]
        tick = clock()
        torque = controller.update(t, lengths, row[8:16])
        compute_time[k] = clock() - tick
        state = controller.state
        start_cycle = state_box['start_cycle']
        if start_cycle is None and state is tracking:
            start_cycle = state_box['start_cycle'] = k
            if goal_id:
                statuses.append((t, GOAL_STATUS['EXECUTING'], 0, ''))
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
        state_box['executed'] = k + 1
        try:
            if mode is torque_mode:
                robot_step(torque, dt, sensor_log[k + 1])
            else:   # HOLD, QUICK_STOP, DISABLED: the brakes hold, as the simulated drives do
                robot.hold_step(dt)
                sense(k + 1)
        except PlantStateError as error:
            state_box['failure'] = 'plant stopped at t = %.3f s: %s' % (t, error)
            return False
        return True

    loop_stats = None
    if paced:
        loop_stats = _run_paced(cycle, n_cycles, dt)
    else:
        for k in range(n_cycles):
            if not cycle(k):
                break
    start_cycle, failure = state_box['start_cycle'], state_box['failure']
    executed = state_box['executed']
    reference_pose[:] = np.asarray(trajectory.q)[reference_index]
    trajectory_start = None if start_cycle is None else start_cycle * dt
    wall = time.perf_counter() - wall0
    if trajectory_start is None:
        trajectory_start = settle * dt
    if goal_id:
        if failure or controller.state in (ControllerState.FAULT, ControllerState.QUICK_STOP):
            message = failure or 'controller %s (%s)' % (controller.state.name,
                                                         controller.fault.name)
            statuses.append((executed * dt, GOAL_STATUS['ABORTED'], _REASON_FAULT, message))
        else:
            statuses.append(((settle + len(trajectory)) * dt, GOAL_STATUS['SUCCEEDED'], 0, ''))
    sl = slice(0, executed)
    simulated = executed * dt
    fk_index = np.arange(0, executed, fk_every)
    tension_index = np.arange(0, executed, tension_every)
    actuated = np.ascontiguousarray(actuated_log[tension_index])
    fk_pose, fk_rms = fk_pose[fk_index], fk_rms[fk_index]
    info = {
        'trajectory': trajectory.name, 'mismatch': mismatch, 'feedforward': bool(feedforward),
        'seed': seed, 'mismatch_seed': mismatch_seed, 'control_rate': rate,
        'cycles': executed, 'simulated_time': simulated, 'loop_wall_time': wall,
        'real_time_factor': simulated / wall if wall > 0 else math.inf,
        'plant_substep': robot.substep, 'plant_omega_max': robot.highest_natural_frequency,
        'overruns': 0 if loop_stats is None else loop_stats['overruns'],
        'paced': bool(paced), 'loop_stats': loop_stats, 'failure': failure,
        'controller_state': controller.state.name, 'controller_fault': controller.fault.name,
        'fk_failures': int(np.sum(~np.isfinite(np.asarray(fk_rms, dtype=float)))),
        'fk_closed_form_calls': tracker.closed_form_calls,
        'fk_tracked_calls': tracker.tracked_calls,
        'imu_noise_std': plant_config.imu_noise_std, 'goal_id': goal_id,
    }
    return OfflineRun(
        t=t_axis[sl], lengths=np.ascontiguousarray(lengths_log[sl]),
        velocities=np.ascontiguousarray(velocities_log[sl]),
        torques=buffers['torques'][sl], modes=modes[sl], states=states[sl],
        reference_lengths=buffers['reference_lengths'][sl], reference_pose=reference_pose[sl],
        true_pose=np.ascontiguousarray(true_pose[sl]), compute_time=compute_time[sl],
        fk_index=fk_index, fk_pose=fk_pose, fk_rms=fk_rms,
        imu_index=np.array(imu_index, dtype=int),
        imu_yaw=np.array(imu_yaw, dtype=float), tension_index=tension_index,
        tensions=physical_tensions(actuated), actuated_tensions=actuated, trajectory=trajectory,
        trajectory_start=float(trajectory_start), goal_statuses=statuses, info=info,
        model_params=params, plant_params=plant_params, truth=truth)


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
            desired = float(wrap_angle(phi_ref[k]))
            error = float(wrap_angle(measured - desired))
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
