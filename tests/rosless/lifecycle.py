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
``rclpy.lifecycle`` of the harness: the managed-node state machine as a table.

States and transitions are lifecycle_msgs/State and Transition's. A transition
the current state does not offer raises :class:`LifecycleTransitionError`
(rclpy raises RCLError). As in rclpy, an exception inside a transition
callback counts as ERROR (then ``on_error`` runs); the harness also stores it
in ``graph.callback_errors`` and logs it, so a test can see it.
"""

import collections
import enum
import traceback

from . import runtime
from .node import Node
from .node import Publisher


class State(enum.IntEnum):
    """lifecycle_msgs/State ids."""

    PRIMARY_STATE_UNKNOWN = 0
    PRIMARY_STATE_UNCONFIGURED = 1
    PRIMARY_STATE_INACTIVE = 2
    PRIMARY_STATE_ACTIVE = 3
    PRIMARY_STATE_FINALIZED = 4
    TRANSITION_STATE_CONFIGURING = 10
    TRANSITION_STATE_CLEANINGUP = 11
    TRANSITION_STATE_SHUTTINGDOWN = 12
    TRANSITION_STATE_ACTIVATING = 13
    TRANSITION_STATE_DEACTIVATING = 14
    TRANSITION_STATE_ERRORPROCESSING = 15


class Transition(enum.IntEnum):
    """lifecycle_msgs/Transition ids of the public transitions."""

    TRANSITION_CONFIGURE = 1
    TRANSITION_CLEANUP = 2
    TRANSITION_ACTIVATE = 3
    TRANSITION_DEACTIVATE = 4
    TRANSITION_UNCONFIGURED_SHUTDOWN = 5
    TRANSITION_INACTIVE_SHUTDOWN = 6
    TRANSITION_ACTIVE_SHUTDOWN = 7


class TransitionCallbackReturn(enum.IntEnum):
    """Return codes of the transition callbacks (TRANSITION_CALLBACK_*)."""

    SUCCESS = 97
    FAILURE = 98
    ERROR = 99


LABELS = {
    State.PRIMARY_STATE_UNKNOWN: 'unknown', State.PRIMARY_STATE_UNCONFIGURED: 'unconfigured',
    State.PRIMARY_STATE_INACTIVE: 'inactive', State.PRIMARY_STATE_ACTIVE: 'active',
    State.PRIMARY_STATE_FINALIZED: 'finalized',
    State.TRANSITION_STATE_CONFIGURING: 'configuring',
    State.TRANSITION_STATE_CLEANINGUP: 'cleaningup',
    State.TRANSITION_STATE_SHUTTINGDOWN: 'shuttingdown',
    State.TRANSITION_STATE_ACTIVATING: 'activating',
    State.TRANSITION_STATE_DEACTIVATING: 'deactivating',
    State.TRANSITION_STATE_ERRORPROCESSING: 'errorprocessing',
}

Step = collections.namedtuple('Step', 'callback intermediate on_success on_failure')

_S = State
#: (primary state, transition) -> callback, intermediate state, state on SUCCESS / FAILURE.
TRANSITIONS = {
    (_S.PRIMARY_STATE_UNCONFIGURED, Transition.TRANSITION_CONFIGURE): Step(
        'on_configure', _S.TRANSITION_STATE_CONFIGURING, _S.PRIMARY_STATE_INACTIVE,
        _S.PRIMARY_STATE_UNCONFIGURED),
    (_S.PRIMARY_STATE_INACTIVE, Transition.TRANSITION_CLEANUP): Step(
        'on_cleanup', _S.TRANSITION_STATE_CLEANINGUP, _S.PRIMARY_STATE_UNCONFIGURED,
        _S.PRIMARY_STATE_INACTIVE),
    (_S.PRIMARY_STATE_INACTIVE, Transition.TRANSITION_ACTIVATE): Step(
        'on_activate', _S.TRANSITION_STATE_ACTIVATING, _S.PRIMARY_STATE_ACTIVE,
        _S.PRIMARY_STATE_INACTIVE),
    (_S.PRIMARY_STATE_ACTIVE, Transition.TRANSITION_DEACTIVATE): Step(
        'on_deactivate', _S.TRANSITION_STATE_DEACTIVATING, _S.PRIMARY_STATE_INACTIVE,
        _S.PRIMARY_STATE_ACTIVE),
    (_S.PRIMARY_STATE_UNCONFIGURED, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN): Step(
        'on_shutdown', _S.TRANSITION_STATE_SHUTTINGDOWN, _S.PRIMARY_STATE_FINALIZED,
        _S.PRIMARY_STATE_FINALIZED),
    (_S.PRIMARY_STATE_INACTIVE, Transition.TRANSITION_INACTIVE_SHUTDOWN): Step(
        'on_shutdown', _S.TRANSITION_STATE_SHUTTINGDOWN, _S.PRIMARY_STATE_FINALIZED,
        _S.PRIMARY_STATE_FINALIZED),
    (_S.PRIMARY_STATE_ACTIVE, Transition.TRANSITION_ACTIVE_SHUTDOWN): Step(
        'on_shutdown', _S.TRANSITION_STATE_SHUTTINGDOWN, _S.PRIMARY_STATE_FINALIZED,
        _S.PRIMARY_STATE_FINALIZED),
}

#: on_error result -> next state.
ERROR_OUTCOME = {
    TransitionCallbackReturn.SUCCESS: _S.PRIMARY_STATE_UNCONFIGURED,
    TransitionCallbackReturn.FAILURE: _S.PRIMARY_STATE_FINALIZED,
    TransitionCallbackReturn.ERROR: _S.PRIMARY_STATE_FINALIZED,
}


class LifecycleTransitionError(RuntimeError):
    """The transition is not available from the current state."""


class LifecycleState:
    """State passed to the callbacks (``state_id``, ``label``)."""

    def __init__(self, state_id):
        self.state_id = int(state_id)
        self.label = LABELS[State(state_id)]

    def __repr__(self):
        """Show id and label."""
        return 'LifecycleState(%s, %d)' % (self.label, self.state_id)


class LifecyclePublisher(Publisher):
    """Publisher that drops messages (with a log line) unless activated."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._enabled = False
        self.dropped_inactive = 0

    def on_activate(self, state):
        """Enable publishing."""
        self._enabled = True
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state):
        """Disable publishing."""
        self._enabled = False
        return TransitionCallbackReturn.SUCCESS

    @property
    def is_activated(self):
        """Whether publishing is enabled."""
        return self._enabled

    def publish(self, msg):
        """Publish when activated, else log and drop (as rclpy's LifecyclePublisher)."""
        if not self._enabled:
            self.dropped_inactive += 1
            self.node.get_logger().warning(
                "Trying to publish message on the topic '%s', but the publisher is not "
                'activated' % self.topic_name, once=True)
            return
        super().publish(msg)


