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
Root pytest configuration.

The ament linter tests of each package (test_flake8.py, test_pep257.py,
test_copyright.py) lint the current directory, as ``colcon test`` runs them
from the package folder; do the same here.
"""

import os
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parent / 'ros_ws' / 'src'


@pytest.fixture(autouse=True)
def _package_cwd(request):
    path = pathlib.Path(str(request.node.fspath)).resolve()
    if request.node.get_closest_marker('linter') is None or SRC not in path.parents:
        yield
        return
    package_dir = path.parent.parent
    old = os.getcwd()
    os.chdir(package_dir)
    try:
        yield
    finally:
        os.chdir(old)
