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
  (:func:`cdpr_planning.goal_check.plan_checked_move`: finite
  numbers, ranges, the dynamic feasible workspace, cable and tension limits);
  a bad goal is rejected with a reason code and nothing moves.
- The checked motion goes to the controller once, as
  ``trajectory_msgs/JointTrajectory`` on ``cdpr/cable_trajectory`` (1 kHz
  points; effort = feedforward tension [N]); the desired pose is published
  along the motion at ``fk_rate``.
- Forward kinematics (Eq. 10-23) of the latest ``cdpr/joint_states`` (the
  controller publishes the newest measurement at 100 Hz), taken on a receive
  thread of its own (:mod:`cdpr_common.receive_thread`): ``cdpr/pose``
  (SchoenfliesPoseStamped with the residual), TF cdpr_base -> cdpr_platform ->
  sub-platforms / end-effector, and RViz markers on ``cdpr/markers``; at
  ``fk_rate`` and ``marker_rate`` while the platform moves, at ``idle_rate`` and
  1 Hz while it rests.
- ``cdpr/run_circle`` (std_srvs/Trigger): the paper's circle, Eq. (65),
  preceded by a checked move to its start pose when the platform is elsewhere.
- Goal supervision by :class:`cdpr_planning.goal_supervisor.GoalSupervisor`
  (ROS-free; one motion at a time: a goal that arrives while another one runs
  or is being planned is rejected with REASON_BUSY, whichever thread serves
  it), fed with the controller's ``cdpr_msgs/ControllerStatus`` on
  ``cdpr/controller_status`` (latched; :mod:`cdpr_common.controller_status`;
  the controller publishes it at once on a refusal or a state change): the
  running goal is aborted at once when the controller refuses its trajectory
  (the refusal's reason of ``REFUSAL_REASONS`` and the controller's text),
  goes to FAULT, QUICK_STOP or IDLE, or is stopped by ``cdpr/stop``
  (REASON_FAULT); it succeeds only once the controller no longer tracks it.

