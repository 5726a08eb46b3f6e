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
Controller node: the 1 kHz joint-space loop closed inside this process, with the drives.

    ros2 run cdpr_control controller_node --ros-args -p hardware:=sim \
        --params-file robot.yaml --params-file controller.yaml --params-file nodes.yaml

As ros2_control's controller manager: one process, one real-time thread that
does, every cycle, read hardware -> controller update -> write hardware
(:class:`cdpr_control.control_loop.ControlLoop` on a
:class:`cdpr_control.realtime_loop.RealtimeLoop`: absolute deadlines,
SCHED_FIFO and mlockall when allowed, overruns counted and skipped). No DDS
hop and no executor callback is inside the cycle.

- ``hardware`` names the backend (:mod:`cdpr_control.hardware_plugins`):
  ``sim``, the simulated robot (node ``/sim_drive``), or ``can``, the CiA 402
  drives on SocketCAN (lifecycle node ``/drive_bridge``). This node creates the
  backend's node in the same process; ``main`` spins both.
- ``loop: thread`` (default) runs the cycle on the RealtimeLoop thread;
  ``loop: timer`` from an executor timer (deterministic, the ROS-less tests only).
  The constructor starts no thread: the loop thread starts at the executor's
  first turn (a one-shot timer), once the process spins the node, so that a
  node that is only constructed (a failed start, a test, a tool) runs no cycle.
- Torque only through active hardware: the controller engages (IDLE -> HOLDING)
  at the first *valid* measurement, and the ``can`` hardware gives one only
  while ``/drive_bridge`` is active, homed and enabled; until then it writes
  the parked command (no torque) whatever the controller asks. The bridge's
  transitions come from the launch (``autostart:=``) or the user
  (``ros2 lifecycle set /drive_bridge ...``), never from this node.
- Around the loop, on the loop thread's slack (:mod:`cdpr_hardware_interface.loop_publisher`:
  one message after a cycle when enough time is left, the most urgent first;
  an executor timer with ``loop: timer``), at ``publish_rate``: every cycle
  since the last batch as one ``cdpr/control_samples`` (ControlSamples, so that
  a recording holds every 1 kHz sample), the newest measurement on
  ``cdpr/joint_states`` (JointState: m, m/s, N m) at ``joint_state_rate``
  (50 Hz: forward kinematics, TF and RViz need no more), the hardware node's own
  topics (``publish_jobs``), the engagement of the controller at the first
  measurement that forward kinematics explains (IDLE -> HOLDING), and the
  controller's state as soon as it changed: ``cdpr/controller_status``
  (``cdpr_msgs/ControllerStatus``, latched; the planner's input,
  :mod:`cdpr_common.controller_status`) and ``/diagnostics`` (the same as
  text, with the loop statistics, for people and tools). Not a thread of its own: in
  CPython it would take the GIL from the loop in the middle of cycles. If the
  loop thread dies, it brings the drives to their safe state on its way out
  (``HardwareInterface.loop_stopped``).
- The executor thread serves the trajectory, the services and the loop
  statistics every ``diagnostics_period``; with ``realtime`` it runs SCHED_FIFO
  below the loop, so that the OS never preempts it while it holds the GIL.
- In: ``cdpr/cable_trajectory`` (JointTrajectory waypoints, latched; refused
  when stale, not starting at the measured lengths, or not admissible: outside the
  cable or tension limits or the dynamic feasible workspace, or lengths that fit no
  pose, :mod:`cdpr_control.trajectory_admission`; the refusal goes to
  ``cdpr/controller_status`` and /diagnostics at once). The executor thread
  extracts the points; a worker process makes them ready for the loop
  (:mod:`cdpr_control.trajectory_preparation`: 1 kHz samples, poses, tables),
  since numerics in a thread of this process would hold the GIL off the loop.
- Services (std_srvs/Trigger): ``cdpr/stop`` (ramp to holding, latched),
  ``cdpr/resume``, ``cdpr/estop`` (quick stop now), ``cdpr/reset`` (leave FAULT
  or QUICK_STOP and hold at the measured lengths).

