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
Kinematics/planner node: goals in, one cable trajectory per motion out, FK pose.

    ros2 run cdpr_kinematics planner_node --ros-args --params-file robot.yaml

- Goals: ``cdpr_msgs/PoseGoal`` on ``cdpr/pose_goal`` (answer on
  ``cdpr/goal_status``) and the action ``cdpr/move_to_pose``
  (``cdpr_msgs/action/MoveToPose``, feedback: progress, time remaining, pose).
  Every goal is validated before motion by the planning core
  (:func:`cdpr_kinematics.planning.goal_check.plan_checked_move`: finite
  numbers, ranges, the dynamic feasible workspace, cable and tension limits);
  a bad goal is rejected with a reason code and nothing moves.
- The checked motion goes to the controller once, as
  ``trajectory_msgs/JointTrajectory`` on ``cdpr/cable_trajectory`` (1 kHz
  points; effort = feedforward tension [N]); the desired pose is published
  along the motion at ``fk_rate``.
- Forward kinematics (Eq. 10-23) of the latest ``cdpr/joint_states`` (the
  controller publishes the newest measurement at 100 Hz), taken on a receive
  thread of its own (:mod:`cdpr_kinematics.receive_thread`): ``cdpr/pose``
  (SchoenfliesPoseStamped with the residual), TF cdpr_base -> cdpr_platform ->
  sub-platforms / end-effector, and RViz markers on ``cdpr/markers``; at
  ``fk_rate`` and ``marker_rate`` while the platform moves, at ``idle_rate`` and
  1 Hz while it rests.
- ``cdpr/run_circle`` (std_srvs/Trigger): the paper's circle, Eq. (65),
  preceded by a checked move to its start pose when the platform is elsewhere.
