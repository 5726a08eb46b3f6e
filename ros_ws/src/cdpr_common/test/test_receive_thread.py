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
The receive thread without rclpy's wait-set API: plain subscriptions, no thread.

The API is taken away explicitly, so that this runs the same with and without ROS
(with real rclpy the thread itself runs in the system tests, tests/ros/).
"""

from cdpr_common import receive_thread
from cdpr_common.receive_thread import ReceiveThread


class _Node:
    """What the receive thread needs of a node: create_subscription."""

    def __init__(self):
        self.subscriptions = []

    def create_subscription(self, msg_type, topic, callback, qos_profile, **kwargs):
        self.subscriptions.append((msg_type, topic, callback, qos_profile, kwargs))
        return len(self.subscriptions)


def test_without_wait_sets_the_subscriptions_are_the_executors(monkeypatch):
    monkeypatch.setattr(receive_thread, '_wait_set_api', lambda: None)
    node = _Node()
    receiver = ReceiveThread(node, 'test')
    assert not receiver.threaded
    assert receiver.create_subscription(int, 'topic', print, 10) == 1
    assert node.subscriptions == [(int, 'topic', print, 10, {})]   # no callback group
    receiver.start()
    receiver.stop()                       # nothing started, nothing to stop
