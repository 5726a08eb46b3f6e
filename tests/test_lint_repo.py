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
The ament linters outside the packages, and the proof that each checks each file once.

Which linter run covers what (each stage runs each linter once per file):

- the ROS-less suite (``pytest --ignore=tests/ros``): every ament_python package's
  ``test/test_flake8.py``, ``test_pep257.py`` and ``test_copyright.py``, in the package
  folder (the root conftest.py changes to it), over ``PATHS = ['.']`` of the module,
  the package's tests included; and this file over what no package covers:
  ``tests/``, ``benchmarks/`` and ``conftest.py``;
- the real-ROS stage (``colcon test``): the same package tests again, in the package
  folder, as a ROS maintainer expects them (ament_copyright proper there; it skips
  a package-level setup.py by design). cdpr_msgs (ament_cmake, no Python) has
  ``ament_lint_auto``.

:func:`test_each_linter_checks_each_python_file_exactly_once` expands every run's
paths by the linters' own rule and asserts that each tracked .py is checked once by
each linter: a new top-level folder of Python code, or a package without its lint
tests, fails it, and so does an overlap (``['.', 'test']`` checked ``test/`` twice).
"""

import ast
import collections
import os
import pathlib
import subprocess

from ament_flake8.main import main_with_errors
from ament_pep257.main import main as pep257_main
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
#: Checked here, relative to the repository root: what no package's lint tests cover.
PATHS = ['tests', 'benchmarks', 'conftest.py']
#: The linters, the lint test of each ament_python package that runs it.
LINTERS = {'flake8': 'test_flake8.py', 'pep257': 'test_pep257.py',
           'copyright': 'test_copyright.py'}
#: Generated trees of a checkout: never tracked, never linted.
GENERATED = ('runs', 'ros_ws/build', 'ros_ws/install', 'ros_ws/log')


def python_files(base, paths):
    """
    Return the .py files that a linter run in ``base`` over ``paths`` checks.

    The rule of ament_flake8, ament_pep257 and ament_copyright: a file is taken as
    given, a folder is walked, without folders whose name starts with '.' or '_'
    and below an AMENT_IGNORE. One entry per path *as given* (a file reached from
    two of the paths counts twice, as ament_pep257 checks it twice).
    """
    found = []
    for path in paths:
        start = pathlib.Path(base, path)
        if start.is_file():
            found.append(start.resolve())
            continue
        for folder, dirs, files in os.walk(start):
            if 'AMENT_IGNORE' in dirs + files:
                dirs[:] = []
                continue
            dirs[:] = sorted(d for d in dirs if d[0] not in '._')
            found += [pathlib.Path(folder, f).resolve() for f in sorted(files)
                      if f.endswith('.py')]
    return found


def _module_paths(test_file):
    """Return ``PATHS`` of a lint test module (read, not imported)."""
    tree = ast.parse(test_file.read_text(encoding='utf-8'))
    for node in tree.body:
        if isinstance(node, ast.Assign) and [getattr(t, 'id', None) for t in node.targets] \
                == ['PATHS']:
            return ast.literal_eval(node.value)
    raise AssertionError('%s has no module-level PATHS' % test_file)


def _tracked_python_files():
    try:
        out = subprocess.run(['git', 'ls-files', '-z', '--', '*.py'], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout
        return {(ROOT / name).resolve() for name in out.split('\0') if name}
    except (OSError, subprocess.CalledProcessError):    # no git, or not a checkout
        return {path for path in python_files(ROOT, ['.'])
                if not any(ROOT / g in path.parents for g in GENERATED)}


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
    for path in sorted(set(python_files(ROOT, PATHS))):
        head = path.read_text(encoding='utf-8').splitlines()[:14]
        if not (head and head[0].startswith('# Copyright ')
                and '# Licensed under the Apache License, Version 2.0 (the "License");' in head
                and '# limitations under the License.' in head):
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, missing


def test_each_linter_checks_each_python_file_exactly_once():
    python_packages = sorted(p.parent for p in SRC.glob('*/setup.py'))
    assert python_packages, 'no ament_python package under %s' % SRC
    tracked = _tracked_python_files()
    for linter, test_name in LINTERS.items():
        counts = collections.Counter(python_files(ROOT, PATHS))
        for package in python_packages:
            test_file = package / 'test' / test_name
            assert test_file.is_file(), '%s has no %s' % (package.name, test_name)
            text = test_file.read_text(encoding='utf-8')
            assert 'argv=PATHS' in text, '%s does not lint its PATHS' % test_file
            counts.update(python_files(package, _module_paths(test_file)))
        twice = sorted(str(p.relative_to(ROOT)) for p, n in counts.items() if n > 1)
        assert not twice, '%s checks these files more than once: %s' % (linter, twice)
        unchecked = sorted(str(p.relative_to(ROOT)) for p in tracked - set(counts))
        assert not unchecked, '%s checks no run over these files: %s' % (linter, unchecked)
    assert len(tracked) > 100                  # the listing itself worked
