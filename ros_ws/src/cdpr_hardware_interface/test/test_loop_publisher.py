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
"""The background jobs of the loop thread: one job per slot, most urgent first, none lost."""

from cdpr_hardware_interface.loop_publisher import Job, LoopPublisher


class _Log:
    """Jobs that record their calls; ``work`` says whether they did work."""

    def __init__(self, work=True):
        self.calls = []
        self.work = work

    def job(self, name):
        def run():
            self.calls.append(name)
            return self.work if not callable(self.work) else self.work(name)
        return run


def test_one_job_per_slot_in_priority_order_at_their_periods():
    log = _Log()
    publisher = LoopPublisher([Job('a', log.job('a'), 0.01), Job('b', log.job('b'), 0.01)],
                              min_slack=5e-4)
    for k in range(30):                       # 30 cycles of 1 ms, plenty of slack each
        now = k * 1e-3
        publisher(now, now + 9e-4)
    # Each job once per 10 ms, never two in one slot, 'a' before 'b'.
    assert log.calls == ['a', 'b'] * 3
    assert publisher.stats() == {'a_runs': 3, 'a_forced': 0, 'b_runs': 3, 'b_forced': 0}


def test_a_job_without_work_gives_its_slot_to_the_next():
    log = _Log(work=lambda name: name != 'state')
    publisher = LoopPublisher([Job('state', log.job('state')), Job('x', log.job('x'), 0.01)])
    assert publisher(0.0, 9e-4)
    assert log.calls == ['state', 'x']        # 'state' had nothing to say: 'x' ran
    assert not publisher(1e-3, 1.9e-3)        # 'x' not due, 'state' still nothing
    assert log.calls == ['state', 'x', 'state']


def test_no_job_without_slack_until_it_is_overdue():
    log = _Log()
    publisher = LoopPublisher([Job('samples', log.job('samples'), 0.01)], min_slack=5e-4,
                              max_delay=0.05)
    publisher(0.0, 0.0009)                                  # first run at once
    for k in range(1, 70):                                  # then the cycles are full
        now = k * 1e-3
        publisher(now, now + 1e-4)
    # Due at 10 ms, run without slack once overdue by more than 50 ms: never lost.
    assert log.calls == ['samples', 'samples']
    assert publisher.jobs[0].forced == 1


def test_run_all_runs_every_due_job():
    log = _Log()
    publisher = LoopPublisher([Job('a', log.job('a'), 0.01), Job('b', log.job('b'), 0.02)])
    publisher.run_all(0.0)
    publisher.run_all(0.01)
    assert log.calls == ['a', 'b', 'a']
