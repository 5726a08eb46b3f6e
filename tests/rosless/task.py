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
"""Futures of the fake rclpy (``rclpy.task.Future``), awaitable like rclpy's."""


class Future:
    """
    The result of an asynchronous call, completed by the graph.

    ``await future`` inside an ``async def`` callback suspends the coroutine
    until the future is done, as in rclpy's executors.
    """

    def __init__(self, *, executor=None):
        self._done = False
        self._cancelled = False
        self._result = None
        self._exception = None
        self._callbacks = []

    def done(self):
        """Whether a result, an exception or a cancel has been set."""
        return self._done

    def cancelled(self):
        """Whether the future was cancelled."""
        return self._cancelled

    def cancel(self):
        """Cancel the future (no effect once done)."""
        if not self._done:
            self._cancelled = True
            self._set_done()

    def result(self):
        """Return the result, None if not done; raise a stored exception."""
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self):
        """Return the stored exception or None."""
        return self._exception

    def set_result(self, result):
        """Complete the future with ``result``."""
        self._result = result
        self._set_done()

    def set_exception(self, exception):
        """Complete the future with an exception."""
        self._exception = exception
        self._set_done()

    def _set_done(self):
        self._done = True
        callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback(self)

    def add_done_callback(self, callback):
        """Call ``callback(future)`` when done (at once if already done)."""
        if self._done:
            callback(self)
        else:
            self._callbacks.append(callback)

    def __await__(self):
        """Suspend the awaiting coroutine until done, then return the result."""
        while not self._done:
            yield self  # the harness's task runner resumes the coroutine when self is done
        return self.result()
