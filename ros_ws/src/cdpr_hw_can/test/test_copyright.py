# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0

"""
Copyright and licence header check (ROS convention).

On a ROS 2 machine ``ament_copyright`` runs; it is not on PyPI, so elsewhere the
same rule (a copyright line and the SPDX Apache-2.0 identifier in the first lines
of every Python file of the package) is checked directly.
"""

import pathlib

import pytest

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    try:
        from ament_copyright.main import main
    except ImportError:
        missing = [
            str(path.relative_to(PACKAGE_DIR))
            for path in sorted(PACKAGE_DIR.rglob('*.py'))
            if 'build' not in path.parts
            and not _has_header(path.read_text(encoding='utf-8'))]
        assert not missing, 'Missing copyright/licence header: %s' % missing
    else:
        rc = main(argv=['.', 'test'])
        assert rc == 0, 'Found errors'


def _has_header(text):
    head = text.splitlines()[:5]
    return (any(line.startswith('# Copyright ') for line in head)
            and any('SPDX-License-Identifier: Apache-2.0' in line for line in head))
