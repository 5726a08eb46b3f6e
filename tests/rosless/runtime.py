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
The active harness graph (set by :func:`rosless.install`, one at a time).

The fake rclpy modules are plain module objects in ``sys.modules``; they reach
the graph of the current test through this one slot, which ``install()`` sets
on entry and clears on exit.
"""

_STATE = {'graph': None}


class HarnessLimitation(RuntimeError):
    """Something real rclpy does that this single-threaded test double cannot."""


def activate(graph):
    """Make ``graph`` the active graph; refuse nesting."""
    if _STATE['graph'] is not None:
        raise RuntimeError('a rosless graph is already installed; install() does not nest')
    _STATE['graph'] = graph


def deactivate(graph):
    """Clear the active graph (only if it is ``graph``)."""
    if _STATE['graph'] is graph:
        _STATE['graph'] = None


def graph():
    """Return the active graph, or raise if the harness is not installed."""
    current = _STATE['graph']
    if current is None:
        raise RuntimeError('the rosless harness is not installed (use rosless.install())')
    return current


def message_class(type_name):
    """Return the generated class of ``type_name`` from the active graph."""
    return graph().factory.message_class(type_name)
