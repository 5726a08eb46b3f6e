# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0

"""ament_pep257 over the package (ROS convention)."""

from ament_pep257.main import main
import pytest


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found code style errors / warnings'
