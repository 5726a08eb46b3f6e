# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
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
