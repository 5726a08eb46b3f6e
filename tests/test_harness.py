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
The ROS-less harness catches what rclpy (ROS_PYTHON_CHECK_FIELDS=1) would.

Each test provokes one mistake a node shell could make and checks that the
harness refuses it the way rclpy does, plus the positive cases (delivery,
deterministic timers, service and action round trips) that show the double
does not refuse too much.
"""

import array
import sys

import numpy as np
import pytest
import rosless as harness


# ------------------------------------------------------------------ messages
def test_int_into_float64_is_caught_at_assignment_and_in_constructor(rosless):
    from cdpr_msgs.msg import SchoenfliesPose
    pose = SchoenfliesPose()
    with pytest.raises(AssertionError, match='SchoenfliesPose.x must be of type float'):
        pose.x = 1
    with pytest.raises(harness.FieldCheckError, match='int given'):
        SchoenfliesPose(psi=0)
    pose.x = 1.0
    assert pose.x == 1.0


def test_numpy_scalar_into_float64_is_caught(rosless):
    from cdpr_msgs.msg import SchoenfliesPose
    value = np.float64(0.25)
    assert isinstance(value, float)  # why rclpy lets it through; the harness is stricter
    with pytest.raises(harness.FieldCheckError, match='float64 given, convert with float'):
        SchoenfliesPose(theta=value)
    assert SchoenfliesPose(theta=float(value)).theta == 0.25


def test_numpy_array_into_float64_sequence_is_caught(rosless):
    from sensor_msgs.msg import JointState
    with pytest.raises(harness.FieldCheckError, match=r'tolist\(\)'):
        JointState(position=np.zeros(8))
    state = JointState(position=np.zeros(8).tolist())
    assert isinstance(state.position, array.array) and state.position.typecode == 'd'


def test_fixed_array_length_and_dtype_are_checked(rosless):
    from cdpr_msgs.msg import CableTensions
    tensions = CableTensions()
    with pytest.raises(harness.FieldCheckError, match='exactly 8 elements'):
        tensions.actuated = [0.0] * 7
    with pytest.raises(harness.FieldCheckError, match=r'shape \(8,\)'):
        tensions.actuated = np.zeros(12)
    with pytest.raises(harness.FieldCheckError, match='dtype float64'):
        tensions.actuated = np.zeros(8, dtype=np.float32)
    with pytest.raises(harness.FieldCheckError, match=r'actuated\[3\] must be of type float'):
        tensions.actuated = [0.0, 0.0, 0.0, 1, 0.0, 0.0, 0.0, 0.0]
    actuated = np.linspace(-1.0, 1.0, 8)
    tensions.actuated = actuated
    np.testing.assert_array_equal(tensions.actuated, actuated)
    with pytest.raises(harness.FieldCheckError, match='exactly 12 elements'):
        CableTensions(physical=[0.0] * 8)


def test_integer_range_and_strings_and_bytes_are_checked(rosless):
    from cdpr_msgs.msg import ControlSamples, GoalStatus
    from diagnostic_msgs.msg import DiagnosticStatus
    with pytest.raises(harness.FieldCheckError, match=r'\[0, 255\]'):
        GoalStatus(status=256)
    with pytest.raises(harness.FieldCheckError, match='uint64'):
        ControlSamples(first_cycle=-1)
    with pytest.raises(harness.FieldCheckError, match='of type int'):
        ControlSamples(first_cycle=np.uint64(3))
    with pytest.raises(harness.FieldCheckError, match='of type str'):
        GoalStatus(goal_id=7)
    with pytest.raises(harness.FieldCheckError, match='bytes of length 1'):
        DiagnosticStatus(level=2)
    assert DiagnosticStatus(level=DiagnosticStatus.ERROR).level == b'\x02'


def test_wrong_nested_type_is_caught(rosless):
    from builtin_interfaces.msg import Time
    from cdpr_msgs.msg import SchoenfliesPoseStamped
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray
    with pytest.raises(harness.FieldCheckError, match='must be of type std_msgs/Header'):
        SchoenfliesPoseStamped(header=Time())
    with pytest.raises(harness.FieldCheckError, match=r'markers\[1\] must be of type'):
        MarkerArray(markers=[Marker(), Point()])


def test_unknown_field_is_caught(rosless):
    from cdpr_msgs.msg import CableTensions
    tensions = CableTensions()
    with pytest.raises(AttributeError):
        tensions.tension = [0.0] * 8
    with pytest.raises(AssertionError, match='Invalid arguments .* tension'):
        CableTensions(tension=[0.0] * 8)


def test_publish_rechecks_fields_mutated_after_assignment(rosless):
    import rclpy.node
    from sensor_msgs.msg import JointState
    node = rclpy.node.Node('talker')
    publisher = node.create_publisher(JointState, 'cdpr/joint_states', 10)
    state = JointState(name=['cable_1'], position=[1.0])
    state.name.append(2)  # a list: no setter runs
    with pytest.raises(harness.FieldCheckError, match=r'JointState.name\[1\]'):
        publisher.publish(state)
    assert rosless.messages('/cdpr/joint_states') == []


def test_publishing_another_type_or_mixing_types_on_a_topic_is_caught(rosless):
    import rclpy.node
    from cdpr_msgs.msg import CableTensions
    from sensor_msgs.msg import JointState
    node = rclpy.node.Node('talker')
    publisher = node.create_publisher(JointState, 'cdpr/joint_states', 10)
    with pytest.raises(TypeError, match='Expected sensor_msgs/msg/JointState'):
        publisher.publish(CableTensions())
    with pytest.raises(harness.TopicTypeError, match='has type sensor_msgs/msg/JointState'):
        node.create_subscription(CableTensions, '/cdpr/joint_states', lambda m: None, 10)


def test_subscribers_receive_copies_in_order(rosless):
    import rclpy.node
    from cdpr_msgs.msg import CableTensions
    talker = rclpy.node.Node('talker')
    listener = rclpy.node.Node('listener', namespace='/cdpr')
    received = []
    listener.create_subscription(CableTensions, 'cable_tensions', received.append, 10)
    publisher = talker.create_publisher(CableTensions, 'cdpr/cable_tensions', 10)
    tensions = CableTensions()
    for sequence in range(3):
        tensions.actuated[0] = float(sequence)
        tensions.physical[0] = float(sequence)
        publisher.publish(tensions)
    assert received == []  # callbacks run when the graph spins, not inside publish
    rosless.spin_once()
    assert [m.actuated[0] for m in received] == [0.0, 1.0, 2.0]  # copies, not the same object
    assert [m.physical[0] for m in received] == [0.0, 1.0, 2.0]


# ----------------------------------------------------------------------- QoS
def test_best_effort_publisher_and_reliable_subscription_do_not_connect(rosless):
    import rclpy.node
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu
    node = rclpy.node.Node('imu')
    publisher = node.create_publisher(Imu, 'cdpr/imu', qos_profile_sensor_data)
    reliable, best_effort = [], []
    node.create_subscription(Imu, 'cdpr/imu', reliable.append, 10)
    node.create_subscription(Imu, 'cdpr/imu', best_effort.append, qos_profile_sensor_data)
    publisher.publish(Imu())
    rosless.spin_once()
    assert reliable == [] and len(best_effort) == 1
    assert [(e.topic, e.policies) for e in rosless.qos_events] == [
        ('/cdpr/imu', ('RELIABILITY',))]


def test_volatile_publisher_and_transient_local_subscription_do_not_connect(rosless):
    import rclpy.node
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from trajectory_msgs.msg import JointTrajectory
    node = rclpy.node.Node('planner')
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    volatile_publisher = node.create_publisher(JointTrajectory, 'volatile', 10)
    got = []
    node.create_subscription(JointTrajectory, 'volatile', got.append, latched)
    volatile_publisher.publish(JointTrajectory())
    rosless.spin_once()
    assert got == []
    assert rosless.qos_events[-1].policies == ('DURABILITY',)
    # Transient local on both sides: a late subscriber still gets the last message.
    latched_publisher = node.create_publisher(JointTrajectory, 'latched', latched)
    latched_publisher.publish(JointTrajectory(joint_names=['cable_1']))
    late = []
    node.create_subscription(JointTrajectory, 'latched', late.append, latched)
    rosless.spin_once()
    assert [list(m.joint_names) for m in late] == [['cable_1']]


def test_keep_last_depth_bounds_the_queue(rosless):
    import rclpy.node
    from std_msgs.msg import Float64
    node = rclpy.node.Node('n')
    publisher = node.create_publisher(Float64, 'x', 10)
    got = []
    subscription = node.create_subscription(Float64, 'x', got.append, 3)
    for k in range(5):
        publisher.publish(Float64(data=float(k)))
    rosless.spin_once()
    assert [m.data for m in got] == [2.0, 3.0, 4.0] and subscription.dropped == 2


# ---------------------------------------------------------------- parameters
def _descriptor(lo, hi):
    from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
    return ParameterDescriptor(description='gain',
                               floating_point_range=[FloatingPointRange(from_value=lo,
                                                                        to_value=hi)])


def test_int_override_against_double_default_raises(rosless_graph_factory, tmp_path):
    params_file = tmp_path / 'controller.yaml'
    params_file.write_text('/**:\n  ros__parameters:\n    kp: 1\n    ki: 2.5\n')
    with rosless_graph_factory(parameters=params_file, init=True):
        import rclpy.node
        from rclpy.exceptions import InvalidParameterTypeException
        node = rclpy.node.Node('controller')
        assert node.declare_parameter('ki', 0.0).value == 2.5
        with pytest.raises(InvalidParameterTypeException, match="kp.*expecting type 'DOUBLE'"):
            node.declare_parameter('kp', 0.5)


def test_out_of_range_parameter_is_rejected(rosless_graph_factory):
    overrides = {'/cdpr/controller': {'ros__parameters': {'rate': 5000.0}}}
    with rosless_graph_factory(parameters=overrides, init=True):
        import rclpy.node
        from rclpy.exceptions import InvalidParameterValueException
        from rclpy.parameter import Parameter
        node = rclpy.node.Node('controller', namespace='/cdpr')
        with pytest.raises(InvalidParameterValueException, match='out of range'):
            node.declare_parameter('rate', 1000.0, _descriptor(1.0, 2000.0))
        other = rclpy.node.Node('other')  # the override names /cdpr/controller only
        assert other.declare_parameter('rate', 1000.0, _descriptor(1.0, 2000.0)).value == 1000.0
        result, = other.set_parameters([Parameter('rate', value=2500.0)])
        assert not result.successful and 'out of range' in result.reason
        assert other.get_parameter('rate').value == 1000.0
        result, = other.set_parameters([Parameter('rate', value=2)])
        assert not result.successful and 'Wrong parameter type' in result.reason
        result, = other.set_parameters([Parameter('rate', value=500.0)])
        assert result.successful and other.get_parameter('rate').value == 500.0


def test_parameter_rules_follow_rclpy(rosless):
    import rclpy.node
    from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
    from rclpy.exceptions import (ParameterAlreadyDeclaredException,
                                  ParameterNotDeclaredException)
    from rclpy.parameter import Parameter
    node = rclpy.node.Node('n', cli_args=['--ros-args', '-p', 'gains:=[1.0, 2.0]'])
    gains = node.declare_parameter('gains', [0.0, 0.0]).value
    assert isinstance(gains, array.array) and list(gains) == [1.0, 2.0]
    assert Parameter.Type.from_parameter_value([]) == Parameter.Type.BYTE_ARRAY
    with pytest.raises(ParameterAlreadyDeclaredException):
        node.declare_parameter('gains', [0.0])
    with pytest.raises(ParameterNotDeclaredException):
        node.get_parameter('undeclared')
    node.declare_parameter('frame', 'cdpr_base', ParameterDescriptor(read_only=True))
    result, = node.set_parameters([Parameter('frame', value='other')])
    assert not result.successful and 'read-only' in result.reason
    node.declare_parameter('kp', 10.0)
    node.add_on_set_parameters_callback(
        lambda ps: SetParametersResult(successful=all(p.value >= 0.0 for p in ps),
                                       reason='kp must be >= 0'))
    result, = node.set_parameters([Parameter('kp', value=-1.0)])
    assert not result.successful and result.reason == 'kp must be >= 0'


# ---------------------------------------------------------------- time/timers
def test_timers_fire_deterministically_in_time_order(rosless):
    import rclpy.node
    node = rclpy.node.Node('clocked')
    calls = []
    clock = node.get_clock()
    node.create_timer(0.001, lambda: calls.append(('fast', clock.now().nanoseconds)))
    node.create_timer(0.004, lambda: calls.append(('slow', clock.now().nanoseconds)))
    start = clock.now().nanoseconds
    rosless.advance(0.010)
    fast = [t - start for name, t in calls if name == 'fast']
    slow = [t - start for name, t in calls if name == 'slow']
    assert fast == [k * 1000000 for k in range(1, 11)]
    assert slow == [4000000, 8000000]
    # At a common due time the timer created first fires first.
    assert calls.index(('fast', start + 4000000)) < calls.index(('slow', start + 4000000))
    assert clock.now().nanoseconds - start == 10000000
    stamp = clock.now().to_msg()
    assert (stamp.sec, stamp.nanosec) == divmod(clock.now().nanoseconds, 1000000000)
    with pytest.raises(ValueError, match='dt >= 0'):
        rosless.advance(-0.001)


def test_canceled_timer_does_not_fire(rosless):
    import rclpy.node
    node = rclpy.node.Node('n')
    calls = []
    timer = node.create_timer(0.01, lambda: calls.append(1))
    rosless.advance(0.025)
    timer.cancel()
    rosless.advance(0.1)
    assert calls == [1, 1]
    with pytest.raises(ValueError, match='> 0 s'):
        node.create_timer(0.0, lambda: None)


# ---------------------------------------------------------- services/actions
def test_service_round_trip(rosless):
    import rclpy.node
    from std_srvs.srv import SetBool, Trigger
    node = rclpy.node.Node('drive')
    state = {'enabled': False}

    def enable(request, response):
        state['enabled'] = request.data
        response.success = True
        response.message = 'enabled' if request.data else 'disabled'
        return response

    node.create_service(SetBool, 'enable', enable)
    client = rclpy.node.Node('client').create_client(SetBool, '/enable')
    assert client.wait_for_service(timeout_sec=1.0)
    future = client.call_async(SetBool.Request(data=True))
    assert not future.done()
    rosless.spin_once()
    assert future.result().success and future.result().message == 'enabled'
    assert state['enabled']
    assert rosless.call_service('/enable', SetBool.Request(data=False)).message == 'disabled'
    with pytest.raises(TypeError, match='Request must be of type'):
        client.call_async(Trigger.Request())


def test_action_round_trip_with_feedback_cancel_and_reject(rosless):
    import rclpy.node
    from cdpr_msgs.action import MoveToPose
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.task import Future
    node = rclpy.node.Node('planner')
    motions = []

    def goal_callback(goal):
        return GoalResponse.ACCEPT if goal.duration >= 0.0 else GoalResponse.REJECT

    async def execute(goal_handle):
        done = Future()
        motions.append((goal_handle, done))
        return await done

    def tick():  # the node's timer drives the motion, as a control loop would
        for goal_handle, done in list(motions):
            if done.done():
                continue
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                done.set_result(MoveToPose.Result(success=False, message='canceled'))
                continue
            progress = min(1.0, goal_handle.feedback and goal_handle.feedback[-1]
                           .feedback.progress + 0.25 or 0.25)
            goal_handle.publish_feedback(MoveToPose.Feedback(progress=progress))
            if progress >= 1.0:
                goal_handle.succeed()
                done.set_result(MoveToPose.Result(success=True))

    ActionServer(node, MoveToPose, 'cdpr/move_to_pose', execute,
                 goal_callback=goal_callback, cancel_callback=lambda h: CancelResponse.ACCEPT)
    node.create_timer(0.1, tick)
    feedback = []
    handle = rosless.send_goal('/cdpr/move_to_pose', MoveToPose.Goal(duration=1.0),
                               feedback_callback=feedback.append)
    assert handle.accepted
    result_future = handle.get_result_async()
    rosless.run_until(result_future.done, timeout=2.0)
    response = result_future.result()
    assert response.result.success and response.status == 4  # STATUS_SUCCEEDED
    assert [f.feedback.progress for f in feedback] == [0.25, 0.5, 0.75, 1.0]

    second = rosless.send_goal('/cdpr/move_to_pose', MoveToPose.Goal(duration=2.0))
    rosless.advance(0.1)
    cancel = second.cancel_goal_async()
    rosless.run_until(cancel.done, timeout=1.0)
    assert cancel.result().return_code == 0
    rosless.run_until(second.get_result_async().done, timeout=1.0)
    assert second.get_result_async().result().status == 5  # STATUS_CANCELED

    rejected = rosless.send_goal('/cdpr/move_to_pose', MoveToPose.Goal(duration=-1.0))
    assert not rejected.accepted


def test_invalid_goal_transition_raises(rosless):
    import rclpy.node
    from cdpr_msgs.action import MoveToPose
    from rclpy.action import ActionServer

    def execute(goal_handle):
        goal_handle.canceled()  # no cancel was requested: invalid
        return MoveToPose.Result()

    ActionServer(rclpy.node.Node('n'), MoveToPose, 'move', execute)
    with pytest.raises(RuntimeError, match='CANCELED from STATUS_EXECUTING is invalid'):
        rosless.send_goal('/move', MoveToPose.Goal())


# -------------------------------------------------------------- lifecycle etc.
def test_lifecycle_publisher_publishes_only_when_active(rosless):
    from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
    from std_msgs.msg import Float64

    class Bridge(LifecycleNode):
        """A managed node with one lifecycle publisher."""

        def __init__(self):
            super().__init__('bridge')
            self.publisher = self.create_lifecycle_publisher(Float64, 'out', 10)

        def on_configure(self, state):
            return TransitionCallbackReturn.SUCCESS

    node = Bridge()
    node.publisher.publish(Float64(data=1.0))
    with pytest.raises(RuntimeError, match='ACTIVATE is not available in state unconfigured'):
        node.trigger_activate()
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    node.publisher.publish(Float64(data=2.0))
    assert [m.data for m in rosless.messages('/out')] == [2.0]
    from lifecycle_msgs.srv import GetState
    assert rosless.call_service('/bridge/get_state', GetState.Request()).current_state.label \
        == 'active'


def test_spin_runs_the_budget_then_interrupts_and_uninstall_restores_modules(
        rosless_graph_factory):
    assert 'rclpy' not in sys.modules
    with rosless_graph_factory() as graph:
        import rclpy
        import rclpy.node
        rclpy.init()
        with pytest.raises(RuntimeError, match='only be called once'):
            rclpy.init()
        node = rclpy.node.Node('n')
        ticks = []
        node.create_timer(0.1, lambda: ticks.append(1))
        graph.spin_budget = 0.5
        with pytest.raises(KeyboardInterrupt):
            rclpy.spin(node)
        assert len(ticks) == 5
        rclpy.try_shutdown()
        assert not rclpy.ok()
    assert 'rclpy' not in sys.modules and 'sensor_msgs.msg' not in sys.modules


def test_every_bundled_type_generates_a_valid_default_message(rosless):
    for full_name in rosless.factory.library.available():
        package, kind, name = full_name.split('/')
        if kind == 'msg':
            harness.check_message(rosless.factory.message_class(full_name)())
        elif kind == 'srv':
            service = rosless.factory.service_class(full_name)
            harness.check_message(service.Request())
            harness.check_message(service.Response())
        else:
            action = rosless.factory.action_class(full_name)
            for part in (action.Goal, action.Result, action.Feedback):
                harness.check_message(part())


def test_params_file_node_patterns_and_cli_arguments(rosless_graph_factory, tmp_path):
    params_file = tmp_path / 'stack.yaml'
    params_file.write_text(
        '/**:\n  ros__parameters:\n    rate: 100.0\n'
        '/**/controller:\n  ros__parameters:\n    kp: 2.0\n'
        '/cdpr/planner:\n  ros__parameters:\n    limits:\n      v_max: 0.5\n')
    with rosless_graph_factory(init=True):
        import rclpy.node
        controller = rclpy.node.Node(
            'controller', namespace='/cdpr',
            cli_args=['--ros-args', '--params-file', str(params_file), '-p', 'rate:=500.0'])
        assert controller.declare_parameter('rate', 1.0).value == 500.0  # -p wins
        assert controller.declare_parameter('kp', 1.0).value == 2.0
        planner = rclpy.node.Node('planner', namespace='/cdpr',
                                  cli_args=['--ros-args', '--params-file', str(params_file)])
        assert planner.declare_parameter('limits.v_max', 1.0).value == 0.5  # nested keys
        assert planner.declare_parameter('kp', 1.0).value == 1.0  # not /**/controller
        remapped = rclpy.node.Node('x', cli_args=['--ros-args', '-r', '__node:=renamed',
                                                  '-r', 'out:=/elsewhere'])
        assert remapped.get_fully_qualified_name() == '/renamed'
        from std_msgs.msg import Float64
        assert remapped.create_publisher(Float64, 'out', 1).topic_name == '/elsewhere'
        with pytest.raises(ValueError, match='invalid'):
            remapped.create_publisher(Float64, 'bad//name', 1)


def test_external_shutdown_path_of_a_main_function(rosless_uninitialized):
    import rclpy
    import rclpy.node
    from rclpy.executors import ExternalShutdownException
    rosless_uninitialized.spin_interrupt = ExternalShutdownException
    destroyed = []

    def main():  # the Jazzy shape of every node's main()
        rclpy.init()
        node = rclpy.node.Node('main_node')
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
            destroyed.append(node.destroyed)
            rclpy.try_shutdown()
        return 0

    assert main() == 0 and destroyed == [True] and not rclpy.ok()
    assert rosless_uninitialized.nodes == []