Threads share: the controller's request queue (requests are applied between
cycles), the lock-free sample ring, and counters. Nothing the executor does
waits for the loop, and the loop never waits for the executor.
"""

import os
import sys
import threading
import time

from cdpr_common import controller_status, diagnostics_conversions, names, ros_graph
from cdpr_common.controller_status import TrajectoryRefusal
from cdpr_common.kinematics_conversions import (duration_seconds, joint_state_msg,
                                                MessageConversionError)
from cdpr_common.node_runner import run_node
from cdpr_common.ros_parameters import (declare_options, declare_parameter_dict,
                                        declare_robot_parameters, NodeParameterError, OptionSpec)
from cdpr_control import control_conversions as conv, controller_config
from cdpr_control.control_loop import ControlLoop
from cdpr_control.controller import (ControllerEvent, ControllerInputError, ControllerState,
                                     ControllerStateError, JointSpaceController)
from cdpr_control.hardware_plugins import hardware_node_class, HardwarePluginError
from cdpr_control.realtime_loop import RealtimeLoop
from cdpr_control.trajectory_preparation import TrajectoryPreparationError, TrajectoryPreparer
from cdpr_hardware_interface.loop_publisher import Job, LoopPublisher
from cdpr_kinematics import forward_kinematics as fk
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_msgs.msg import ControllerStatus, ControlSamples
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

#: Options of the controller node (gains and limits: controller.* from controller.yaml).
CONTROLLER_OPTIONS = (
    OptionSpec('hardware', 'sim', 'hardware backend of the loop (entry points of group '
               'cdpr_control.hardware: sim = simulated robot, can = CiA 402 drives on CAN)'),
    OptionSpec('loop', 'thread', 'what runs the control cycle', choices=('thread', 'timer')),
    OptionSpec('realtime', True, 'try SCHED_FIFO + mlockall for the loop thread'),
    OptionSpec('priority', 80, 'SCHED_FIFO priority of the loop thread', 1, 99),
    OptionSpec('publish_rate', 100.0, 'rate of the sample batches [Hz] (every cycle, in '
               'batches)', 1.0, 1000.0),
    OptionSpec('joint_state_rate', 50.0, 'rate of the newest measurement on joint_states '
               '[Hz]', 1.0, 1000.0),
    OptionSpec('publish_slack', 7.5e-4, 'time left in a cycle needed to publish one message '
               'on the loop thread [s]', 0.0, 0.01),
    OptionSpec('diagnostics_period', 1.0, 'period of the loop statistics on /diagnostics [s]',
               0.1, 60.0),
    OptionSpec('stats_window', 10.0, 'loop statistics over the last ... [s]', 1.0, 600.0),
    OptionSpec('trajectory_max_age', 2.0, 'a trajectory older than this is ignored [s]',
               0.05, 60.0),
    OptionSpec('fk_decimation', 10, 'FK every n-th trajectory sample for the holding pose',
               1, 1000),
)

#: DiagnosticStatus levels (byte values).
OK, WARN, ERROR = 0, 1, 2


class ControllerNode(Node):
    """The controller, its hardware's node and the loop thread of one process."""

    def __init__(self, **kwargs):
        """Declare parameters, create the hardware node, the controller, handles, the loop."""
        super().__init__('controller', **kwargs)
        self.loop = None
        self._start_timer = None
        self.hardware_node = None
        self.params = declare_robot_parameters(self)
        self.config = self._declare_controller_config()
        self.options = declare_options(self, CONTROLLER_OPTIONS)
        try:
            hardware_class = hardware_node_class(self.options['hardware'])
        except HardwarePluginError as error:
            raise NodeParameterError('parameter hardware: %s' % error) from None
        self.hardware_node = hardware_class()
        try:
            self._create()
        except BaseException:
            self.destroy_node()    # the hardware node's handles (and buses) too
            raise
        self.get_logger().info('controller at %g Hz on hardware %r (%s), loop: %s'
                               % (self.config.rate, self.options['hardware'],
                                  self.hardware_node.get_name(), self.options['loop']))

    def _create(self):
        """Create the controller, the loop core, the ROS handles and the loop (not started)."""
        # Before the loop starts: no kernel is compiled or loaded inside it.
        self.get_logger().info('model kernels ready in %.2f s' % warm_up_kernels(self.params))
        self.controller = JointSpaceController(self.params, self.config)
        # Received trajectories are prepared in a worker process beside the loop
        # (cdpr_control.trajectory_preparation), inline with loop: timer.
        self.preparer = TrajectoryPreparer(self.params, self.config,
                                           self.options['fk_decimation'],
                                           separate_process=self.options['loop'] == 'thread')
        rate = self.config.rate
        batch = max(1, int(round(rate / self.options['publish_rate'])))
        # Two seconds of cycles, at least 20 batches: room for a slow executor.
        self.control = ControlLoop(self.controller, self.hardware_node.hardware,
                                   capacity=max(int(2 * rate), 20 * batch))
        self._published_state = None   # state snapshot of the last diagnostics
        self._refusal = None           # last trajectory refusal (kind, text, stamp [ns])
        # The status is published from the loop thread (state changes) and the executor
        # (refusals, the periodic report): snapshot and publication one at a time, so
        # that the latched message is never an older state than one sent before it.
        # The loop thread only tries (it never waits; it retries at its next slack).
        self._status_lock = threading.Lock()
        # IDLE -> HOLDING is made by the loop's engage job and by the reset service
        # (executor thread): one at a time, or both pass the IDLE check.
        self._engage_lock = threading.Lock()
        self._dropped = 0              # samples the publisher lost (ring overrun)
        self._samples_msg = self._joint_msg = None    # reused messages
        qos = ros_graph.qos_profile
        self.samples_pub = self.create_publisher(ControlSamples, names.TOPIC_CONTROL_SAMPLES,
                                                 qos('samples'))
        self.joint_pub = self.create_publisher(JointState, names.TOPIC_JOINT_STATES,
                                               qos('stream'))
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, names.TOPIC_DIAGNOSTICS,
                                                     10)
        self.status_pub = self.create_publisher(ControllerStatus, names.TOPIC_CONTROLLER_STATUS,
                                                qos('status'))
        self.create_subscription(JointTrajectory, names.TOPIC_CABLE_TRAJECTORY,
                                 self.trajectory_callback, qos('trajectory'))
        self.create_service(Trigger, ros_graph.SERVICE_STOP, self.stop_callback)
        self.create_service(Trigger, ros_graph.SERVICE_RESUME, self.resume_callback)
        self.create_service(Trigger, ros_graph.SERVICE_ESTOP, self.estop_callback)
        self.create_service(Trigger, ros_graph.SERVICE_RESET, self.reset_callback)
        self.create_timer(self.options['diagnostics_period'], self.diagnostics_callback)
        self.publisher = self._loop_publisher(1.0 / self.options['publish_rate'])
        if self.options['loop'] == 'thread':
            self._loop_clock = time.monotonic
            # The publishing runs in the loop thread's slack (see
            # cdpr_hardware_interface.loop_publisher): a thread of its own would contend
            # for the GIL in the middle of cycles.
            self.loop = RealtimeLoop(
                self.loop_callback, period=self.config.period,
                realtime=self.options['realtime'], priority=self.options['priority'],
                stats_window=int(self.options['stats_window'] * rate),
                warn=self.get_logger().warning, name='cdpr_control_loop',
                background=self.publisher, on_error=self._loop_error)
            # Started by the executor, not here (module docstring).
            self._start_timer = self.create_timer(0.0, self._start_loop)
        else:
            self._loop_clock = self._now
            self.create_timer(self.config.period, self.timer_callback)
            self.create_timer(1.0 / self.options['publish_rate'], self.publish_callback)

    def _start_loop(self):
        """One-shot timer, the executor's first turn: start the loop thread, raise this one."""
        timer, self._start_timer = self._start_timer, None
        if timer is None:
            return
        self.destroy_timer(timer)
        if self.loop is None:           # destroyed meanwhile
            return
        self.loop.start()
        self.get_logger().info('control loop started (%g Hz)' % self.config.rate)
        self._raise_executor_priority()

    def _loop_publisher(self, period):
        """Return the scheduler of everything published around the loop, most urgent first."""
        jobs = [Job('state', self._state_job),
                Job('engage', self._engage_job, period),
                Job('samples', self._samples_job, period),
                Job('joint_states', self._joint_state_job,
                    1.0 / self.options['joint_state_rate'])]
        make_jobs = getattr(self.hardware_node, 'publish_jobs', None)
        if make_jobs is not None:
            jobs += list(make_jobs())
        return LoopPublisher(jobs, min_slack=self.options['publish_slack'])

    def _raise_executor_priority(self):
        """
        Run this (the executor's) thread SCHED_FIFO, below the loop.

        The loop waits for the GIL whenever another thread of the process holds it.
        A thread of normal priority that the OS preempts while it holds the GIL
        (for another process) stalls the loop for a scheduler time slice:
        milliseconds. At SCHED_FIFO it is never preempted by normal processes, and
        it only runs when it has work (callbacks). Threads it starts later inherit
        the policy.
        """
        if not self.options['realtime']:
            return
        priority = max(1, self.options['priority'] - 20)
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        except (AttributeError, OSError) as error:
            self.get_logger().warning('executor thread stays at normal priority (%s): the '
                                      'loop may wait for the GIL' % error)

    @property
    def composed_nodes(self):
        """Nodes of this process besides this one (spun by the same executor)."""
        return (self.hardware_node,)

    def _declare_controller_config(self):
        specs = {spec.name: spec for spec in controller_config.SCHEMA}

        def describe(name):
            spec = specs[name]
            text = '%s, allowed %s' % (spec.description, spec.range_text())
            if spec.kind in ('double', 'integer'):
                return text, spec.low, spec.high
            return text, None, None

        values = declare_parameter_dict(
            self, controller_config.default_controller_parameter_dict(), describe)
        try:
            return controller_config.config_from_parameter_dict(values, allow_missing=False)
        except controller_config.ControllerConfigError as error:
            raise NodeParameterError('controller parameters: %s' % error) from None

    # ---------------------------------------------------------------- loop
    def timer_callback(self):
        """Run one control cycle from an executor timer (``loop: timer``)."""
        self.control.cycle(self._now())

    def loop_callback(self, t, deadline):
        """
        Run one control cycle on the RealtimeLoop thread (``loop: thread``).

        The cycle runs at its deadline's time, on the grid of periods (a sampled-data
        controller: the reference of cycle k is the one of t_k = t_0 + k T, whatever
        the wake-up's jitter; a skipped deadline is a gap of the grid). The wake-up's
        lateness goes to the samples.
        """
        self.control.cycle(deadline, t - deadline)

    def publish_callback(self):
        """Run every due publishing job from an executor timer (``loop: timer``)."""
        self.publisher.run_all(self._now())

    def _loop_error(self, error):
        """Loop thread, on its way out: the drives get no more commands, safe state now."""
        self.control.stop()

    # ------------------------------------------------------------ executor
    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _newest_measurement(self):
        """Return (lengths (8,), velocities (8,), efforts (8,)) of the newest valid cycle."""
        samples = self.control.samples
        row = samples.latest()
        if row is None:
            return None
        lengths = samples.position[row].copy()
        if not np.all(np.isfinite(lengths)):
            return None
        return lengths, samples.velocity[row].copy(), samples.effort[row].copy()

    # -------------------------------------------------------- publishing jobs
    def _state_job(self):
        """Publish the controller's status and diagnostics as soon as its state changed."""
        previous = self._published_state
        if self._state_snapshot() == previous:
            return False
        if not self._publish_diagnostics(full=False, blocking=False):
            return False          # the executor is publishing: again at the next slack
        if self._published_state[0] is ControllerState.FAULT and (
                previous is None or previous[0] is not ControllerState.FAULT):
            faults = [e for e in self.controller.events if e.event is ControllerEvent.FAULT]
            self.get_logger().error('FAULT %s: %s' % (
                self.controller.fault.name, faults[-1].message if faults else ''))
        return True

    def _engage_job(self):
        """Engage the controller (IDLE -> HOLDING) at a measurement FK explains."""
        if self.controller.state is not ControllerState.IDLE:
            return False
        measurement = self._newest_measurement()
        # Never wait in the loop thread: if the reset service is engaging, it does it.
        return measurement is not None and self._engage(measurement[0], blocking=False)

    def _samples_job(self):
        """Publish every cycle since the last batch as one ControlSamples."""
        batch = self.control.samples.take()
        if batch is None:
            return False
        self._dropped += batch.dropped
        # Loop clock -> node clock: the offset now, applied to the batch's first cycle.
        now_ns = self.get_clock().now().nanoseconds
        first_ns = now_ns + int(round((batch.time[0] - self._loop_clock()) * 1e9))
        self._samples_msg = conv.control_samples_msg(
            Time(nanoseconds=max(0, first_ns)).to_msg(), batch, self.control.period,
            out=self._samples_msg)
        self.samples_pub.publish(self._samples_msg)
        return True

    def _joint_state_job(self):
        """Publish the newest valid measurement on cdpr/joint_states."""
        measurement = self._newest_measurement()
        if measurement is None:
            return False
        self._joint_msg = joint_state_msg(self.get_clock().now().to_msg(), *measurement,
                                          out=self._joint_msg)
        self.joint_pub.publish(self._joint_msg)
        return True

    def _engage(self, lengths, blocking=True):
        # True if HOLDING at the measured lengths afterwards (also when the other
        # thread engaged meanwhile); False if busy (not blocking) or refused.
        if not self._engage_lock.acquire(blocking=blocking):
            return False
        try:
            if self.controller.state is not ControllerState.IDLE:
                return self.controller.state is ControllerState.HOLDING
            pose = fk.forward_kinematics(lengths, self.params, refine=True).pose
            self.controller.engage(pose, lengths)
        except ValueError as error:  # no FK solution or controller refusal: stay IDLE
            self.get_logger().warning('cannot engage: %s' % error, throttle_duration_sec=5.0)
            return False
        finally:
            self._engage_lock.release()
        self.get_logger().info('engaged: holding at the measured cable lengths')
        return True

    def trajectory_callback(self, msg):
        """Load a trajectory into the controller, or publish its refusal at once."""
        age = self._now() - duration_seconds(msg.header.stamp)
        if age > self.options['trajectory_max_age']:
            self.get_logger().warning('ignored a trajectory %.2f s old (latched replay?)' % age)
            self._refuse(msg, TrajectoryRefusal.STALE,
                         'trajectory is %.3f s old, allowed %g s (trajectory_max_age)'
                         % (age, self.options['trajectory_max_age']))
            return
        try:
            points = conv.trajectory_waypoints(msg)
            motion = self.preparer.prepare(points, self.config.rate)
            self.controller.load(motion)
        except (MessageConversionError, TrajectoryPreparationError) as error:
            self._refuse(msg, TrajectoryRefusal.MALFORMED, str(error))
            return
        except ControllerStateError as error:
            self._refuse(msg, self._state_refusal(), str(error))
            return
        except (ControllerInputError, ValueError) as error:  # start, rate, FK of the samples
            self._refuse(msg, TrajectoryRefusal.DOES_NOT_FIT, str(error))
            return
        self.get_logger().info('trajectory of %.3f s loaded' % motion.trajectory.duration)

    def _state_refusal(self):
        """Return why the controller's state refuses a trajectory."""
        controller = self.controller
        if controller.stop_latched:
            return TrajectoryRefusal.STOP_LATCHED
        if controller.state in (ControllerState.HOLDING, ControllerState.TRACKING,
                                ControllerState.STOPPING):
            return TrajectoryRefusal.BUSY        # moving, or a request still pending
        return TrajectoryRefusal.STOPPED

    def _refuse(self, msg, refusal, text):
        """Log a trajectory refusal and publish it (status and /diagnostics) at once."""
        self.get_logger().error('trajectory refused (%s): %s' % (refusal.name, text))
        self._refusal = (refusal, text, controller_status.stamp_nanoseconds(msg.header.stamp))
        self._publish_diagnostics(full=False)

    def _trigger(self, response, action, text):
        try:
            action()
        except ControllerStateError as error:
            response.success = False
            response.message = str(error)
            return response
        response.success = True
        response.message = text
        return response

    def stop_callback(self, request, response):
        """Ramp to holding torques along the path; latched until resume."""
        return self._trigger(response, self.controller.stop, 'stopping')

    def resume_callback(self, request, response):
        """Clear the stop latch (HOLDING only)."""
        return self._trigger(response, self.controller.resume, 'resumed')

    def estop_callback(self, request, response):
        """Quick stop at the next cycle."""
        self.get_logger().error('E-STOP requested')
        return self._trigger(response, self.controller.estop, 'quick stop')

    def reset_callback(self, request, response):
        """Leave FAULT / QUICK_STOP and hold at the measured lengths."""
        def reset_and_engage():
            measurement = self._newest_measurement()
            if measurement is None:
                raise ControllerStateError('no valid measurement to hold at: is the hardware '
                                           'active (%s)?' % self.hardware_node.get_name())
            self.controller.reset()
            if not self._engage(measurement[0]):
                raise ControllerStateError('reset done, but forward kinematics cannot '
                                           'explain the measured lengths: still IDLE')
        return self._trigger(response, reset_and_engage, 'reset, holding')

    # --------------------------------------------------------- diagnostics
    def _state_snapshot(self):
        """Return what a state change changes: (state, stop latch, last event, loop error)."""
        controller = self.controller
        events = controller.events
        last = events[-1] if events else None   # appended by the loop thread, never removed
        error = self.loop.error if self.loop is not None else None
        return controller.state, controller.stop_latched, last, error

    def diagnostics_callback(self):
        """Publish the controller status, and loop statistics and events on /diagnostics."""
        self._publish_diagnostics(full=True)

    def _publish_diagnostics(self, full, blocking=True):
        # full=False (state changes, refusals): the loop counters only, as the
        # percentiles of RealtimeLoop.stats() take a few milliseconds.
        # Returns False if not blocking and the other thread is publishing.
        if not self._status_lock.acquire(blocking=blocking):
            return False
        try:
            self._published_state = snapshot = self._state_snapshot()
            stamp = self.get_clock().now().to_msg()
            self.status_pub.publish(conv.controller_status_msg(stamp, self.controller,
                                                               self._refusal))
        finally:
            self._status_lock.release()
        loop, control = self.loop, self.control
        if loop is None:
            stats = {'cycles': control.cycles, 'overruns': 0}
        elif full:
            stats = loop.stats()
        else:
            stats = {'cycles': int(loop.cycles), 'overruns': int(loop.overruns)}
        state = snapshot[0]
        level = OK
        if state in (ControllerState.FAULT, ControllerState.QUICK_STOP):
            level = ERROR
        elif stats['overruns'] or control.write_errors or self._dropped:
            level = WARN
        values = dict(stats)
        values.update(state=state.name, fault=self.controller.fault.name,
                      stop_latched=bool(self.controller.stop_latched),
                      progress=float(self.controller.progress),
                      hardware=self.options['hardware'], read_errors=control.read_errors,
                      write_errors=control.write_errors,
                      invalid_measurements=control.invalid_measurements,
                      samples_dropped=self._dropped)
        message = state.name
        if loop is not None and loop.error is not None:
            level = ERROR
            message = 'loop stopped: %s' % loop.error
        events = list(self.controller.events)
        for event in events[-5:]:
            if event.message:
                values['event_%s' % event.event.name.lower()] = event.message
        if events:
            last = events[-1]
            values['last_event'] = ('%s: %s' % (last.event.name, last.message) if last.message
                                    else last.event.name)
        if self._refusal is not None:
            refusal, text, stamp_ns = self._refusal
            values[controller_status.KEY_REFUSAL] = refusal.name
            values[controller_status.KEY_REFUSED] = text
            values[controller_status.KEY_STAMP] = stamp_ns
        self.diagnostics_pub.publish(diagnostics_conversions.diagnostic_array_msg(
            stamp,
            [(level, controller_status.CONTROLLER_DIAGNOSTIC, message, 'controller', values)]))
        return True

    def destroy_node(self):
        """Stop the loop, bring the drives to their safe state, destroy the hardware node."""
        if self.loop is not None:      # None also when the constructor failed
            self.loop.stop()
            self.loop = None
        control = getattr(self, 'control', None)
        if control is not None:
            control.stop()
        preparer = getattr(self, 'preparer', None)
        if preparer is not None:
            preparer.close()
        if self.hardware_node is not None:
            self.hardware_node.destroy_node()
            self.hardware_node = None
        return super().destroy_node()


def main(args=None):
    """Run the controller process (``ros2 run cdpr_control controller_node``)."""
    return run_node(ControllerNode, 'controller_node', args)


if __name__ == '__main__':
    sys.exit(main())
