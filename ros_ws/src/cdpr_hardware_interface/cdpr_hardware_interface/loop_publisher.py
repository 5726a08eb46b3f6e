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
What the controller process publishes around the 1 kHz loop, run in the loop's slack.

In CPython every thread contends for one interpreter lock (GIL). A publisher
thread beside the loop takes the GIL for its Python work and for whole C calls
(message conversion and ``rcl_publish`` hold it, 100-400 us each here), and
every thread that waits for the GIL makes the holder drop it after the switch
interval, in the middle of a control cycle. Measured on the development
machine with the loop, a publisher thread and the executor in one process:
more than half of the cycles overran. So the publishing runs on the loop's own
thread, as background work of a cyclic executive: after a cycle, when the time
left before the next deadline is at least ``min_slack``, the scheduler runs
*one* due job (one message, a few hundred microseconds), the most urgent first.
A job that waited longer than ``max_delay`` runs even without the slack (an
overrun it causes is counted, ``RealtimeLoop.background_overruns``), so a slow
machine delays the topics but never loses them.

A job is a callable returning True when it did work (published): one that
finds nothing to do (no new sample, no state change) gives the slot to the next
one. With ``loop: timer`` (the ROS-less tests) :meth:`LoopPublisher.run_all`
runs every due job from an executor timer instead.
"""

import dataclasses
import math


@dataclasses.dataclass
class Job:
    """
    One background job.

    Attributes
    ----------
    name : str
        For statistics.
    run : callable
        ``run() -> bool``: True if it published.
    period : float
        Interval between two runs [s]; 0: checked after every cycle (cheap checks).
    due : float
        Time of its next run [s], on the loop clock.
    runs, forced : int
        Runs with work done, runs without the slack (overdue).

    """

    name: str
    run: object
    period: float = 0.0
    due: float = -math.inf
    runs: int = 0
    forced: int = 0


class LoopPublisher:
    """
    Scheduler of the background jobs (module docstring).

    Parameters
    ----------
    jobs : sequence of Job
        In priority order.
    min_slack : float
        Time left before the next deadline needed to start a job [s].
    max_delay : float
        A job overdue by more than this runs without the slack [s].

    """

    def __init__(self, jobs, min_slack=5e-4, max_delay=0.05):
        """Keep the jobs; the first run of each is due at once."""
        self.jobs = list(jobs)
        self.min_slack = float(min_slack)
        self.max_delay = float(max_delay)

    def add(self, job):
        """Append a job (lowest priority)."""
        self.jobs.append(job)

    def __call__(self, now, next_deadline):
        """Run at most one due job if the slack allows (``RealtimeLoop`` background)."""
        roomy = next_deadline - now >= self.min_slack
        for job in self.jobs:
            if now < job.due:
                continue
            overdue = now - job.due > self.max_delay and job.period > 0.0
            if not roomy and not overdue:
                continue
            job.due = _next_due(job, now)
            if job.run():
                job.runs += 1
                if not roomy:
                    job.forced += 1
                return True
        return False

    def run_all(self, now):
        """Run every due job now (``loop: timer``: from an executor timer)."""
        for job in self.jobs:
            if now >= job.due:
                job.due = _next_due(job, now)
                if job.run():
                    job.runs += 1

    def stats(self):
        """Return {name: runs} and {name + '_forced': forced runs}."""
        out = {}
        for job in self.jobs:
            out['%s_runs' % job.name] = job.runs
            if job.period > 0.0:
                out['%s_forced' % job.name] = job.forced
        return out


def _next_due(job, now):
    if job.period <= 0.0:
        return -math.inf
    following = job.due + job.period
    return following if following > now else now + job.period
