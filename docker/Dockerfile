# Image of the Schoenflies CDPR stack for the industrial PC (and for CI machines
# with Docker): the official ROS 2 Jazzy base (Ubuntu 24.04 "noble"), every
# dependency, the workspace built with colcon.
#
#   docker build -f docker/Dockerfile -t cdpr:jazzy .        (from the repository root)
#
# Not built on the development machines (no Docker engine there).
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    ROS_DISTRO=jazzy \
    RMW_IMPLEMENTATION=rmw_cyclonedds_cpp \
    CDPR_WS=/cdpr_ws \
    CDPR_RECORDINGS=/recordings \
    PYTHONUNBUFFERED=1

# ROS packages the nodes, the launch file and the recorder use, plus CAN tools.
# rviz2 is installed so that `rviz:=true` works on a PC with a display
# (X11 forwarding, see compose.yaml); the stack itself runs headless.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
    python3-pip \
    python3-colcon-common-extensions \
    python3-rosdep \
    python3-numpy \
    python3-scipy \
    python3-yaml \
    python3-matplotlib \
    python3-can \
    python3-serial \
    python3-pytest \
    can-utils \
    iproute2 \
    ros-jazzy-launch-ros \
    ros-jazzy-rmw-cyclonedds-cpp \
    ros-jazzy-ros2bag \
    ros-jazzy-rosbag2-storage-mcap \
    ros-jazzy-tf2-ros \
    ros-jazzy-sensor-msgs \
    ros-jazzy-trajectory-msgs \
    ros-jazzy-diagnostic-msgs \
    ros-jazzy-visualization-msgs \
    ros-jazzy-std-srvs \
    ros-jazzy-lifecycle-msgs \
    ros-jazzy-ament-lint-auto \
    ros-jazzy-ament-flake8 \
    ros-jazzy-ament-pep257 \
    ros-jazzy-ament-copyright \
    ros-jazzy-rviz2 \
 && rm -rf /var/lib/apt/lists/*

# Python packages rosdep has no key for on noble, and numba (noble's apt
# build may predate the Python 3.12 support of numba 0.59): from PyPI. pip
# keeps noble's numpy 1.26, which numba accepts. Ubuntu 24.04 marks the system
# Python as externally managed (PEP 668), hence the flag.
RUN python3 -m pip install --no-cache-dir --break-system-packages \
    'canopen>=2.2,<3' 'mcap>=1.1,<2' 'mcap-ros2-support>=0.5,<1' 'numba>=0.59,<1'

WORKDIR ${CDPR_WS}
COPY ros_ws/src ${CDPR_WS}/src
# The system tests of the real-ROS stage (tests/ros, run by `docker compose run test`)
# and what they import (tests/, pytest.ini, conftest.py), and the loopback DDS
# configuration they insist on.
COPY tests /cdpr_src/tests
COPY pytest.ini conftest.py /cdpr_src/
COPY docker/cyclonedds-localhost.xml /cdpr_src/docker/cyclonedds-localhost.xml

# Remaining system dependencies from the package.xml files; keys rosdep cannot
# resolve on noble were installed by pip above.
RUN apt-get update \
 && (rosdep update --rosdistro ${ROS_DISTRO} || true) \
 && rosdep install --from-paths src --ignore-src -y --rosdistro ${ROS_DISTRO} \
    --skip-keys "python3-canopen python3-mcap python3-mcap-ros2-support python3-numba" \
 && rm -rf /var/lib/apt/lists/*

RUN source /opt/ros/${ROS_DISTRO}/setup.bash \
 && colcon build --symlink-install --event-handlers console_direct+ \
 && source install/setup.bash \
 && python3 -c 'from cdpr_kinematics.params import load_robot_params; \
from cdpr_kinematics.kernel_warmup import warm_up_kernels; \
from cdpr_control.controller import JointSpaceController; \
from cdpr_control.controller_config import load_controller_config; \
from cdpr_simulation.simulated_robot import SimulatedRobot; \
p = load_robot_params(); warm_up_kernels(p); \
JointSpaceController(p, load_controller_config()); SimulatedRobot(p)'

COPY docker/entrypoint.sh /cdpr_entrypoint.sh
COPY docker/colcon_test.sh /cdpr_colcon_test.sh
RUN chmod +x /cdpr_entrypoint.sh /cdpr_colcon_test.sh && mkdir -p ${CDPR_RECORDINGS} \
 && ln -s ${CDPR_WS}/install/cdpr_bringup/lib/cdpr_bringup/cdpr /usr/local/bin/cdpr \
 && echo "source /opt/ros/${ROS_DISTRO}/setup.bash && source ${CDPR_WS}/install/setup.bash" \
    >> /root/.bashrc

ENTRYPOINT ["/cdpr_entrypoint.sh"]
CMD ["ros2", "launch", "cdpr_bringup", "cdpr.launch.py", "sim:=auto"]
