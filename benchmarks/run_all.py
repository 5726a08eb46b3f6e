# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Run every benchmark script of this folder in turn (``make bench``).

Each ``bench_*.py`` prints its own table of medians and ratios measured in
one run; timings are figures to read, never pass/fail criteria.  Options
after ``--`` are not forwarded: run a script directly for its own options
(for example ``python benchmarks/bench_loop.py --seconds 60``).
"""

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def main(argv=None):
    """Run each benchmark in a subprocess; return the number that failed."""
    names = list(argv if argv is not None else sys.argv[1:])
    scripts = sorted(HERE.glob('bench_*.py'))
    if names:
        scripts = [s for s in scripts if s.stem in names or s.stem[6:] in names]
    failed = 0
    for script in scripts:
        print('=' * 72)
        print(script.name, flush=True)
        print('=' * 72, flush=True)
        rc = subprocess.call([sys.executable, str(script)])
        if rc != 0:
            print('%s exited with %d' % (script.name, rc), flush=True)
            failed += 1
    return failed


if __name__ == '__main__':
    sys.exit(main())
