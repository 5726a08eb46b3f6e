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

"""Setup script of the ament_python package cdpr_hw_can."""

import os

from setuptools import find_packages, setup

package_name = 'cdpr_hw_can'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        (os.path.join('share', package_name), ['package.xml']),
    ],
    # The shipped files are package data only (one installed copy: the one the
    # library reads; the launch file finds it beside the module, not in share/).
    package_data={package_name: ['config/*.yaml', 'config/*.eds']},
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='CDPR maintainers',
    maintainer_email='cdpr-maintainers@example.org',
    description='CiA 402 drive bridge, simulated CAN drives and IMU listener of the CDPR.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'imu_listener_node = cdpr_hw_can.imu_listener_node:main',
        ],
        # Hardware backend of the controller process (cdpr_control.hardware_plugins): its
        # node runs inside `ros2 run cdpr_control controller_node`, next to the real-time
        # loop that reads and writes it every cycle.
        'cdpr_control.hardware': [
            'can = cdpr_hw_can.drive_bridge_node:DriveBridgeNode',
        ],
        # python-can interface of the in-process simulated drives (loopback_bus).
        'can.interface': [
            'cdpr_loopback = cdpr_hw_can.loopback_bus:LoopbackBus',
        ],
    },
)
