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
``rclpy.action`` of the harness: ActionServer, ActionClient and goal handles.

The goal state machine is action_msgs/GoalStatus's (accepted -> executing ->
canceling -> succeeded/aborted/canceled), as a table: an invalid transition
raises :class:`GoalStateError` like rcl_action does. Execute callbacks run on
the test's thread: a plain function must return the Result; a long motion is
an ``async def`` execute callback awaiting an rclpy Future (completed, say, by
the node's control timer), which works the same way with real rclpy.
"""

import enum
import inspect

from . import runtime
from .graph import type_name_of
from .messages import check_message
from .task import Future


class GoalResponse(enum.Enum):
    """Answer of a goal callback."""

    REJECT = 1
    ACCEPT = 2


class CancelResponse(enum.Enum):
    """Answer of a cancel callback."""

    REJECT = 1
    ACCEPT = 2


class GoalStatus(enum.IntEnum):
    """action_msgs/GoalStatus codes."""

    STATUS_UNKNOWN = 0
    STATUS_ACCEPTED = 1
    STATUS_EXECUTING = 2
    STATUS_CANCELING = 3
    STATUS_SUCCEEDED = 4
    STATUS_CANCELED = 5
    STATUS_ABORTED = 6


class GoalEvent(enum.IntEnum):
    """rcl_action goal events."""

    EXECUTE = 0
    CANCEL_GOAL = 1
    SUCCEED = 2
    ABORT = 3
    CANCELED = 4


#: (state, event) -> next state; anything else is an invalid transition.
GOAL_TRANSITIONS = {
    (GoalStatus.STATUS_ACCEPTED, GoalEvent.EXECUTE): GoalStatus.STATUS_EXECUTING,
    (GoalStatus.STATUS_ACCEPTED, GoalEvent.CANCEL_GOAL): GoalStatus.STATUS_CANCELING,
    (GoalStatus.STATUS_EXECUTING, GoalEvent.CANCEL_GOAL): GoalStatus.STATUS_CANCELING,
    (GoalStatus.STATUS_EXECUTING, GoalEvent.SUCCEED): GoalStatus.STATUS_SUCCEEDED,
    (GoalStatus.STATUS_EXECUTING, GoalEvent.ABORT): GoalStatus.STATUS_ABORTED,
    (GoalStatus.STATUS_CANCELING, GoalEvent.SUCCEED): GoalStatus.STATUS_SUCCEEDED,
    (GoalStatus.STATUS_CANCELING, GoalEvent.ABORT): GoalStatus.STATUS_ABORTED,
    (GoalStatus.STATUS_CANCELING, GoalEvent.CANCELED): GoalStatus.STATUS_CANCELED,
}

TERMINAL = (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_CANCELED, GoalStatus.STATUS_ABORTED)


class GoalStateError(RuntimeError):
    """Invalid goal state transition (rclpy raises RCLError)."""


class _Task:
    """Drive a coroutine: resume it whenever the Future it awaits completes."""

    def __init__(self, coroutine, on_done):
        self.coroutine = coroutine
        self.on_done = on_done

    def step(self, _future=None):
        try:
            awaited = self.coroutine.send(None)
        except StopIteration as stop:
            self.on_done(stop.value)
            return
        if not isinstance(awaited, Future):
            raise runtime.HarnessLimitation(
                'an async callback awaited %r; the harness resumes coroutines only on '
                'rclpy Futures' % (awaited,))
        awaited.add_done_callback(lambda _f: runtime.graph().schedule(self.step))


def run_callback(callback, args, on_done):
    """Call ``callback(*args)``; if it is a coroutine, drive it as a task."""
    result = callback(*args)
    if inspect.iscoroutine(result):
        _Task(result, on_done).step()
    else:
        on_done(result)


def _new_goal_id():
    cls = runtime.message_class('unique_identifier_msgs/msg/UUID')
    number = runtime.graph().next_sequence() + 1
    return cls(uuid=list(number.to_bytes(16, 'big')))


class ServerGoalHandle:
    """Server side of one goal (``rclpy.action.server.ServerGoalHandle``)."""

    def __init__(self, server, goal_id, request):
        self._server = server
        self.goal_id = goal_id
        self.request = request
        self._status = GoalStatus.STATUS_ACCEPTED
        self.feedback = []
        self.result_future = Future()

    @property
    def status(self):
        """Return the current GoalStatus code (int)."""
        return int(self._status)

    @property
    def is_active(self):
        """Whether the goal is not in a terminal state."""
        return self._status not in TERMINAL

    @property
    def is_cancel_requested(self):
        """Whether a cancel request was accepted."""
        return self._status == GoalStatus.STATUS_CANCELING

    def _update(self, event):
        key = (self._status, event)
        if key not in GOAL_TRANSITIONS:
            raise GoalStateError('goal state transition %s from %s is invalid'
                                 % (event.name, self._status.name))
        self._status = GOAL_TRANSITIONS[key]

    def execute(self, execute_callback=None):
        """Start executing (``handle_accepted_callback`` calls this)."""
        if self._status == GoalStatus.STATUS_ACCEPTED:
            self._update(GoalEvent.EXECUTE)
        self._server.start_execution(self, execute_callback)

    def publish_feedback(self, feedback):
        """Publish a Feedback message of this action (type and fields checked)."""
        action = self._server.srv_type
        if isinstance(feedback, action.FeedbackMessage):
            feedback = feedback.feedback
        if not isinstance(feedback, action.Feedback):
            raise TypeError('Expected %s_Feedback, got %s' % (
                type_name_of(action), type(feedback).__name__))
        if not self.is_active:
            raise GoalStateError('feedback on a goal in a terminal state')
        check_message(feedback)
        message = action.FeedbackMessage(goal_id=self.goal_id, feedback=feedback.copy())
        self.feedback.append(message)
        self._server.deliver_feedback(self, message)

    def succeed(self):
        """Mark the goal succeeded."""
        self._update(GoalEvent.SUCCEED)

    def abort(self):
        """Mark the goal aborted."""
        self._update(GoalEvent.ABORT)

    def canceled(self):
        """Mark the goal as canceled; needs an accepted cancel request first."""
        self._update(GoalEvent.CANCELED)

    def destroy(self):
        """Nothing to release."""


def _default_goal_callback(goal_request):
    return GoalResponse.ACCEPT


def _default_cancel_callback(goal_handle):
    return CancelResponse.REJECT


def _default_handle_accepted_callback(goal_handle):
    goal_handle.execute()


class ActionServer:
    """``rclpy.action.ActionServer`` of the harness."""

    def __init__(self, node, action_type, action_name, execute_callback, *,
                 callback_group=None, goal_callback=_default_goal_callback,
                 handle_accepted_callback=_default_handle_accepted_callback,
                 cancel_callback=_default_cancel_callback, goal_service_qos_profile=None,
                 result_service_qos_profile=None, cancel_service_qos_profile=None,
                 feedback_pub_qos_profile=None, status_pub_qos_profile=None,
                 result_timeout=900):
        if getattr(action_type, '_kind', None) != 'action':
            raise TypeError('%r is not a generated action class' % (action_type,))
        if not callable(execute_callback):
            raise TypeError('execute_callback must be callable')
        self.node = node
        self.node_name = node.get_fully_qualified_name()
        self.srv_type = action_type
        self.name = node.resolve_service_name(action_name)
        self.execute_callback = execute_callback
        self.goal_callback = goal_callback
        self.handle_accepted_callback = handle_accepted_callback
        self.cancel_callback = cancel_callback
        self.goal_handles = []
        self._clients = {}
        graph = runtime.graph()
        graph.register_named(graph.action_servers, 'action', self)
        node.action_servers.append(self)

    def register_execute_callback(self, execute_callback):
        """Replace the execute callback."""
        self.execute_callback = execute_callback

    def handle_goal(self, goal, client_handle_future, feedback_callback):
        """Run the goal callback; on ACCEPT create the handle and start it."""
        response = self.goal_callback(goal.copy())
        if response not in (GoalResponse.ACCEPT, GoalResponse.REJECT):
            raise TypeError('goal_callback must return a GoalResponse, returned %r'
                            % (response,))
        goal_id = _new_goal_id()
        stamp = self.node.get_clock().now().to_msg()
        client_handle = ClientGoalHandle(self, goal_id, stamp,
                                         response == GoalResponse.ACCEPT)
        if response == GoalResponse.REJECT:
            client_handle_future.set_result(client_handle)
            return
        handle = ServerGoalHandle(self, goal_id, goal.copy())
        self.goal_handles.append(handle)
        self._clients[bytes(goal_id.uuid)] = (client_handle, feedback_callback)
        client_handle.server_handle = handle
        client_handle_future.set_result(client_handle)
        self.handle_accepted_callback(handle)

    def start_execution(self, handle, execute_callback=None):
        """Run the execute callback (coroutines are resumed by the graph)."""
        callback = execute_callback or self.execute_callback
        run_callback(callback, (handle,), lambda result: self._finish(handle, result))

    def _finish(self, handle, result):
        action = self.srv_type
        if not isinstance(result, action.Result):
            raise TypeError('execute callback of %s must return %s_Result, returned %r'
                            % (self.name, type_name_of(action), result))
        check_message(result)
        if handle.is_active:
            self.node.get_logger().warning(
                'Goal state not set, assuming aborted. Goal ID: %s' % bytes(handle.goal_id.uuid))
            handle.abort()
        response = action.GetResultResponse(status=handle.status, result=result.copy())
        handle.result_future.set_result(response)

    def deliver_feedback(self, handle, message):
        """Schedule the client's feedback callback."""
        _, callback = self._clients.get(bytes(handle.goal_id.uuid), (None, None))
        if callback is not None:
            runtime.graph().schedule(callback, message.copy())

    def handle_cancel(self, handle, future):
        """Run the cancel callback; answer with an action_msgs/CancelGoal response."""
        cls = runtime.graph().factory.service_class('action_msgs/srv/CancelGoal').Response
        info_cls = runtime.message_class('action_msgs/msg/GoalInfo')
        if not handle.is_active:
            future.set_result(cls(return_code=cls.ERROR_GOAL_TERMINATED))
            return
        answer = self.cancel_callback(handle)
        if answer not in (CancelResponse.ACCEPT, CancelResponse.REJECT):
            raise TypeError('cancel_callback must return a CancelResponse, returned %r'
                            % (answer,))
        if answer == CancelResponse.REJECT:
            future.set_result(cls(return_code=cls.ERROR_REJECTED))
            return
        if handle.status != GoalStatus.STATUS_CANCELING:
            handle._update(GoalEvent.CANCEL_GOAL)
        future.set_result(cls(return_code=cls.ERROR_NONE, goals_canceling=[
            info_cls(goal_id=handle.goal_id)]))

    def destroy(self):
        """Unregister the server."""
        graph = runtime.graph()
        if graph.action_servers.get(self.name) is self:
            del graph.action_servers[self.name]


class ClientGoalHandle:
    """Client side of one goal (``rclpy.action.client.ClientGoalHandle``)."""

    def __init__(self, server, goal_id, stamp, accepted):
        self._server = server
        self.goal_id = goal_id
        self.stamp = stamp
        self.accepted = accepted
        self.server_handle = None

    @property
    def status(self):
        """Return the goal status code as the server sees it."""
        if self.server_handle is None:
            return int(GoalStatus.STATUS_UNKNOWN)
        return self.server_handle.status

    def get_result_async(self):
        """Return a Future of the result response (``.status``, ``.result``)."""
        if not self.accepted:
            raise RuntimeError('the goal was rejected; it has no result')
        return self.server_handle.result_future

    def cancel_goal_async(self):
        """Request cancellation; return a Future of the CancelGoal response."""
        future = Future()
        runtime.graph().schedule(self._server.handle_cancel, self.server_handle, future)
        return future

    def get_result(self):
        """Drive the graph until the result arrives; return the response."""
        future = self.get_result_async()
        runtime.graph().run_until(future.done)
        return future.result()


class ActionClient:
    """``rclpy.action.ActionClient`` of the harness."""

    def __init__(self, node, action_type, action_name, *, callback_group=None, **qos):
        if getattr(action_type, '_kind', None) != 'action':
            raise TypeError('%r is not a generated action class' % (action_type,))
        self.node = node
        self.srv_type = action_type
        self.name = node.resolve_service_name(action_name)
        node.action_clients.append(self)

    def _server(self):
        server = runtime.graph().action_servers.get(self.name)
        if server is not None and server.srv_type is not self.srv_type:
            raise TypeError('action %s has type %s, the client %s' % (
                self.name, type_name_of(server.srv_type), type_name_of(self.srv_type)))
        return server

    def server_is_ready(self):
        """Whether a server of this name exists."""
        return self._server() is not None

    def wait_for_server(self, timeout_sec=None):
        """Return whether the server exists (never blocks)."""
        return self.server_is_ready()

    def send_goal_async(self, goal, feedback_callback=None, goal_uuid=None):
        """Send ``goal``; return a Future of the ClientGoalHandle."""
        if not isinstance(goal, self.srv_type.Goal):
            raise TypeError('Expected %s_Goal, got %s' % (
                type_name_of(self.srv_type), type(goal).__name__))
        check_message(goal)
        server = self._server()
        if server is None:
            raise runtime.HarnessLimitation('no action server %s: the goal would wait forever'
                                            % self.name)
        future = Future()
        runtime.graph().schedule(server.handle_goal, goal.copy(), future, feedback_callback)
        return future

    def send_goal(self, goal, feedback_callback=None, goal_uuid=None):
        """Send a goal and wait for its result response."""
        future = self.send_goal_async(goal, feedback_callback)
        runtime.graph().run_until(future.done)
        handle = future.result()
        if not handle.accepted:
            return None
        return handle.get_result()

    def destroy(self):
        """Nothing to release."""