class LifecycleNode(Node):
    """``rclpy.lifecycle.LifecycleNode`` of the harness."""

    def __init__(self, node_name, *, enable_communication_interface=True, **kwargs):
        super().__init__(node_name, **kwargs)
        self._lifecycle_state = State.PRIMARY_STATE_UNCONFIGURED
        self._managed_entities = []
        if enable_communication_interface:
            factory = runtime.graph().factory
            self.create_service(factory.service_class('lifecycle_msgs/srv/ChangeState'),
                                '~/change_state', self._change_state_callback)
            self.create_service(factory.service_class('lifecycle_msgs/srv/GetState'),
                                '~/get_state', self._get_state_callback)

    @property
    def lifecycle_state(self):
        """Return the current lifecycle State (harness inspection helper)."""
        return self._lifecycle_state

    def add_managed_entity(self, entity):
        """Activate/deactivate ``entity`` with the node."""
        self._managed_entities.append(entity)

    def create_lifecycle_publisher(self, *args, **kwargs):
        """Create a LifecyclePublisher managed by the node."""
        self._alive()
        for key in ('callback_group', 'qos_overriding_options', 'publisher_class'):
            kwargs.pop(key, None)
        publisher = LifecyclePublisher(self, *args, **kwargs)
        self.publishers.append(publisher)
        self.add_managed_entity(publisher)
        return publisher

    def on_configure(self, state):
        """Return SUCCESS (the default)."""
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state):
        """Return SUCCESS (the default)."""
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state):
        """Return SUCCESS (the default)."""
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state):
        """Return SUCCESS (the default: back to unconfigured)."""
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):
        """Activate the managed entities (the default)."""
        for entity in self._managed_entities:
            entity.on_activate(state)
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state):
        """Deactivate the managed entities (the default)."""
        for entity in self._managed_entities:
            entity.on_deactivate(state)
        return TransitionCallbackReturn.SUCCESS

    def _call(self, name, state):
        try:
            result = getattr(self, name)(LifecycleState(state))
        except Exception as error:  # noqa: B902 (rclpy maps any callback exception to ERROR)
            graph = runtime.graph()
            graph.callback_errors.append(error)
            graph.record_log('ERROR', self.get_logger().name, '%s raised: %s' % (
                name, ''.join(traceback.format_exception(error))))
            return TransitionCallbackReturn.ERROR
        if result not in tuple(TransitionCallbackReturn):
            raise TypeError('%s must return a TransitionCallbackReturn, returned %r'
                            % (name, result))
        return TransitionCallbackReturn(result)

    def _trigger(self, transition):
        key = (self._lifecycle_state, transition)
        if key not in TRANSITIONS:
            raise LifecycleTransitionError(
                'transition %s is not available in state %s'
                % (transition.name, LABELS[self._lifecycle_state]))
        step = TRANSITIONS[key]
        previous = self._lifecycle_state
        self._lifecycle_state = step.intermediate
        result = self._call(step.callback, previous)
        if result == TransitionCallbackReturn.SUCCESS:
            self._lifecycle_state = step.on_success
        elif result == TransitionCallbackReturn.FAILURE:
            self._lifecycle_state = step.on_failure
        else:
            self._lifecycle_state = State.TRANSITION_STATE_ERRORPROCESSING
            self._lifecycle_state = ERROR_OUTCOME[self._call('on_error', previous)]
        return result

    def trigger_configure(self):
        """Run configure."""
        return self._trigger(Transition.TRANSITION_CONFIGURE)

    def trigger_cleanup(self):
        """Run cleanup."""
        return self._trigger(Transition.TRANSITION_CLEANUP)

    def trigger_activate(self):
        """Run activate."""
        return self._trigger(Transition.TRANSITION_ACTIVATE)

    def trigger_deactivate(self):
        """Run deactivate."""
        return self._trigger(Transition.TRANSITION_DEACTIVATE)

    def trigger_shutdown(self):
        """Run the shutdown transition of the current primary state."""
        transition = {
            State.PRIMARY_STATE_UNCONFIGURED: Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
            State.PRIMARY_STATE_INACTIVE: Transition.TRANSITION_INACTIVE_SHUTDOWN,
            State.PRIMARY_STATE_ACTIVE: Transition.TRANSITION_ACTIVE_SHUTDOWN,
        }.get(self._lifecycle_state)
        if transition is None:
            raise LifecycleTransitionError('shutdown is not available in state %s'
                                           % LABELS[self._lifecycle_state])
        return self._trigger(transition)

    def _change_state_callback(self, request, response):
        try:
            transition = Transition(request.transition.id)
            result = self._trigger(transition)
        except (ValueError, LifecycleTransitionError) as error:
            self.get_logger().warning('change_state refused: %s' % error)
            response.success = False
            return response
        response.success = result == TransitionCallbackReturn.SUCCESS
        return response

    def _get_state_callback(self, request, response):
        response.current_state.id = int(self._lifecycle_state)
        response.current_state.label = LABELS[self._lifecycle_state]
        return response
