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
QoS of the whole node graph: every publisher/subscriber pair is compatible.

Also the outside tools: ``ros2 topic pub`` (default QoS) reaches the planner,
``ros2 topic echo``/``ros2 bag record`` (reliable or best effort) match every
publisher, the vendor IMU driver (best effort) reaches the IMU listener, a
late controller does not replay a stale latched trajectory, and a late planner
knows the controller's latched status at once.
"""

from cdpr_common import names, ros_graph
from cdpr_common.kinematics_conversions import duration_msg
import node_graph
import numpy as np
import pytest


def _profiles():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return {
        'default': QoSProfile(depth=10),
        'best_effort': QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT),
        'transient_local': QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL),
    }


def test_every_pair_of_the_graph_is_compatible(rosless_graph_factory):
    from rosless import qos
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        node_graph.start_stack(graph)
        graph.advance(0.02)
        assert graph.qos_events == []
        pairs = 0
        for topic in graph.topics.values():
            for publisher in topic.publishers:
                for subscription in topic.subscriptions:
                    assert qos.incompatibilities(publisher.qos_profile,
                                                 subscription.qos_profile) == [], topic.name
                    pairs += 1
        # joint states (planner), trajectory, pose and desired pose (IMU listener), IMU, ...
        assert pairs >= 5
        # No topic inside the 1 kHz loop; the joint states keep only the newest sample,
        # the control samples a second of batches for recorders, both reliably.
        for name, depth in ((names.TOPIC_JOINT_STATES, 1), (names.TOPIC_CONTROL_SAMPLES, 100)):
            for endpoint in graph.topic('/' + name).publishers:
                assert endpoint.qos_profile.depth == depth
                assert endpoint.qos_profile.reliability.name == 'RELIABLE'
        (trajectory_pub,) = graph.topic('/' + names.TOPIC_CABLE_TRAJECTORY).publishers
        assert trajectory_pub.qos_profile.durability.name == 'TRANSIENT_LOCAL'


@pytest.mark.parametrize('tool', ['default', 'best_effort'])
def test_command_line_tools_match_every_publisher(rosless_graph_factory, tool):
    from rosless import qos
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        node_graph.start_stack(graph)
        profile = _profiles()[tool]
        for topic in graph.topics.values():
            for publisher in topic.publishers:
                assert qos.incompatibilities(publisher.qos_profile, profile) == [], topic.name
        # `ros2 topic pub` publishes with the default profile: the planner hears it.
        (goal_sub,) = graph.topic('/' + names.TOPIC_POSE_GOAL).subscriptions
        assert qos.incompatibilities(_profiles()['default'], goal_sub.qos_profile) == []


def test_vendor_imu_driver_with_sensor_data_qos_reaches_the_listener(rosless_graph_factory):
    overrides = {'imu_listener': {'ros__parameters': {'ros_topic': '/openzen/data'}}}
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(overrides),
                               init=True) as graph:
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu
        listener = node_graph.node_class('imu_listener')()
        msg = Imu()
        msg.orientation.z, msg.orientation.w = 0.0, 1.0
        graph.publish_message('/openzen/data', msg, qos=qos_profile_sensor_data)
        assert graph.qos_events == []
        assert listener.monitor.unwrapper.value == pytest.approx(0.0)


def test_late_controller_ignores_a_stale_latched_trajectory(rosless_graph_factory):
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        import rclpy.node
        from cdpr_kinematics import inverse_kinematics
        from cdpr_kinematics.params import load_robot_params
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
        player = rclpy.node.Node('trajectory_player')
        # What the simulated drive's encoders read at its start pose (homed there).
        lengths = [float(v) for v in inverse_kinematics.cable_lengths(
            np.array(node_graph.START_POSE), load_robot_params())]
        old = JointTrajectory(joint_names=list(names.JOINT_NAMES))
        old.header.stamp = player.get_clock().now().to_msg()
        old.points = [JointTrajectoryPoint(
            positions=lengths, velocities=[0.0] * 8, accelerations=[0.0] * 8,
            effort=[10.0] * 8, time_from_start=duration_msg(k * 1e-3)) for k in range(3)]
        graph.publish_message('/' + names.TOPIC_CABLE_TRAJECTORY, old,
                              qos=ros_graph.qos_profile('trajectory'))
        graph.advance(3.0)   # s: older than trajectory_max_age
        controller = node_graph.node_class('controller')()
        graph.advance(0.05)
        assert controller.controller.state.name == 'HOLDING'
        assert controller.controller.trajectory is None
        assert any('ignored a trajectory' in record.message for record in graph.log)


def test_late_planner_knows_the_latched_controller_status(rosless_graph_factory):
    # The controller is in QUICK_STOP before the planner starts: the planner gets the
    # latched status at once and rejects a goal (REJECTED, nothing sent), instead of
    # accepting it and having the controller refuse its trajectory.
    with rosless_graph_factory(parameters=node_graph.shipped_parameters(), init=True) as graph:
        from cdpr_msgs.msg import GoalStatus, PoseGoal, SchoenfliesPose
        from std_srvs.srv import Trigger
        node_graph.start_stack(graph, names=('controller',))
        graph.advance(0.1)
        assert graph.call_service('/' + ros_graph.SERVICE_ESTOP, Trigger.Request()).success
        graph.advance(0.05)
        published = len(graph.messages('/' + names.TOPIC_CONTROLLER_STATUS))
        planner = node_graph.node_class('planner')()
        graph.advance(0.05)                    # joint states: the planner has a pose
        assert planner.supervisor.controller.state.name == 'QUICK_STOP'
        assert len(graph.messages('/' + names.TOPIC_CONTROLLER_STATUS)) == published
        graph.publish_message('/' + names.TOPIC_POSE_GOAL, PoseGoal(
            goal_id='late', duration=1.0,
            pose=SchoenfliesPose(x=0.02, y=0.0, z=0.0, psi=0.0, theta=1.5707963267948966)))
        final = graph.last('/' + names.TOPIC_GOAL_STATUS)
        assert (final.goal_id, final.status, final.reason) == (
            'late', GoalStatus.STATUS_REJECTED, GoalStatus.REASON_FAULT)
        assert 'QUICK_STOP' in final.message
        assert not graph.messages('/' + names.TOPIC_CABLE_TRAJECTORY)
        (status_pub,) = graph.topic('/' + names.TOPIC_CONTROLLER_STATUS).publishers
        assert status_pub.qos_profile.durability.name == 'TRANSIENT_LOCAL'
        assert status_pub.qos_profile.depth == 1
