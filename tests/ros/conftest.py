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
Fixtures of the system tests under real ROS 2 (``make test-ros``).

- ``ros_environment`` (autouse, session): refuses to run anything of ROS unless
  ``CYCLONEDDS_URI`` points at the loopback configuration of
  ``../shared/ros2/env.sh`` (the NETWORK RULE) and ROS 2 with the workspace is
  sourced; every test then fails with the reason (never a skip). In addition,
  ``rclpy.init()`` in this process refuses without that configuration.
- ``launch_stack``: a factory for the module-scoped stack fixtures of the test
  modules: ``setsid ros2 launch cdpr_bringup cdpr.launch.py <args>`` on a fresh
  ROS_DOMAIN_ID, its output in ``<tmp>/<module>.launch.log``, ready when the nodes
  are listed, ``/cdpr/pose`` is published and the controller reports HOLDING on
  /diagnostics (per module); on teardown SIGINT to the process group, a bounded
  wait, SIGKILL of leftovers, ``ros2 daemon stop``.
- ``calibration_file``: the homing calibration file of a module's CAN stacks.

A failing test gets the tail of its stack's launch output in its report.
"""

import pathlib
import signal
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import ros_stack  # noqa: E402 (needs this folder on sys.path first)

# A background job of a non-interactive shell starts with SIGINT ignored, and an
# ignored signal stays ignored across exec: ros2 launch would then never see the
# SIGINT of the teardown. The default handler here gives the children SIG_DFL.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ros_stack.install_rclpy_guard()


@pytest.fixture(scope='session', autouse=True)
def ros_environment():
    """Fail (never skip) every system test where ROS must not or cannot run."""
    try:
        ros_stack.check_ros_environment()
    except ros_stack.RosEnvironmentError as error:
        pytest.fail('tests/ros: %s' % error, pytrace=False)
    ros_stack.install_rclpy_guard()


@pytest.fixture(scope='module')
def launch_stack(request, tmp_path_factory, ros_environment):
    """
    Return ``start(args, nodes, pose=True, state='HOLDING', name=None)`` -> Stack.

    Every stack started through it is stopped at the end of the module (SIGINT to
    its process group, then SIGKILL of leftovers) and the daemon of its domain stopped.
    """
    stacks = []
    module = request.module.__name__.rsplit('.', 1)[-1]
    work = tmp_path_factory.mktemp(module)

    def start(args, nodes, pose=True, state='HOLDING', name=None, timeout=180.0):
        stack = ros_stack.Stack(args, work, name or module)
        stacks.append(stack)
        request.node.cdpr_stacks = stacks
        stack.start()
        stack.wait_ready(nodes, timeout=timeout, pose=pose, state=state)
        return stack

    start.work_dir = work
    yield start
    for stack in stacks:
        stack.close()


@pytest.fixture(scope='module')
def calibration_file(launch_stack):
    """Return the homing calibration file of the module's CAN stacks (in its work folder)."""
    return pathlib.Path(launch_stack.work_dir) / 'calibration' / 'can_calibration.json'


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Attach the tail of the module's launch output to a failing test's report."""
    outcome = yield
    report = outcome.get_result()
    if report.passed or report.skipped:
        return
    for stack in getattr(item.getparent(pytest.Module), 'cdpr_stacks', ()):
        report.sections.append(('launch output of %s (ROS_DOMAIN_ID=%d, %s)'
                                % (stack.name, stack.domain_id, stack.log_path),
                                stack.tail(80)))
