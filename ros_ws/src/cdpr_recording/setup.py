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

"""Setup script of the ament_python package cdpr_recording."""

import os

from setuptools import find_packages, setup

package_name = 'cdpr_recording'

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
    package_data={package_name: [
        'ros_interfaces/*/msg/*.msg', 'ros_interfaces/*/srv/*.srv',
        'ros_interfaces/*/action/*.action']},
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='CDPR maintainers',
    maintainer_email='cdpr-maintainers@example.org',
    description='MCAP recordings, reports and the calibration command of the CDPR.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
