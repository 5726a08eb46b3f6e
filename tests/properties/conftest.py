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
Hypothesis profiles of the property-based tests of every input boundary.

``ci`` (the default, ``make test``): few examples per property, so that the
whole folder stays within about a minute, derandomised (the same examples in
every run: a CI result is reproducible). ``fuzz`` (``make fuzz``): ``FUZZ_EXAMPLES``
(3000) per property, random, for a longer search; ``HYPOTHESIS_PROFILE``
selects. No example database is
written (a clean clone stays clean; failures print their reproducing example).
"""

import os
import pathlib
import sys

from hypothesis import HealthCheck, settings

HERE = str(pathlib.Path(__file__).resolve().parent)
if HERE not in sys.path:        # the shared strategies module
    sys.path.insert(0, HERE)

settings.register_profile(
    'ci', max_examples=60, deadline=None, database=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile(
    'fuzz', max_examples=int(os.environ.get('FUZZ_EXAMPLES', '3000')), deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'ci'))
