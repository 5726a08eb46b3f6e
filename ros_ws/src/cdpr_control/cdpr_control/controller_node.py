# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Controller node: the 1 kHz joint-space loop between trajectories and drives.

    ros2 run cdpr_control controller_node --ros-args --params-file robot.yaml \
        --params-file controller.yaml

- The loop (:class:`cdpr_control.controller.JointSpaceController`) runs on its
  own thread (:class:`cdpr_control.realtime_loop.RealtimeLoop`: absolute
  deadlines, SCHED_FIFO and mlockall when allowed, overruns counted and
  skipped) with ``loop: thread`` (the default); ``loop: timer`` runs it from an
  executor timer instead (deterministic, used by the ROS-less tests; rclpy
  timers are too jittery for 1 kHz on a real robot).
- The executor thread only handles the subscriptions and services. Data crosses
  the threads by reference swaps (one tuple assignment is atomic in CPython):
  the joint-state callback publishes ``(lengths, velocities, stamp)`` into
  ``_measurement``; the loop reads the newest one. Requests to the controller
  (load, stop, e-stop, resume) are queued by the core and applied between cycles.
- In: ``cdpr/joint_states`` (JointState: m, m/s), ``cdpr/cable_trajectory``
  (JointTrajectory, latched; refused when stale or not starting at the
  measured lengths). Out: ``cdpr/drive_command`` (DriveCommand, N m) every
  cycle, loop statistics and controller state on ``/diagnostics`` every
  ``diagnostics_period``, and at once (:mod:`cdpr_kinematics.controller_status`)
  when the controller's state changes (an executor timer checks every
  ``state_check_period``; the loop thread never publishes diagnostics) or when
  a trajectory is refused (with the refusal, its text and the trajectory's
  stamp): the planner aborts its goal on them without waiting.
- Services (std_srvs/Trigger): ``cdpr/stop`` (ramp to holding, latched),
  ``cdpr/resume``, ``cdpr/estop`` (quick stop now), ``cdpr/reset`` (leave FAULT
  or QUICK_STOP and hold at the measured lengths).

