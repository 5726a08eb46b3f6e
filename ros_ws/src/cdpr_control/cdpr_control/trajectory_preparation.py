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
Received cable trajectories made ready for the loop, in a process of their own.

What the controller needs of a trajectory beyond its waypoints is tens of
milliseconds of numerics: the control-rate samples (quintic Hermite,
:mod:`cdpr_planning.waypoints`), the pose along the motion by forward
kinematics of every ``decimation``-th sample (for the holding torques of a stop
or a fault), and the controller's per-sample tables
(:meth:`cdpr_control.controller.JointSpaceController.prepare`: Eq. 60
feedforward, holding torques by the tension distribution).

Not in the controller process: CPython hands its interpreter lock (GIL) to a
waiting thread only when the holder has kept it for a whole switch interval;
a thread that releases it often (every numpy or compiled call does) therefore
starves a waiting thread. Measured on the development machine, 500 forward
kinematics in the executor thread held off the 1 kHz loop thread for up to 43 ms
(50 missed cycles); a pure-Python loop of the same length, a few ms.
:class:`TrajectoryPreparer` therefore runs :func:`prepare_motion` in one worker
process (``concurrent.futures.ProcessPoolExecutor``, spawned, started and warmed
with the node), and the executor thread only waits for it (a wait releases the
GIL for good). With ``separate_process=False`` (the ROS-less tests, the offline
tools) the same function runs in the calling thread: the results are the same.
"""

import concurrent.futures
import multiprocessing
import signal

from cdpr_control import control_conversions as conv
from cdpr_control.controller import JointSpaceController
from cdpr_control.trajectory_admission import check_limits, check_workspace
from cdpr_kinematics import forward_kinematics as fk
import numpy as np


class TrajectoryPreparationError(ValueError):
    """The worker process could not prepare the trajectory (it died or timed out)."""


def prepare_motion(controller, points, rate, decimation):
    """
    Return the PreparedMotion of received waypoints.

    Parameters
    ----------
    controller : JointSpaceController
        A controller with the model and configuration of the loop's (only its
        :meth:`~JointSpaceController.prepare` is used: no state).
    points : cdpr_control.control_conversions.TrajectoryWaypoints
        The JointTrajectory's points, in the stack's joint order.
    rate : float
        Control rate [Hz].
    decimation : int
        Forward kinematics every ``decimation``-th sample.

    Raises
    ------
    MessageConversionError
        A wrong time base or decimation.
    TrajectoryAdmissionError
        The motion leaves the cable limits, the tension guard's band or the
        dynamic feasible workspace (:mod:`cdpr_control.trajectory_admission`).
    ValueError
        No forward kinematics solution along the motion, or the controller refuses
        the trajectory (rate).

    """
    received = conv.received_from_waypoints(points, rate)
    params = controller.params
    tolerance = controller.config.tension_tolerance
    check_limits(received, params, tolerance)

    def pose_of_lengths(lengths):
        return np.asarray(fk.forward_kinematics(lengths, params, refine=False).pose)

    trajectory = conv.cable_trajectory_from_received(received, pose_of_lengths, decimation)
    check_workspace(trajectory, params, tolerance,
                    conv.key_samples(len(trajectory.t), decimation))
    return controller.prepare(trajectory)


#: The worker process's controller (one per process; set by :func:`_start_worker`).
_WORKER = {}


def _start_worker(params, config):
    # Ctrl-C reaches the whole process group: the parent stops the worker itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER['controller'] = JointSpaceController(params, config)    # loads the kernels


def _worker_prepare(points, rate, decimation):
    return prepare_motion(_WORKER['controller'], points, rate, decimation)


def _worker_ready():
    fk.forward_kinematics(np.full(8, 0.9), _WORKER['controller'].params, refine=False)
    return True


class TrajectoryPreparer:
    """
    :func:`prepare_motion` in a worker process, or in the calling thread.

    Parameters
    ----------
    params : RobotParams
        The controller's model.
    config : ControllerConfig
        The controller's configuration.
    decimation : int
        Forward kinematics every ``decimation``-th sample.
    separate_process : bool
        Run in a spawned worker process (the controller process with a loop thread).
    start_timeout : float
        Longest wait for the worker to start and load its kernels [s].

    """

    def __init__(self, params, config, decimation=10, separate_process=True,
                 start_timeout=180.0):
        """Start (and wait for) the worker, or build the local controller."""
        self.params = params
        self.config = config
        self.decimation = int(decimation)
        self._pool = None
        self._local = None
        if separate_process:
            self._start(start_timeout)
        else:
            self._local = JointSpaceController(params, config)

    def _start(self, timeout):
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=1, mp_context=multiprocessing.get_context('spawn'),
            initializer=_start_worker, initargs=(self.params, self.config))
        try:
            self._pool.submit(_worker_ready).result(timeout=timeout)
        except (concurrent.futures.TimeoutError, concurrent.futures.process.BrokenProcessPool,
                OSError) as error:
            self.close()
            raise TrajectoryPreparationError('the trajectory worker did not start: %r'
                                             % (error,)) from None

    def prepare(self, points, rate, timeout=10.0):
        """
        Return the PreparedMotion of waypoints (errors as :func:`prepare_motion`).

        Raises
        ------
        TrajectoryPreparationError
            The worker died (it is restarted for the next trajectory) or took longer
            than ``timeout`` [s].

        """
        if self._local is not None:
            return prepare_motion(self._local, points, rate, self.decimation)
        if self._pool is None:
            self._start(timeout=180.0)
        future = self._pool.submit(_worker_prepare, points, rate, self.decimation)
        try:
            return future.result(timeout=timeout)
        except concurrent.futures.TimeoutError:
            future.cancel()
            raise TrajectoryPreparationError('the trajectory worker took longer than %g s'
                                             % timeout) from None
        except concurrent.futures.process.BrokenProcessPool as error:
            self.close()       # started again for the next trajectory
            raise TrajectoryPreparationError('the trajectory worker died: %s'
                                             % error) from None

    def close(self):
        """Stop the worker process (if any)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
