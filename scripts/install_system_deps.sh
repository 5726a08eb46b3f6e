#!/usr/bin/env bash
# Debian packages the test suite uses: the real ROS 2 IDL tools (python3-rosidl)
# to parse the interface files, and python3-empy, which rosidl_adapter's
# .msg -> .idl conversion needs but Debian's package does not pull in. They
# install for Debian's /usr/bin/python3.
# Where apt-get is not available (or we are not root), say so: the interface
# tests then skip with that reason in the summary.
set -u
if /usr/bin/python3 -c 'import rosidl_parser, rosidl_adapter, em' 2>/dev/null; then
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install_system_deps: apt-get not available; rosidl interface tests will skip" >&2
    exit 0
fi
if [ "$(id -u)" != 0 ]; then
    SUDO="sudo -n"
else
    SUDO=""
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null && \
    $SUDO apt-get install -y -qq --no-install-recommends python3-rosidl python3-empy >/dev/null || {
    echo "install_system_deps: apt-get install python3-rosidl failed; rosidl interface tests will skip" >&2
    exit 0
}
