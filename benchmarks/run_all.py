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
Run every benchmark script of this folder in turn (``make bench``).

Each ``bench_*.py`` prints its own table of medians and ratios measured in
one run; timings are figures to read, never pass/fail criteria. ``bench_ros.py``
runs in the real-ROS environment instead (``make bench-ros``, which ``make bench``
runs after these).  Options
after ``--`` are not forwarded: run a script directly for its own options
(for example ``python benchmarks/bench_loop.py --seconds 60``, or
``python benchmarks/bench_workspace.py --rotation-map`` for the rotation map
alone). ``python benchmarks/run_all.py workspace:--rotation-map`` passes
options to one script (``name:--option,--option``).
"""

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent

#: Options of a script when none are given: the 20-seed calibration study takes some
#: 40 minutes on the shared 2-core machine, so `make bench` runs 3 seeds of it
#: (``python benchmarks/bench_calibration.py --seeds 20`` for the full study).
DEFAULT_OPTIONS = {'bench_calibration': ['--seeds', '3']}


def main(argv=None):
    """Run each benchmark in a subprocess; return the number that failed."""
    names = list(argv if argv is not None else sys.argv[1:])
    options = {}
    for k, name in enumerate(names):
        if ':' in name:
            names[k], extra = name.split(':', 1)
            options[names[k]] = [o for o in extra.split(',') if o]
    scripts = sorted(HERE.glob('bench_*.py'))
    if names:
        scripts = [s for s in scripts if s.stem in names or s.stem[6:] in names]
    else:
        # bench_ros needs real ROS 2 and its environment: `make bench-ros`.
        scripts = [s for s in scripts if s.stem != 'bench_ros']
    failed = 0
    for script in scripts:
        print('=' * 72)
        print(script.name, flush=True)
        print('=' * 72, flush=True)
        extra = options.get(script.stem, options.get(script.stem[6:],
                                                     DEFAULT_OPTIONS.get(script.stem, [])))
        rc = subprocess.call([sys.executable, str(script)] + extra)
        if rc != 0:
            print('%s exited with %d' % (script.name, rc), flush=True)
            failed += 1
    return failed


if __name__ == '__main__':
    sys.exit(main())
