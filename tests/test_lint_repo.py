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
        head = path.read_text(encoding='utf-8').splitlines()[:14]
        if not (head and head[0].startswith('# Copyright ')
                and '# Licensed under the Apache License, Version 2.0 (the "License");' in head
                and '# limitations under the License.' in head):
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, missing
