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
"""Entry-point lookup (cdpr_common.plugins) on a stand-in registry."""

from importlib import metadata

from cdpr_common import plugins
import pytest


class PluginError(ValueError):
    """The caller's error class."""


@pytest.fixture
def registry(monkeypatch):
    points = [metadata.EntryPoint(name='pi', value='math:pi', group='demo.group'),
              metadata.EntryPoint(name='tau', value='math:tau', group='demo.group'),
              metadata.EntryPoint(name='gone', value='no_such_module_here:Thing',
                                  group='demo.group'),
              metadata.EntryPoint(name='pi', value='math:e', group='other.group')]

    def entry_points(group):
        return [point for point in points if point.group == group]
    monkeypatch.setattr(plugins.metadata, 'entry_points', entry_points)


def test_a_registered_name_loads_its_object(registry):
    import math
    assert plugins.load_plugin('demo.group', 'tau') == math.tau
    assert plugins.load_plugin('other.group', 'pi') == math.e
    assert plugins.plugin_names('demo.group') == ['gone', 'pi', 'tau']


def test_an_unknown_name_is_refused_with_what_is_installed(registry):
    with pytest.raises(PluginError, match=r"no robot plant 'robot' in entry-point group "
                       r'demo.group \(installed with cdpr_simulation\); installed: gone, pi, tau'):
        plugins.load_plugin('demo.group', 'robot', PluginError, 'robot plant',
                            installed_with='cdpr_simulation')
    with pytest.raises(ValueError, match=r'installed: none'):
        plugins.load_plugin('empty.group', 'pi')


def test_a_module_that_does_not_import_is_refused(registry):
    with pytest.raises(PluginError, match=r"backend 'gone' \(no_such_module_here:Thing\) "
                       r'does not load'):
        plugins.load_plugin('demo.group', 'gone', PluginError, 'backend')