The controller engages (IDLE -> HOLDING at the measured lengths) at the first
joint state that forward kinematics can explain.
"""

import sys

from cdpr_control import control_conversions as conv
from cdpr_control import controller_config
from cdpr_control.controller import (ControllerInputError, ControllerState,
                                     ControllerStateError, JointSpaceController)
from cdpr_control.realtime_loop import RealtimeLoop
from cdpr_kinematics import controller_status
from cdpr_kinematics import forward_kinematics as fk
from cdpr_kinematics import names, ros_graph
from cdpr_kinematics.controller_status import TrajectoryRefusal
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_kinematics.kinematics_conversions import duration_seconds, joint_state_arrays
from cdpr_kinematics.kinematics_conversions import MessageConversionError
from cdpr_kinematics.node_runner import run_node
from cdpr_kinematics.ros_parameters import (declare_options, declare_parameter_dict,
                                            declare_robot_parameters, NodeParameterError,
                                            OptionSpec)
from cdpr_msgs.msg import DriveCommand
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

#: Options of the controller node (gains and limits: controller.* from controller.yaml).
CONTROLLER_OPTIONS = (
    OptionSpec('loop', 'thread', 'what runs the control cycle', choices=('thread', 'timer')),
    OptionSpec('realtime', True, 'try SCHED_FIFO + mlockall for the loop thread'),
    OptionSpec('priority', 80, 'SCHED_FIFO priority of the loop thread', 1, 99),
    OptionSpec('diagnostics_period', 1.0, 'period of the loop statistics on /diagnostics [s]',
               0.1, 60.0),
    OptionSpec('state_check_period', 0.005, 'period of the check for a controller state '
               'change, published on /diagnostics at once [s]', 0.001, 0.1),
    OptionSpec('trajectory_max_age', 2.0, 'a trajectory older than this is ignored [s]',
               0.05, 60.0),
    OptionSpec('fk_decimation', 10, 'FK every n-th trajectory sample for the holding pose',
               1, 1000),
)

#: DiagnosticStatus levels (byte values).
OK, WARN, ERROR = 0, 1, 2


class ControllerNode(Node):
    """Thin shell: measurements and trajectories in, drive commands out, 1 kHz."""

    def __init__(self, **kwargs):
        """Declare parameters, build the controller, create handles and the loop."""
        super().__init__('controller', **kwargs)
        self.params = declare_robot_parameters(self)
        self.config = self._declare_controller_config()
        self.options = declare_options(self, CONTROLLER_OPTIONS)
        # Before the loop starts: no kernel is compiled or loaded inside it.
        self.get_logger().info('model kernels ready in %.2f s' % warm_up_kernels(self.params))
        self.controller = JointSpaceController(self.params, self.config)
        self._measurement = None   # (lengths (8,), velocities (8,), stamp [s]), swapped whole
        self._sequence = 0
        self._last_event = 0
        self._events = []
        self._published_state = None   # state snapshot of the last diagnostics
        self._refusal = {}             # last trajectory refusal (controller_status keys)
        qos = ros_graph.qos_profile
        self.command_pub = self.create_publisher(DriveCommand, names.TOPIC_DRIVE_COMMAND,
                                                 qos('stream'))
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, names.TOPIC_DIAGNOSTICS,
                                                     10)
        self.create_subscription(JointState, names.TOPIC_JOINT_STATES,
                                 self.joint_state_callback, qos('stream'))
        self.create_subscription(JointTrajectory, names.TOPIC_CABLE_TRAJECTORY,
                                 self.trajectory_callback, qos('trajectory'))
        self.create_service(Trigger, ros_graph.SERVICE_STOP, self.stop_callback)
        self.create_service(Trigger, ros_graph.SERVICE_RESUME, self.resume_callback)
        self.create_service(Trigger, ros_graph.SERVICE_ESTOP, self.estop_callback)
        self.create_service(Trigger, ros_graph.SERVICE_RESET, self.reset_callback)
        self.create_timer(self.options['diagnostics_period'], self.diagnostics_callback)
        self.create_timer(self.options['state_check_period'], self.state_check_callback)
        self.loop = None
        if self.options['loop'] == 'thread':
            self.loop = RealtimeLoop(self.loop_callback, period=self.config.period,
                                     realtime=self.options['realtime'],
                                     priority=self.options['priority'],
                                     warn=self.get_logger().warning, name='cdpr_controller')
            self.loop.start()
        else:
            self.create_timer(self.config.period, self.timer_callback)
        self.get_logger().info('controller at %g Hz, loop: %s'
                               % (self.config.rate, self.options['loop']))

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

    # ------------------------------------------------------------ executor
    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def joint_state_callback(self, msg):
        """Swap in the newest measurement; engage the controller at the first one."""
        try:
            lengths, velocities = joint_state_arrays(msg)
        except MessageConversionError as error:
            self.get_logger().warning('ignored joint state: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        self._measurement = (lengths, velocities, self._now())
        if self.controller.state is ControllerState.IDLE:
            self._engage(lengths)

    def _engage(self, lengths):
        try:
            pose = fk.forward_kinematics(lengths, self.params, refine=True).pose
            self.controller.engage(pose, lengths)
        except ValueError as error:  # no FK solution or controller refusal: stay IDLE
            self.get_logger().warning('cannot engage: %s' % error, throttle_duration_sec=5.0)
            return False
        self.get_logger().info('engaged: holding at the measured cable lengths')
        return True

    def _pose_of_lengths(self, lengths):
        return np.asarray(fk.forward_kinematics(lengths, self.params, refine=False).pose)

    def trajectory_callback(self, msg):
        """Load a trajectory into the controller, or refuse it on /diagnostics at once."""
        age = self._now() - duration_seconds(msg.header.stamp)
        if age > self.options['trajectory_max_age']:
            self.get_logger().warning('ignored a trajectory %.2f s old (latched replay?)' % age)
            self._refuse(msg, TrajectoryRefusal.STALE,
                         'trajectory is %.3f s old, allowed %g s (trajectory_max_age)'
                         % (age, self.options['trajectory_max_age']))
            return
        try:
            received = conv.trajectory_from_msg(msg, rate=self.config.rate)
            trajectory = conv.cable_trajectory_from_received(
                received, self._pose_of_lengths, self.options['fk_decimation'])
            self.controller.load(trajectory)
        except MessageConversionError as error:
            self._refuse(msg, TrajectoryRefusal.MALFORMED, str(error))
            return
        except ControllerStateError as error:
            self._refuse(msg, self._state_refusal(), str(error))
            return
        except (ControllerInputError, ValueError) as error:  # start, rate, FK of the samples
            self._refuse(msg, TrajectoryRefusal.DOES_NOT_FIT, str(error))
            return
        self.get_logger().info('trajectory of %.3f s loaded' % received.t[-1])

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
        """Log a trajectory refusal and publish it on /diagnostics at once."""
        self.get_logger().error('trajectory refused (%s): %s' % (refusal.name, text))
        self._refusal = {
            controller_status.KEY_REFUSAL: refusal.name,
            controller_status.KEY_REFUSED: text,
            controller_status.KEY_STAMP: controller_status.stamp_nanoseconds(msg.header.stamp)}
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
            self.controller.reset()
            measurement = self._measurement
            if measurement is None or not self._engage(measurement[0]):
                raise ControllerStateError('reset done, but no valid measurement to hold at')
        return self._trigger(response, reset_and_engage, 'reset, holding')

    def _state_snapshot(self):
        """Return what a state change changes: (state, stop latch, last event, loop error)."""
        controller = self.controller
        events = controller.events
        last = events[-1] if events else None   # appended by the loop thread, never removed
        error = self.loop.error if self.loop is not None else None
        return controller.state, controller.stop_latched, last, error

    def state_check_callback(self):
        """Publish the diagnostics at once when the controller's state changed."""
        if self._state_snapshot() != self._published_state:
            self._publish_diagnostics(full=False)

    def diagnostics_callback(self):
        """Publish loop statistics, controller state and new events on /diagnostics."""
        self._publish_diagnostics(full=True)

    def _publish_diagnostics(self, full):
        # full=False (state changes, refusals): the loop counters only, as the
        # percentiles of RealtimeLoop.stats() hold the GIL for milliseconds.
        self._published_state = self._state_snapshot()
        loop = self.loop
        if loop is None:
            stats = {'cycles': self._sequence}
        elif full:
            stats = loop.stats()
        else:
            stats = {'cycles': int(loop.cycles), 'overruns': int(loop.overruns)}
        state = self._published_state[0]
        level = OK
        if state in (ControllerState.FAULT, ControllerState.QUICK_STOP):
            level = ERROR
        elif self.loop is not None and (self.loop.error is not None or stats['overruns']):
            level = WARN
        values = dict(stats)
        values.update(state=state.name, fault=self.controller.fault.name,
                      stop_latched=bool(self.controller.stop_latched),
                      progress=float(self.controller.progress), commands=self._sequence)
        message = state.name
        if self.loop is not None and self.loop.error is not None:
            level = ERROR
            message = 'loop stopped: %s' % self.loop.error
        events = list(self.controller.events)
        for event in events[-5:]:
            if event.message:
                values['event_%s' % event.event.name.lower()] = event.message
        if events:
            last = events[-1]
            values['last_event'] = ('%s: %s' % (last.event.name, last.message) if last.message
                                    else last.event.name)
        values.update(self._refusal)
        self.diagnostics_pub.publish(conv.diagnostic_array_msg(
            self.get_clock().now().to_msg(),
            [(level, controller_status.CONTROLLER_DIAGNOSTIC, message, 'controller', values)]))

    # ---------------------------------------------------------------- loop
    def timer_callback(self):
        """Run one control cycle from an executor timer (``loop: timer``)."""
        self.control_cycle(self._now())

    def loop_callback(self, t, deadline):
        """Run one control cycle on the RealtimeLoop thread (``loop: thread``)."""
        self.control_cycle(self._now())

    def control_cycle(self, t):
        """One cycle: newest measurement -> controller -> DriveCommand."""
        measurement = self._measurement
        if measurement is None:
            lengths = velocities = stamp = None
        else:
            lengths, velocities, stamp = measurement
        torque = self.controller.update(t, lengths, velocities, stamp)
        self._sequence += 1
        self.command_pub.publish(conv.drive_command_msg(
            self.get_clock().now().to_msg(), self._sequence,
            int(self.controller.drive_mode), torque))

    def destroy_node(self):
        """Stop the loop thread before the node's handles go away."""
        loop = getattr(self, 'loop', None)  # None also when the constructor failed
        if loop is not None:
            loop.stop()
        return super().destroy_node()


def main(args=None):
    """Run the controller node (``ros2 run cdpr_control controller_node``)."""
    return run_node(ControllerNode, 'controller_node', args)


if __name__ == '__main__':
    sys.exit(main())
