# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Fixtures of the cross-package tests.

``rosless``: the strict ROS-less harness installed (fake rclpy, tf2_ros and
generated interface modules) with ``rclpy.init()`` already called; yields the
:class:`rosless.Graph`. ``rosless_uninitialized``: the same without
``rclpy.init()``, for tests that run a node's ``main()``.
"""

import pathlib
import sys

import pytest

TESTS_DIR = pathlib.Path(__file__).resolve().parent
if str(TESTS_DIR) not in sys.path:
    sys.path.insert(0, str(TESTS_DIR))

import rosless as rosless_harness  # noqa: E402 (needs the tests folder on sys.path first)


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
