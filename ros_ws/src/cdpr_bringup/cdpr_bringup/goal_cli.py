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
``cdpr goal X Y Z PSI THETA``: send a pose goal from a terminal and wait for the result.

    cdpr goal 0.1 0.0 0.05 0.0 1.5708 --duration 3
    cdpr goal 100 0 50 0 90 --mm --deg
    cdpr goal 0.1 0 0 0 1.57 --no-wait

Publishes a ``cdpr_msgs/PoseGoal`` on ``cdpr/pose_goal`` (the same as
``ros2 topic pub --once``) and waits for the final ``cdpr/goal_status`` of
that goal id (``--no-wait``: only for the publication to be matched by the
planner). Exit status: 0 succeeded (or sent, with ``--no-wait``), 1 rejected,
aborted or canceled, 2 bad input or no ROS 2, 3 timeout.

rclpy is imported only when the command runs: without ROS 2 the command says
to source ROS 2 or to run it inside the docker image.
"""

import argparse
import math
import sys
import time
import uuid

from cdpr_common import names
from cdpr_kinematics.cli_args import add_parser, finite_float, non_negative_float, positive_float
from cdpr_kinematics.validation import real

#: Exit status of ``cdpr goal``.
EXIT_SUCCEEDED, EXIT_FAILED, EXIT_USAGE, EXIT_TIMEOUT = 0, 1, 2, 3

NO_ROS_MESSAGE = (
    'cdpr goal needs ROS 2 Jazzy (rclpy and cdpr_msgs): source /opt/ros/jazzy/setup.bash '
    'and the workspace (install/setup.bash), or run it inside the docker image: '
    'docker compose exec stack /cdpr_entrypoint.sh cdpr goal ...')


class GoalArgumentError(ValueError):
    """A goal argument is not finite or out of its range."""


def goal_values(args):
    """
    Return the goal in SI units from the parsed arguments.

    Returns
    -------
    dict
        ``pose`` (x, y, z [m], psi, theta [rad]) and ``duration`` [s] plus the
        four limits (0 = configured default).

    Raises
    ------
    GoalArgumentError
        A number that is not finite, or a negative duration / limit.

    """
    length = 1e-3 if args.mm else 1.0
    angle = math.pi / 180.0 if args.deg else 1.0
    raw = (args.x, args.y, args.z, args.psi, args.theta)
    scale = (length, length, length, angle, angle)
    pose = tuple(real(label, value, error=GoalArgumentError) * s
                 for label, value, s in zip(('X', 'Y', 'Z', 'PSI', 'THETA'), raw, scale))
    limits = {
        'duration': (args.duration, 1.0),
        'max_linear_velocity': (args.max_linear_velocity, length),
        'max_angular_velocity': (args.max_angular_velocity, angle),
        'max_linear_acceleration': (args.max_linear_acceleration, length),
        'max_angular_acceleration': (args.max_angular_acceleration, angle),
    }
    values = {key: real('--%s (0 = default)' % key.replace('_', '-'), value,
                        error=GoalArgumentError, low=0.0) * s
              for key, (value, s) in limits.items()}
    real('--timeout [s]', args.timeout, error=GoalArgumentError, low=0.0, low_open=True)
    return dict(pose=pose, **values)


def build_goal_message(values, goal_id, stamp=None):
    """Return a ``cdpr_msgs/PoseGoal`` of :func:`goal_values` (message module imported here)."""
    from cdpr_msgs.msg import PoseGoal, SchoenfliesPose
    x, y, z, psi, theta = values['pose']
    msg = PoseGoal(goal_id=str(goal_id),
                   pose=SchoenfliesPose(x=x, y=y, z=z, psi=psi, theta=theta, phi=0.0),
                   duration=values['duration'],
                   max_linear_velocity=values['max_linear_velocity'],
                   max_angular_velocity=values['max_angular_velocity'],
                   max_linear_acceleration=values['max_linear_acceleration'],
                   max_angular_acceleration=values['max_angular_acceleration'])
    msg.header.frame_id = names.FRAME_BASE
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


def _status_names(goal_status_class):
    return {getattr(goal_status_class, key): key[len('STATUS_'):].lower()
            for key in dir(goal_status_class) if key.startswith('STATUS_')}


def _reason_names(goal_status_class):
    return {getattr(goal_status_class, key): key[len('REASON_'):].lower()
            for key in dir(goal_status_class) if key.startswith('REASON_')}


class GoalSender:
    """
    A short-lived node that publishes one goal and collects its status.

    Separated from :func:`run_goal` so that the test harness can drive it
    step by step (``spin_once``) without a real executor.
    """

    def __init__(self, node, qos_profile):
        """Create the goal publisher and the status subscription on ``node``."""
        from cdpr_msgs.msg import GoalStatus, PoseGoal
        self.node = node
        self.GoalStatus = GoalStatus
        self.statuses = []
        self.publisher = node.create_publisher(PoseGoal, names.TOPIC_POSE_GOAL,
                                               qos_profile('command'))
        node.create_subscription(GoalStatus, names.TOPIC_GOAL_STATUS, self.status_callback,
                                 qos_profile('command'))
        self.goal_id = None

    def status_callback(self, msg):
        """Keep the statuses of our goal."""
        if msg.goal_id == self.goal_id:
            self.statuses.append(msg)

    def send(self, values):
        """Publish the goal; return its id."""
        self.goal_id = 'cli_%s' % uuid.uuid4().hex[:12]
        self.publisher.publish(build_goal_message(
            values, self.goal_id, self.node.get_clock().now().to_msg()))
        return self.goal_id

    def matched(self):
        """Whether a planner subscribes to the goal topic."""
        return self.publisher.get_subscription_count() > 0

    def final_status(self):
        """Return the final status message of the goal, or None while it runs."""
        final = (self.GoalStatus.STATUS_REJECTED, self.GoalStatus.STATUS_SUCCEEDED,
                 self.GoalStatus.STATUS_ABORTED, self.GoalStatus.STATUS_CANCELED)
        for msg in self.statuses:
            if msg.status in final:
                return msg
        return None

    def describe(self, msg):
        """Return one line describing a status message."""
        status = _status_names(self.GoalStatus).get(msg.status, str(msg.status))
        reason = _reason_names(self.GoalStatus).get(msg.reason, str(msg.reason))
        text = 'goal %s: %s' % (msg.goal_id, status)
        if msg.reason != self.GoalStatus.REASON_NONE:
            text += ' (%s)' % reason
        if msg.message:
            text += ': %s' % msg.message
        return text


def run_goal(args, rclpy_module=None, spin_once=None, clock=time.monotonic):
    """
    Send the goal of ``args`` and wait for its result; return the exit status.

    ``rclpy_module`` and ``spin_once`` default to rclpy's (tests pass the harness's).
    """
    values = goal_values(args)
    if rclpy_module is None:
        try:
            import rclpy as rclpy_module
        except ImportError:
            print('cdpr goal: error: ' + NO_ROS_MESSAGE, file=sys.stderr)
            return EXIT_USAGE
    try:
        from cdpr_common import ros_graph
        import cdpr_msgs.msg  # noqa: F401 - fail early with the same message
    except ImportError:
        print('cdpr goal: error: ' + NO_ROS_MESSAGE, file=sys.stderr)
        return EXIT_USAGE
    own_context = not rclpy_module.ok()
    if own_context:
        rclpy_module.init()
    node = rclpy_module.create_node('cdpr_goal_cli_%s' % uuid.uuid4().hex[:8])
    spin = spin_once or (lambda: rclpy_module.spin_once(node, timeout_sec=0.05))
    try:
        sender = GoalSender(node, ros_graph.qos_profile)
        deadline = clock() + min(args.timeout, 5.0)
        while not sender.matched():
            if clock() > deadline:
                print('cdpr goal: no planner subscribed to %s (is the stack running?)'
                      % names.TOPIC_POSE_GOAL, file=sys.stderr)
                return EXIT_TIMEOUT
            spin()
        goal_id = sender.send(values)
        print('sent goal %s: x=%.4f y=%.4f z=%.4f m, psi=%.4f theta=%.4f rad'
              % ((goal_id,) + values['pose']))
        if args.no_wait:
            spin()
            return EXIT_SUCCEEDED
        deadline = clock() + args.timeout
        while True:
            final = sender.final_status()
            if final is not None:
                print(sender.describe(final))
                ok = final.status == sender.GoalStatus.STATUS_SUCCEEDED
                return EXIT_SUCCEEDED if ok else EXIT_FAILED
            if clock() > deadline:
                print('cdpr goal: no result within %g s' % args.timeout, file=sys.stderr)
                return EXIT_TIMEOUT
            spin()
    finally:
        node.destroy_node()
        if own_context:
            rclpy_module.try_shutdown()


def _goal_command(args):
    return run_goal(args)


def register(subparsers):
    """Add ``cdpr goal`` to the ``cdpr`` parser."""
    parser = add_parser(
        subparsers, 'goal', help='send a pose goal to the running stack and wait for the result',
        description='Publish a cdpr_msgs/PoseGoal on %s and wait for its final status on '
                    '%s. Needs ROS 2 (source it, or run inside the docker image).'
                    % (names.TOPIC_POSE_GOAL, names.TOPIC_GOAL_STATUS),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    for name, text in (('x', 'x of P [m, or mm with --mm]'), ('y', 'y of P'),
                       ('z', 'z of P'), ('psi', 'rotation psi [rad, or deg with --deg]'),
                       ('theta', 'internal angle theta')):
        parser.add_argument(name, type=finite_float, help=text)
    parser.add_argument('--duration', type=non_negative_float, default=0.0,
                        help='motion time [s]; 0 = shortest within the limits')
    parser.add_argument('--deg', action='store_true', help='angles in degrees')
    parser.add_argument('--mm', action='store_true', help='lengths in millimetres')
    parser.add_argument('--max-linear-velocity', type=non_negative_float, default=0.0,
                        help='[m/s] (mm/s with --mm), 0 = configured default')
    parser.add_argument('--max-angular-velocity', type=non_negative_float, default=0.0,
                        help='[rad/s] (deg/s with --deg), 0 = configured default')
    parser.add_argument('--max-linear-acceleration', type=non_negative_float, default=0.0,
                        help='[m/s^2] (mm/s^2 with --mm), 0 = configured default')
    parser.add_argument('--max-angular-acceleration', type=non_negative_float, default=0.0,
                        help='[rad/s^2] (deg/s^2 with --deg), 0 = configured default')
    parser.add_argument('--no-wait', action='store_true',
                        help='return once the goal is sent')
    parser.add_argument('--timeout', type=positive_float, default=60.0,
                        help='give up waiting for the result after this many seconds')
    parser.set_defaults(func=_goal_command)