- Supervision by the controller's status on ``/diagnostics``
  (:mod:`cdpr_kinematics.controller_status`; the controller publishes it at
  once on a refusal or a state change): the running goal is aborted at once
  when the controller refuses its trajectory (the refusal's reason of
  ``REFUSAL_REASONS`` and the controller's text), goes to FAULT, QUICK_STOP
  or IDLE, or is stopped by ``cdpr/stop`` (REASON_FAULT); it succeeds only
  once the controller no longer tracks it.

QoS: see :mod:`cdpr_kinematics.ros_graph`.
"""

import dataclasses
import math
import sys

from cdpr_kinematics import controller_status
from cdpr_kinematics import forward_kinematics as fk
from cdpr_kinematics import geometry, names, ros_graph, visualization
from cdpr_kinematics import kinematics_conversions as conv
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_kinematics.node_runner import run_node
from cdpr_kinematics.planning import circle, goal_check
from cdpr_kinematics.planning.cable_trajectory import sample_cable_trajectory
from cdpr_kinematics.planning.limits import LimitsError, MotionLimits
from cdpr_kinematics.receive_thread import ReceiveThread
from cdpr_kinematics.ros_parameters import declare_options, declare_robot_parameters
from cdpr_kinematics.ros_parameters import OptionSpec
from cdpr_msgs.action import MoveToPose
from cdpr_msgs.msg import GoalStatus, PoseGoal, SchoenfliesPoseStamped
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from tf2_ros import TransformBroadcaster
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

#: Options of the planner node (the robot parameters come from the robot YAML).
PLANNER_OPTIONS = (
    OptionSpec('fk_rate', 50.0, 'forward kinematics, pose and TF rate while the platform '
               'moves, and the supervision rate of a motion [Hz]', 1.0, 1000.0),
    OptionSpec('idle_rate', 10.0, 'pose and TF rate while the platform rests [Hz]',
               0.1, 1000.0),
    OptionSpec('marker_rate', 10.0, 'RViz marker rate [Hz] while the platform moves (1 Hz '
               'at rest), 0 = off', 0.0, 100.0),
    OptionSpec('publish_tf', True, 'publish TF of the platform, sub-platforms, end-effector'),
    OptionSpec('max_linear_velocity', 0.2, 'default limit of |v| [m/s]', 1e-3, 10.0),
    OptionSpec('max_angular_velocity', 0.5, 'default limit of psi_dot, theta_dot [rad/s]',
               1e-3, 100.0),
    OptionSpec('max_linear_acceleration', 0.5, 'default limit of |a| [m/s^2]', 1e-3, 100.0),
    OptionSpec('max_angular_acceleration', 2.0, 'default limit of psi_ddot, theta_ddot '
               '[rad/s^2]', 1e-3, 1000.0),
    OptionSpec('goal_tolerance', 0.002, 'final position error accepted as success [m]',
               1e-5, 0.1),
    OptionSpec('settle_time', 0.5, 'time after the end of the motion before judging [s]',
               0.0, 10.0),
    OptionSpec('start_timeout', 2.0, 'longest the controller may track a motion beyond its '
               'planned end (it started late) [s]', 0.1, 60.0),
    OptionSpec('circle_duration', 5.0, 'period T of the circle, Eq. (65) [s]', 1.0, 60.0),
    OptionSpec('control_rate', 1000.0, 'sample rate of the cable trajectory [Hz]',
               100.0, 10000.0),
)

#: Name of the controller node's DiagnosticStatus, and its states that end a motion.
CONTROLLER_DIAGNOSTIC = controller_status.CONTROLLER_DIAGNOSTIC
CONTROLLER_STOPPED_STATES = controller_status.CONTROLLER_STOPPED_STATES


@dataclasses.dataclass
class Motion:
    """The motion in progress (one at a time)."""

    goal_id: str
    trajectory: object         # CableTrajectory
    goal_pose: np.ndarray      # (5,)
    start: float               # [s] node clock time of publication
    goal_handle: object = None  # action goal handle, None for a topic goal
    done: Future = None        # completed with the MoveToPose.Result
    follow_up: object = None   # CableTrajectory to run next (circle after the approach)
    stamp_ns: int = None       # header stamp of its JointTrajectory [ns]
    settling_since: float = None  # [s] after start: the controller stopped tracking it


class PlannerNode(Node):
    """Thin shell over planning, goal checks, FK and the RViz scene builder."""

    def __init__(self, **kwargs):
        """Declare parameters, create publishers, subscriptions, timers and the action."""
        super().__init__('planner', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, PLANNER_OPTIONS)
        self.get_logger().info('model kernels ready in %.2f s' % warm_up_kernels(self.params))
        try:
            self.limits = MotionLimits(
                linear_velocity=self.options['max_linear_velocity'],
                angular_velocity=self.options['max_angular_velocity'],
                linear_acceleration=self.options['max_linear_acceleration'],
                angular_acceleration=self.options['max_angular_acceleration'])
        except LimitsError as error:
            raise ValueError('planner limits: %s' % error) from None
        self._lengths = None   # (8,) latest measured cable lengths [m]
        self._pose = None      # (5,) latest FK pose, swapped whole by the receive thread
        self._fk = None        # (lengths, pose, residual, phi, bodies) of the last FK
        self._published_at = -math.inf   # pose and TF [s]
        self._markers_at = -math.inf     # markers [s]
        self._markers_pose = None
        self._motion = None
        self._pending = None     # (start time [s], goal id, CableTrajectory): next motion
        self._controller = {}  # last 'cdpr controller' diagnostic values (state, latch)
        # One thread (SingleThreadedExecutor): the action's execute coroutine awaits the
        # motion's future, so no goal check and motion start ever run concurrently.
        group = ReentrantCallbackGroup()
        qos = ros_graph.qos_profile
        self.status_pub = self.create_publisher(GoalStatus, names.TOPIC_GOAL_STATUS,
                                                qos('command'))
        self.trajectory_pub = self.create_publisher(
            JointTrajectory, names.TOPIC_CABLE_TRAJECTORY, qos('trajectory'))
        self.pose_pub = self.create_publisher(SchoenfliesPoseStamped, names.TOPIC_POSE,
                                              qos('state'))
        self.desired_pub = self.create_publisher(SchoenfliesPoseStamped,
                                                 names.TOPIC_DESIRED_POSE, qos('state'))
        self.marker_pub = self.create_publisher(MarkerArray, names.TOPIC_MARKERS,
                                                qos('markers'))
        self.tf_broadcaster = TransformBroadcaster(self) if self.options['publish_tf'] else None
        # The measurements arrive at 100 Hz: a thread of their own, not the executor.
        self.receiver = ReceiveThread(self, 'cdpr_planner_fk')
        self.receiver.create_subscription(JointState, names.TOPIC_JOINT_STATES,
                                          self.joint_state_callback, qos('stream'))
        self.create_subscription(PoseGoal, names.TOPIC_POSE_GOAL, self.pose_goal_callback,
                                 qos('command'))
        self.create_subscription(DiagnosticArray, names.TOPIC_DIAGNOSTICS,
                                 self.diagnostics_callback, 10)
        self.create_service(Trigger, ros_graph.SERVICE_CIRCLE, self.circle_callback)
        self.stop_client = self.create_client(Trigger, ros_graph.SERVICE_STOP)
        self.action_server = ActionServer(
            self, MoveToPose, names.ACTION_MOVE_TO_POSE,
            execute_callback=self.execute_callback, goal_callback=self.goal_callback,
            cancel_callback=self.cancel_callback, callback_group=group)
        # Supervision of a running motion at fk_rate; cancelled while none runs.
        self._supervision = self.create_timer(1.0 / self.options['fk_rate'], self._supervise)
        self._supervision.cancel()
        self.receiver.start()
        self.get_logger().info('planner ready: goals on %s and %s'
                               % (names.TOPIC_POSE_GOAL, names.ACTION_MOVE_TO_POSE))

    # ------------------------------------------------------------------ time
    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _stamp(self):
        return self.get_clock().now().to_msg()

    # --------------------------------------------------------- measurements
    def joint_state_callback(self, msg):
        """
        Forward kinematics of the newest lengths; pose, TF and markers (receive thread).

        While the lengths change: FK at most at ``fk_rate``; at rest the last pose is
        published again at ``idle_rate`` (FK of unchanged lengths gives the same pose).
        """
        try:
            lengths, _ = conv.joint_state_arrays(msg)
        except conv.MessageConversionError as error:
            self.get_logger().warning('ignored joint state: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        self._lengths = lengths
        now = self._now()
        since = now - self._published_at
        last = self._fk
        moved = last is None or not np.array_equal(lengths, last[0])
        if moved and since >= 1.0 / self.options['fk_rate']:
            try:
                result = fk.forward_kinematics(lengths, self.params, refine=True)
            except ValueError as error:  # NoRealSolutionError and bad input
                self.get_logger().warning('forward kinematics failed: %s' % error,
                                          throttle_duration_sec=5.0)
                return
            pose = np.asarray(result.pose, dtype=float)
            self._fk = last = (lengths, pose, float(result.rms),
                               geometry.end_effector_angle(pose[3], pose[4], self.params),
                               visualization.platform_bodies(pose, self.params))
            self._pose = pose
        elif moved or since < 1.0 / self.options['idle_rate']:
            return
        self._published_at = now
        stamp = self._stamp()
        _, pose, rms, phi, bodies = last
        self.pose_pub.publish(conv.pose_stamped_msg(pose, phi, stamp, rms))
        if self.tf_broadcaster is not None:
            self.tf_broadcaster.sendTransform(conv.platform_transforms(pose, bodies, stamp))
        self._publish_markers(now, pose, stamp)

    def _publish_markers(self, now, pose, stamp):
        """Publish the RViz scene at marker_rate while it changes, at 1 Hz at rest."""
        rate = self.options['marker_rate']
        if rate <= 0.0:
            return
        changed = self._markers_pose is None or not np.array_equal(pose, self._markers_pose)
        if now - self._markers_at < (1.0 / rate if changed else max(1.0, 1.0 / rate)):
            return
        self._markers_at = now
        self._markers_pose = pose
        scene = visualization.robot_scene(pose, self.params)
        self.marker_pub.publish(conv.marker_array_msg(scene, stamp))

    def diagnostics_callback(self, msg):
        """Keep the controller's state; abort a motion the controller refused or gave up."""
        for status in msg.status:
            if status.name != CONTROLLER_DIAGNOSTIC:
                continue
            self._controller = values = {item.key: item.value for item in status.values}
            state = values.get('state', '')
            motion = self._motion
            if motion is None:
                pending = self._pending
                if pending is not None and (state in CONTROLLER_STOPPED_STATES
                                            or values.get('stop_latched') == 'True'):
                    self._pending = None      # the next motion does not start
                    self._status(pending[1], GoalStatus.STATUS_ABORTED,
                                 goal_check.Reason.FAULT,
                                 'not started: the controller is %s%s' % (
                                     state, ' (stopped)' if values.get('stop_latched') ==
                                     'True' else ''))
                continue
            if values.get(controller_status.KEY_STAMP) == str(motion.stamp_ns):
                self._finish(motion, GoalStatus.STATUS_ABORTED, controller_status.refusal_reason(
                    values.get(controller_status.KEY_REFUSAL, '')),
                    'controller refused the trajectory (%s): %s'
                    % (values.get(controller_status.KEY_REFUSAL, '?'),
                       values.get(controller_status.KEY_REFUSED, '')))
            elif state in CONTROLLER_STOPPED_STATES:
                self._finish(motion, GoalStatus.STATUS_ABORTED, goal_check.Reason.FAULT,
                             'controller is %s (fault %s, last event %s)'
                             % (state, values.get('fault', '?'), values.get('last_event', '?')))
            elif values.get('stop_latched') == 'True':
                self._finish(motion, GoalStatus.STATUS_ABORTED, goal_check.Reason.FAULT,
                             'controller was stopped (/%s): call /%s before the next goal'
                             % (ros_graph.SERVICE_STOP, ros_graph.SERVICE_RESUME))

    # ---------------------------------------------------------------- goals
    def _status(self, goal_id, status, reason=goal_check.Reason.NONE, message=''):
        self.status_pub.publish(conv.goal_status_msg(self._stamp(), goal_id, status,
                                                     int(reason), message))

    def _plan(self, request):
        """Return a checked CableTrajectory or raise GoalRejected."""
        if self._motion is not None:
            raise goal_check.GoalRejected(goal_check.Reason.BUSY,
                                          'motion %r still running' % self._motion.goal_id)
        if self._pending is not None:
            raise goal_check.GoalRejected(goal_check.Reason.BUSY,
                                          'motion %r is about to start' % self._pending[1])
        state = self._controller.get('state', '')
        if state in CONTROLLER_STOPPED_STATES:
            raise goal_check.GoalRejected(
                goal_check.Reason.FAULT, 'controller is %s: call /%s first'
                % (state, ros_graph.SERVICE_RESET))
        if self._controller.get('stop_latched') == 'True':
            raise goal_check.GoalRejected(
                goal_check.Reason.FAULT, 'controller was stopped: call /%s first'
                % ros_graph.SERVICE_RESUME)
        if self._pose is None:
            raise goal_check.GoalRejected(
                goal_check.Reason.NOT_HOMED,
                'no pose yet: no joint states on %s (drive not running or not homed)'
                % names.TOPIC_JOINT_STATES)
        try:
            return goal_check.plan_checked_move(self._pose, request, self.params,
                                                base_limits=self.limits,
                                                rate=self.options['control_rate'])
        except goal_check.GoalRejected:
            raise
        except ValueError as error:  # planning errors of the cores: reject, never move
            raise goal_check.GoalRejected(goal_check.Reason.OUT_OF_RANGE, str(error)) from None

    def _start(self, goal_id, trajectory, goal_pose, goal_handle=None, follow_up=None):
        stamp = self._stamp()
        motion = Motion(goal_id, trajectory, np.asarray(goal_pose, dtype=float), self._now(),
                        goal_handle, Future(), follow_up,
                        controller_status.stamp_nanoseconds(stamp))
        # Running before it is published: the controller may refuse it at once.
        self._motion = motion
        if self._supervision.is_canceled():
            self._supervision.reset()
        self._status(goal_id, GoalStatus.STATUS_EXECUTING, message='%.3f s motion'
                     % trajectory.duration)
        self.trajectory_pub.publish(conv.cable_trajectory_msg(trajectory, stamp))
        return motion

    @staticmethod
    def _request_from(msg):
        pose = conv.pose_from_msg(msg.pose)
        return goal_check.GoalRequest(pose=tuple(float(v) for v in pose),
                                      **conv.goal_limits_from_msg(msg))

    def pose_goal_callback(self, msg):
        """Validate a topic goal, plan it and start the motion, or reject it."""
        goal_id = msg.goal_id or 'goal_%d' % self.get_clock().now().nanoseconds
        request = self._request_from(msg)
        try:
            trajectory = self._plan(request)
        except goal_check.GoalRejected as rejection:
            self.get_logger().warning('goal %s rejected: %s' % (goal_id, rejection))
            self._status(goal_id, GoalStatus.STATUS_REJECTED, rejection.reason,
                         rejection.message)
            return
        self._status(goal_id, GoalStatus.STATUS_ACCEPTED)
        self._start(goal_id, trajectory, request.pose)

    def goal_callback(self, goal_request):
        """Accept an action goal unless a motion is running (checks follow in execute)."""
        if self._motion is not None:
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def cancel_callback(self, goal_handle):
        """Accept every cancel request (the motion is stopped by the supervisor)."""
        return CancelResponse.ACCEPT

    async def execute_callback(self, goal_handle):
        """Plan and check the action goal; run it; return the MoveToPose result."""
        request = self._request_from(goal_handle.request)
        goal_id = 'action_%d' % self.get_clock().now().nanoseconds
        try:
            trajectory = self._plan(request)
        except goal_check.GoalRejected as rejection:
            self._status(goal_id, GoalStatus.STATUS_REJECTED, rejection.reason,
                         rejection.message)
            goal_handle.abort()
            return self._result(False, rejection.reason, str(rejection), request.pose)
        self._status(goal_id, GoalStatus.STATUS_ACCEPTED)
        motion = self._start(goal_id, trajectory, request.pose, goal_handle)
        return await motion.done

    def _result(self, success, reason, message, goal_pose):
        result = MoveToPose.Result()
        result.success = bool(success)
        result.reason = int(reason)
        result.message = str(message)
        pose = self._pose if self._pose is not None else np.full(5, np.nan)
        if self._pose is not None:
            phi = geometry.end_effector_angle(pose[3], pose[4], self.params)
            result.final_pose = conv.pose_msg(pose, phi)
            result.final_position_error = float(
                np.linalg.norm(pose[:3] - np.asarray(goal_pose, dtype=float)[:3]))
        else:
            result.final_position_error = math.inf
        return result

    def _supervise(self):
        """Publish desired pose / feedback; finish the motion when it is over."""
        motion = self._motion
        if motion is None:
            pending = self._pending
            if pending is not None and self._now() >= pending[0]:
                self._pending = None
                follow_up = pending[2]
                self._start(pending[1], follow_up, follow_up.q[-1])
            elif pending is None:
                self._supervision.cancel()
            return
        elapsed = self._now() - motion.start
        duration = motion.trajectory.duration
        k = min(len(motion.trajectory) - 1, max(0, int(round(elapsed * motion.trajectory.rate))))
        desired = motion.trajectory.q[k]
        phi = geometry.end_effector_angle(desired[3], desired[4], self.params)
        self.desired_pub.publish(conv.pose_stamped_msg(desired, phi, self._stamp()))
        handle = motion.goal_handle
        if handle is not None:
            if handle.is_cancel_requested:
                if self.stop_client.service_is_ready():
                    self.stop_client.call_async(Trigger.Request())
                self._finish(motion, GoalStatus.STATUS_CANCELED, goal_check.Reason.NONE,
                             'canceled: the controller stops along the path and holds '
                             '(call /%s before the next goal)' % ros_graph.SERVICE_RESUME)
                return
            feedback = MoveToPose.Feedback()
            feedback.progress = float(min(1.0, elapsed / duration if duration > 0 else 1.0))
            feedback.time_remaining = float(max(0.0, duration - elapsed))
            if self._pose is not None:
                feedback.current_pose = conv.pose_msg(
                    self._pose, geometry.end_effector_angle(self._pose[3], self._pose[4],
                                                            self.params))
            handle.publish_feedback(feedback)
        if elapsed < duration:
            return
        error = (np.inf if self._pose is None
                 else float(np.linalg.norm(self._pose[:3] - motion.goal_pose[:3])))
        # Done when the controller no longer tracks it too (the next trajectory, e.g. the
        # circle after its approach, needs it HOLDING). It may have started the motion
        # later than its publication (loading it takes time on a busy machine): the
        # settle time counts from when it stops tracking, within start_timeout.
        if self._controller.get('state') == 'TRACKING':
            if elapsed < duration + self.options['start_timeout']:
                return
            self._finish(motion, GoalStatus.STATUS_ABORTED, goal_check.Reason.TIMEOUT,
                         'the controller still tracks the motion %.2f s after its planned end '
                         '(start_timeout %g s)' % (elapsed - duration,
                                                   self.options['start_timeout']))
            return
        if motion.settling_since is None:
            motion.settling_since = elapsed
        if error <= self.options['goal_tolerance']:
            self._finish(motion, GoalStatus.STATUS_SUCCEEDED, goal_check.Reason.NONE,
                         'reached the goal within %.3g m' % error)
        elif elapsed >= motion.settling_since + self.options['settle_time']:
            self._finish(motion, GoalStatus.STATUS_ABORTED, goal_check.Reason.TIMEOUT,
                         'final position error %.4g m > tolerance %g m'
                         % (error, self.options['goal_tolerance']))

    def _finish(self, motion, status, reason, message):
        self._motion = None
        self._supervision.cancel()     # _start of a follow-up resets it
        self._status(motion.goal_id, status, reason, message)
        succeeded = status == GoalStatus.STATUS_SUCCEEDED
        if motion.goal_handle is not None:
            if succeeded:
                motion.goal_handle.succeed()
            elif status == GoalStatus.STATUS_CANCELED:
                motion.goal_handle.canceled()
            else:
                motion.goal_handle.abort()
        motion.done.set_result(self._result(succeeded, reason, message, motion.goal_pose))
        if succeeded and motion.follow_up is not None:
            # The next motion (the circle after its approach) starts from rest: after
            # settle_time at the reached pose, as the offline run starts its motions.
            self._pending = (self._now() + self.options['settle_time'],
                             motion.goal_id + '/circle', motion.follow_up)
        if self._pending is not None and self._supervision.is_canceled():
            self._supervision.reset()

    # --------------------------------------------------------------- circle
    def circle_callback(self, request, response):
        """Start the paper's circle (Eq. 65), after a checked move to its start pose."""
        try:
            path = circle.circle_trajectory(period=self.options['circle_duration'])
            loop = sample_cable_trajectory(path, self.params, rate=self.options['control_rate'])
            goal_check.check_cable_trajectory(loop, self.params)
            start = np.asarray(loop.q[0], dtype=float)
            approach = self._plan(goal_check.GoalRequest(pose=tuple(float(v) for v in start)))
        except goal_check.GoalRejected as rejection:
            response.success = False
            response.message = 'circle rejected: %s' % rejection
            return response
        self._start('circle', approach, start, follow_up=loop)
        response.success = True
        response.message = ('circle started: %.2f s approach, then %.2f s circle'
                            % (approach.duration, loop.duration))
        return response

    def destroy_node(self):
        """Stop the receive thread before the handles go away."""
        receiver = getattr(self, 'receiver', None)   # None when the constructor failed
        if receiver is not None:
            receiver.stop()
        return super().destroy_node()


def main(args=None):
    """Run the planner node (``ros2 run cdpr_kinematics planner_node``)."""
    return run_node(PlannerNode, 'planner_node', args)


if __name__ == '__main__':
    sys.exit(main())
