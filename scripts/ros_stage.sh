#!/usr/bin/env bash
# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
#
# The real-ROS stage of the test suite (`make test-ros`; `make test` runs it after
# the ROS-less suite):
#
#   1. install ROS 2 Jazzy from ../shared/ros2 (its install.sh, idempotent);
#   2. create / update the venv .venv-ros from Debian's /usr/bin/python3 with
#      --system-site-packages (rclpy and the message packages come from there),
#      pip only when the requirement files or the pip arguments changed;
#   3. source ../shared/ros2/env.sh (Cyclone DDS on loopback only: the NETWORK RULE
#      of these machines) and put the venv first on PATH (CMake's FindPython and
#      colcon must use its python, or rosidl fails with "No module named em");
#   4. colcon build of ros_ws (build/, install/, log/ inside ros_ws/);
#   5. warm the numba kernels of the installed packages (compiled once per build,
#      cached beside the installed sources), so that tests and the stack start fast;
#      colcon test of ros_ws, colcon test-result --verbose (a failure fails the stage);
#   6. the system tests tests/ros/ (real `ros2 launch` of the stack) with the venv's
#      pytest and the workspace sourced.
#
# Without ../shared/ros2 the stage FAILS: it never passes silently. The only opt-out
# is CDPR_SKIP_ROS=1, which says loudly that the stage was skipped on request.
# Extra arguments go to the pytest of step 6 (e.g. `-k lifecycle -x`).
# `ros_stage.sh --bench [args]` (`make bench-ros`) does steps 1-5, then runs
# benchmarks/bench_ros.py with the arguments instead of the tests.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
stage_start=$SECONDS

say() { echo "ros_stage: $*"; }
banner() {
    echo "=================================================================================="
    echo "ros_stage: $*"
    echo "=================================================================================="
}
step() { say "[$((SECONDS - stage_start)) s] $*"; }

if [[ ${CDPR_SKIP_ROS:-} == 1 ]]; then
    banner "SKIPPED ON REQUEST (CDPR_SKIP_ROS=1): the real-ROS stage (colcon build/test of
ros_stage: ros_ws and the system tests tests/ros/) did NOT run. Nothing of ROS 2 was tested."
    exit 0
fi

ros2_dir=$(dirname "$repo")/shared/ros2
if [[ ! -f $ros2_dir/install.sh || ! -f $ros2_dir/env.sh ]]; then
    banner "FAILED: no ROS 2 Jazzy installation source at $ros2_dir
ros_stage: (expected install.sh and env.sh there, beside this repository: ../shared/ros2).
ros_stage: The real-ROS stage cannot run without it, and it does not pass silently.
ros_stage: Provide ../shared/ros2, or skip the stage explicitly with CDPR_SKIP_ROS=1." >&2
    exit 1
fi

# ------------------------------------------------------------------ 1. ROS 2 Jazzy
step "installing ROS 2 Jazzy ($ros2_dir/install.sh)"
bash "$ros2_dir/install.sh"

# ----------------------------------------------------------------- 2. .venv-ros
venv=$repo/.venv-ros
pip_args=(-r requirements.txt -r requirements-test.txt 'coverage>=7.2,<8' colcon-common-extensions)
if [[ -f $venv/pyvenv.cfg ]] && ! { grep -qx 'include-system-site-packages = true' "$venv/pyvenv.cfg" \
        && grep -qx 'home = /usr/bin' "$venv/pyvenv.cfg"; }; then
    say "$venv is not a --system-site-packages venv of /usr/bin/python3: recreating it"
    rm -rf "$venv"
fi
if [[ ! -x $venv/bin/python ]]; then
    step "creating $venv from /usr/bin/python3 (--system-site-packages)"
    /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
key=$( { cat requirements.txt requirements-test.txt; printf '%s\n' "${pip_args[@]}"; } | sha256sum | cut -c1-16)
stamp=$venv/.ros-stage-$key
if [[ ! -f $stamp ]]; then
    step "installing the Python dependencies into $venv"
    "$venv/bin/python" -m pip install -q "${pip_args[@]}"
    rm -f "$venv"/.ros-stage-*
    touch "$stamp"
else
    say "$venv is up to date (stamp ${stamp##*/})"
fi

# ------------------------------------------------------------ 3. ROS environment
# setup.bash reads unset variables: not under nounset.
set +u
# shellcheck disable=SC1091
source "$ros2_dir/env.sh"
set -u
export PATH=$venv/bin:$PATH
case ${CYCLONEDDS_URI:-} in
    *cyclonedds-localhost.xml) ;;
    *) say "FAILED: env.sh did not point CYCLONEDDS_URI at the loopback config" >&2; exit 1 ;;
esac

