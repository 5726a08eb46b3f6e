# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""The ament linters over the code outside the packages: tests/, benchmarks/, conftest.py."""

import os
import pathlib

from ament_flake8.main import main_with_errors
from ament_pep257.main import main as pep257_main
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PATHS = ['tests', 'benchmarks', 'conftest.py']


@pytest.fixture
def repo_root():
    old = os.getcwd()
    os.chdir(ROOT)
    try:
        yield ROOT
    finally:
        os.chdir(old)


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8_outside_the_packages(repo_root):
    rc, errors = main_with_errors(argv=PATHS)
    assert rc == 0, 'Found %d code style errors / warnings:\n%s' % (
        len(errors), '\n'.join(errors))


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257_outside_the_packages(repo_root):
    assert pep257_main(argv=PATHS) == 0, 'Found code style errors / warnings'


@pytest.mark.copyright
@pytest.mark.linter
def test_every_python_file_outside_the_packages_has_the_licence_header():
    missing = []
    for path in [ROOT / 'conftest.py', *sorted((ROOT / 'tests').rglob('*.py')),
                 *sorted((ROOT / 'benchmarks').rglob('*.py'))]:
        head = path.read_text(encoding='utf-8').splitlines()[:3]
        if not (head and head[0].startswith('# Copyright ')
                and any('SPDX-License-Identifier: Apache-2.0' in line for line in head)):
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, missing
