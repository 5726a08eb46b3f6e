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
Fixtures of the cross-package tests.

``rosless``: the strict ROS-less harness installed (fake rclpy, tf2_ros and
generated interface modules) with ``rclpy.init()`` already called; yields the
:class:`rosless.Graph`. ``rosless_uninitialized``: the same without
``rclpy.init()``, for tests that run a node's ``main()``.
"""

import pathlib
import signal
import sys

import pytest

TESTS_DIR = pathlib.Path(__file__).resolve().parent
if str(TESTS_DIR) not in sys.path:
    sys.path.insert(0, str(TESTS_DIR))

import rosless as rosless_harness  # noqa: E402 (needs the tests folder on sys.path first)


@pytest.fixture(autouse=True)
def _signal_handlers():
    """Restore SIGINT/SIGTERM after a test that ran a node's ``main`` in this process."""
    saved = {number: signal.getsignal(number) for number in (signal.SIGINT, signal.SIGTERM)}
    yield
    for number, handler in saved.items():
        signal.signal(number, handler)


@pytest.fixture
def rosless_graph_factory():
    """Give the harness installer ``rosless.install``, to pass parameters or options."""
    return rosless_harness.install


@pytest.fixture
def rosless():
    """Yield the harness graph with rclpy initialised."""
    with rosless_harness.install(init=True) as graph:
        yield graph


@pytest.fixture
def rosless_uninitialized():
    """Yield the harness graph without rclpy.init() (for node ``main()`` tests)."""
    with rosless_harness.install(init=False) as graph:
        yield graph
