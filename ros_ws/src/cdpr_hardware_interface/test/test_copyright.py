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
Copyright and licence header check (ROS convention).

On a ROS 2 machine ``ament_copyright`` runs (it wants the Apache-2.0 header
text in every file, an SPDX line alone is not enough); it is not on PyPI, so
elsewhere the same rule (a copyright line, then the Apache-2.0 header) is checked
directly.
"""

import pathlib

import pytest

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]
#: What is checked, relative to the package folder: all of it (the tests included).
PATHS = ['.']


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    try:
        from ament_copyright.main import main
    except ImportError:
        files = sorted({path for base in PATHS for path in (PACKAGE_DIR / base).rglob('*.py')
                        if 'build' not in path.parts})
        missing = [str(path.relative_to(PACKAGE_DIR)) for path in files
                   if not _has_header(path.read_text(encoding='utf-8'))]
        assert not missing, 'Missing copyright/licence header: %s' % missing
    else:
        rc = main(argv=PATHS)
        assert rc == 0, 'Found errors'


def _has_header(text):
    head = text.splitlines()[:14]
    return (bool(head) and head[0].startswith('# Copyright ')
            and '# Licensed under the Apache License, Version 2.0 (the "License");' in head
            and '# limitations under the License.' in head)
