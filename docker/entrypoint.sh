#!/usr/bin/env bash
# Entry point of the CDPR image: source ROS 2 and the workspace, then run the
# command (default: the launch file; `colcon-test` runs the package tests).
set -e
source "/opt/ros/${ROS_DISTRO:-jazzy}/setup.bash"
source "${CDPR_WS:-/cdpr_ws}/install/setup.bash"
if [ "${1:-}" = "colcon-test" ]; then
    shift
    exec /cdpr_colcon_test.sh "$@"
fi
exec "$@"