QoS: see :mod:`cdpr_common.ros_graph`.
"""

import dataclasses
import math
import sys

from cdpr_common import (controller_status, kinematics_conversions as conv, names, ros_graph,
                         visualization)
from cdpr_common.node_runner import run_node
from cdpr_common.receive_thread import ReceiveThread
from cdpr_common.ros_parameters import declare_options, declare_robot_parameters, OptionSpec
from cdpr_kinematics import forward_kinematics as fk, geometry
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_msgs.action import MoveToPose
from cdpr_msgs.msg import ControllerStatus, GoalStatus, PoseGoal, SchoenfliesPoseStamped
from cdpr_planning import circle, goal_check, planning_conversions
from cdpr_planning.cable_trajectory import sample_cable_trajectory
from cdpr_planning.goal_supervisor import (DEFAULT_GOAL_TOLERANCE, DEFAULT_SETTLE_TIME,
                                           DEFAULT_START_TIMEOUT, GoalSupervisor, Status)
from cdpr_planning.limits import LimitsError, MotionLimits
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.task import Future
from rclpy.time import Time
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
    OptionSpec('goal_tolerance', DEFAULT_GOAL_TOLERANCE,
               'final position error accepted as success [m]', 1e-5, 0.1),
    OptionSpec('settle_time', DEFAULT_SETTLE_TIME,
               'time after the end of the motion before judging [s]', 0.0, 10.0),
    OptionSpec('start_timeout', DEFAULT_START_TIMEOUT, 'longest the controller may track a '
               'motion beyond its planned end (it started late) [s]', 0.1, 60.0),
    OptionSpec('circle_duration', 5.0, 'period T of the circle, Eq. (65) [s]', 1.0, 60.0),
    OptionSpec('control_rate', 1000.0, 'sample rate of the cable trajectory [Hz]',
               100.0, 10000.0),
)


@dataclasses.dataclass
class ActionContext:
    """What the planner keeps of an action goal in :attr:`Motion.context`."""

    goal_handle: object        # rclpy ServerGoalHandle
    done: Future               # completed with the MoveToPose.Result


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
        # Supervision of a running motion at fk_rate; cancelled while none runs.
        self._supervision = self.create_timer(1.0 / self.options['fk_rate'], self._supervise)
        self._supervision.cancel()
        # The goal life cycle, ROS-free; safe under any executor: its check of "no
        # motion" and the start of one are a single step (a lock), so a topic goal and
        # an action goal served at once never start two motions.
        self.supervisor = GoalSupervisor(
            clock=lambda: self.get_clock().now().nanoseconds,
            current_pose=lambda: self._pose, plan=self._plan_move,
            publish_status=self._status, publish_trajectory=self._publish_trajectory,
            finished=self._finished, watch=self._watch,
            goal_tolerance=self.options['goal_tolerance'],
            settle_time=self.options['settle_time'],
            start_timeout=self.options['start_timeout'])
        # The action's execute coroutine awaits the motion's future.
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
        self.create_subscription(ControllerStatus, names.TOPIC_CONTROLLER_STATUS,
                                 self.controller_status_callback, qos('status'))
        self.create_service(Trigger, ros_graph.SERVICE_CIRCLE, self.circle_callback)
        self.stop_client = self.create_client(Trigger, ros_graph.SERVICE_STOP)
        self.action_server = ActionServer(
            self, MoveToPose, names.ACTION_MOVE_TO_POSE,
            execute_callback=self.execute_callback, goal_callback=self.goal_callback,
            cancel_callback=self.cancel_callback, callback_group=group)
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

    def controller_status_callback(self, msg):
        """Hand the controller's status to the goal supervisor."""
        try:
            report = controller_status.report_from_msg(msg)
        except ValueError as error:   # a newer controller: do not guess
            self.get_logger().error('ignored controller status: %s' % error,
                                    throttle_duration_sec=5.0)
            return
        self.supervisor.controller_status(report)

    # ---------------------------------------------------------------- goals
    def _status(self, goal_id, status, reason=goal_check.Reason.NONE, message=''):
        self.status_pub.publish(conv.goal_status_msg(self._stamp(), goal_id, int(status),
                                                     int(reason), message))

    def _plan_move(self, pose, request):
        """Return the checked CableTrajectory from ``pose`` (supervisor's plan port)."""
        return goal_check.plan_checked_move(pose, request, self.params,
                                            base_limits=self.limits,
                                            rate=self.options['control_rate'])

    def _publish_trajectory(self, trajectory, stamp_ns):
        self.trajectory_pub.publish(planning_conversions.cable_trajectory_msg(
            trajectory, Time(nanoseconds=stamp_ns).to_msg()))

    def _watch(self, active):
        """Run the supervision timer while a motion runs or waits (supervisor's watch port)."""
        if not active:
            self._supervision.cancel()
        elif self._supervision.is_canceled():
            self._supervision.reset()

    def _finished(self, motion, status, reason, message):
        """End the action goal of ``motion``, if it has one (supervisor's finished port)."""
        context = motion.context
        if context is None:
            return
        succeeded = status == Status.SUCCEEDED
        if succeeded:
            context.goal_handle.succeed()
        elif status == Status.CANCELED:
            context.goal_handle.canceled()
        else:
            context.goal_handle.abort()
        context.done.set_result(self._result(succeeded, reason, message, motion.goal_pose))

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
            self.supervisor.submit(goal_id, request)
        except goal_check.GoalRejected as rejection:
            self.get_logger().warning('goal %s rejected: %s' % (goal_id, rejection))
            self._status(goal_id, GoalStatus.STATUS_REJECTED, rejection.reason,
                         rejection.message)

    def goal_callback(self, goal_request):
        """Accept an action goal unless a motion is running (checks follow in execute)."""
        if self.supervisor.motion is not None:
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def cancel_callback(self, goal_handle):
        """Accept every cancel request (the motion is stopped by the supervisor)."""
        return CancelResponse.ACCEPT

    async def execute_callback(self, goal_handle):
        """Plan and check the action goal; run it; return the MoveToPose result."""
        request = self._request_from(goal_handle.request)
        goal_id = 'action_%d' % self.get_clock().now().nanoseconds
        context = ActionContext(goal_handle, Future())
        try:
            self.supervisor.submit(goal_id, request, context=context)
        except goal_check.GoalRejected as rejection:
            self._status(goal_id, GoalStatus.STATUS_REJECTED, rejection.reason,
                         rejection.message)
            goal_handle.abort()
            return self._result(False, rejection.reason, str(rejection), request.pose)
        return await context.done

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
        """Publish desired pose / feedback; the supervisor ends the motion when it is over."""
        motion = self.supervisor.motion
        if motion is not None:
            now = self._now()
            desired = motion.desired_pose(now)
            phi = geometry.end_effector_angle(desired[3], desired[4], self.params)
            self.desired_pub.publish(conv.pose_stamped_msg(desired, phi, self._stamp()))
            context = motion.context
            if context is not None:
                handle = context.goal_handle
                if handle.is_cancel_requested:
                    if self.stop_client.service_is_ready():
                        self.stop_client.call_async(Trigger.Request())
                    self.supervisor.cancel(
                        motion, 'canceled: the controller stops along the path and holds '
                        '(call /%s before the next goal)' % ros_graph.SERVICE_RESUME)
                    return
                feedback = MoveToPose.Feedback()
                feedback.progress = motion.progress(now)
                feedback.time_remaining = motion.time_remaining(now)
                if self._pose is not None:
                    feedback.current_pose = conv.pose_msg(
                        self._pose, geometry.end_effector_angle(self._pose[3], self._pose[4],
                                                                self.params))
                handle.publish_feedback(feedback)
        self.supervisor.tick()

    # --------------------------------------------------------------- circle
    def circle_callback(self, request, response):
        """Start the paper's circle (Eq. 65), after a checked move to its start pose."""
        try:
            path = circle.circle_trajectory(period=self.options['circle_duration'])
            loop = sample_cable_trajectory(path, self.params, rate=self.options['control_rate'])
            goal_check.check_cable_trajectory(loop, self.params)
            start = np.asarray(loop.q[0], dtype=float)
            motion = self.supervisor.submit(
                'circle', goal_check.GoalRequest(pose=tuple(float(v) for v in start)),
                follow_up=loop, announce=False)
        except goal_check.GoalRejected as rejection:
            response.success = False
            response.message = 'circle rejected: %s' % rejection
            return response
        approach = motion.trajectory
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