# A ROS_DOMAIN_ID of our own (1..100) for colcon test and the warm-up: one that no
# running process uses (the system tests pick theirs the same way, in their conftest).
pick_domain() {
    local used d i
    used=" $(cat /proc/[0-9]*/environ 2>/dev/null | tr '\0' '\n' | sed -n 's/^ROS_DOMAIN_ID=//p' | sort -u | tr '\n' ' ') "
    d=$(( $$ % 100 + 1 ))
    for ((i = 0; i < 100; i++)); do
        [[ $used == *" $d "* ]] || { echo "$d"; return; }
        d=$(( d % 100 + 1 ))
    done
    echo $(( $$ % 100 + 1 ))
}
export ROS_DOMAIN_ID=$(pick_domain)
# Jazzy's launch_testing / launch_testing_ros pytest plugins declare py.path hook
# arguments that pytest 9 no longer has (PluginValidationError at load); no test of
# the repository uses them (tests/ros starts the stack with ros2 launch itself).
export PYTEST_ADDOPTS="-p no:launch_testing -p no:launch_ros${PYTEST_ADDOPTS:+ $PYTEST_ADDOPTS}"
say "ROS_DOMAIN_ID=$ROS_DOMAIN_ID, CYCLONEDDS_URI=$CYCLONEDDS_URI, python $(command -v python3)"

cleanup() {
    # The CLI calls of the tests use --no-daemon, but stop a daemon of our domain if any.
    timeout 20 ros2 daemon stop >/dev/null 2>&1 || true
}
trap cleanup EXIT

# --------------------------------------------------------- 4. colcon build / test
cd "$repo/ros_ws"
step "colcon build (ros_ws)"
colcon build --event-handlers console_cohesion- summary+
# As docker/colcon_test.sh: the package tests run in the sourced workspace (some import
# other packages of it), with typed message fields checked at assignment. They are
# pytest (ament_python) and need the venv's packages: colcon runs them with the
# interpreter it runs on, the venv's. ament_xmllint is excluded: it fetches the
# package.xml schema from the network. The launch_testing plugins: see PYTEST_ADDOPTS.
set +u
# shellcheck disable=SC1091
source install/setup.bash
set -u
# Before colcon test: the package tests and the stack then load the cached kernels
# instead of compiling them in every process.
step "warming the numba kernels of the installed packages"
python3 -c 'import time
start = time.monotonic()
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.kernel_warmup import warm_up_kernels
from cdpr_control.controller import JointSpaceController
from cdpr_control.controller_config import load_controller_config
from cdpr_simulation.simulated_robot import SimulatedRobot
params = load_robot_params()
warm_up_kernels(params)                                  # planner, FK, workspace check
JointSpaceController(params, load_controller_config())   # the loop: controller kernel
SimulatedRobot(params)                                   # the loop: plant kernel
print("ros_stage: kernels ready in %.1f s" % (time.monotonic() - start))'
if [[ ${1:-} == --bench ]]; then
    shift
    cd "$repo"
    step "benchmarks/bench_ros.py $*"
    exec python3 benchmarks/bench_ros.py "$@"
fi
step "colcon test (ros_ws)"
# The packages' tests do not need each other's results: with drop_test_deps colcon
# runs two of them at once (2 cores) instead of one after the other.
set +e
COLCON_FEATURE_FLAGS=drop_test_deps ROS_PYTHON_CHECK_FIELDS=1 \
    colcon test --parallel-workers 2 --event-handlers console_direct- summary+ \
    --return-code-on-test-failure --ctest-args -E xmllint \
    --pytest-args -p no:launch_testing -p no:launch_ros
test_status=$?
set -e
step "colcon test-result --verbose"
set +e
colcon test-result --verbose
result_status=$?
set -e
# A failure here fails the stage, after the system tests have run too (both reports).
failed=()
if [[ $test_status != 0 || $result_status != 0 ]]; then
    say "colcon test of ros_ws FAILED (colcon test exit $test_status, test-result exit $result_status)" >&2
    failed+=("colcon test of ros_ws (see colcon test-result above)")
fi

# -------------------------------------------------------------- 6. system tests
cd "$repo"
step "system tests tests/ros/ (real ros2 launch of the stack)"
# Every wait in the tests is bounded; this bounds the whole run as well (SIGINT: pytest
# tears the stacks down; SIGKILL a minute later).
set +e
timeout -s INT -k 60 "${CDPR_ROS_TEST_TIMEOUT:-1200}" \
    python3 -m pytest -p no:cacheprovider tests/ros "$@"
pytest_status=$?
if [[ $pytest_status == 124 ]]; then
    say "the system tests took longer than ${CDPR_ROS_TEST_TIMEOUT:-1200} s: interrupted" >&2
fi
set -e
if [[ $pytest_status != 0 ]]; then
    failed+=("system tests tests/ros/ (pytest exit $pytest_status)")
fi
if (( ${#failed[@]} )); then
    banner "FAILED after $((SECONDS - stage_start)) s: $(printf '%s; ' "${failed[@]}")" >&2
    exit 1
fi
banner "passed: colcon build, colcon test and the system tests in $((SECONDS - stage_start)) s"
