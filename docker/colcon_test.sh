#!/usr/bin/env bash
# Build (if needed) and test the workspace with the real ROS 2 tools: the ament
# linters, the package tests and the interface generation of cdpr_msgs; then the
# system tests tests/ros/ (the stack started by `ros2 launch`, as the real-ROS stage
# of `make test` runs them), on loopback-only Cyclone DDS.
# Results land in /recordings/test_results so they survive the container.
set -e
cd "${CDPR_WS:-/cdpr_ws}"
source "/opt/ros/${ROS_DISTRO:-jazzy}/setup.bash"
colcon build --symlink-install
source install/setup.bash
export ROS_PYTHON_CHECK_FIELDS=1   # typed message fields are checked at assignment
set +e
colcon test --event-handlers console_direct+ --return-code-on-test-failure \
    --pytest-args -q "$@"
status=$?
set -e
colcon test-result --verbose --all || true
mkdir -p "${CDPR_RECORDINGS:-/recordings}/test_results"
cp -r build/*/test_results "${CDPR_RECORDINGS:-/recordings}/test_results/" 2>/dev/null || true
export RMW_IMPLEMENTATION=rmw_cyclonedds_cpp
export CYCLONEDDS_URI=file:///cdpr_src/docker/cyclonedds-localhost.xml
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-42}
set +e
(cd /cdpr_src && python3 -m pytest -p no:cacheprovider tests/ros)
system=$?
set -e
if [ ${status} = 0 ]; then status=${system}; fi
exit ${status}
