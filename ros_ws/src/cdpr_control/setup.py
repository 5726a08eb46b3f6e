# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0

"""Setup script of the ament_python package cdpr_control."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'cdpr_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        (os.path.join('share', package_name), ['package.xml']),
        (os.path.join('share', package_name, 'config'),
         glob(package_name + '/config/*.yaml')),
    ],
    package_data={package_name: [
        'config/*.yaml', 'ros_interfaces/*/msg/*.msg', 'ros_interfaces/*/srv/*.srv',
        'ros_interfaces/*/action/*.action']},
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='CDPR maintainers',
    maintainer_email='cdpr-maintainers@example.org',
    description='1 kHz joint-space control and simulated robot of the Schoenflies CDPR.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'controller_node = cdpr_control.controller_node:main',
        ],
    },
)
