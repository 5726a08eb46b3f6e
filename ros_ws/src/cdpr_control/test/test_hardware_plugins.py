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
"""The hardware backends are found by name through their entry points, lazily."""

from cdpr_control import hardware_plugins
import pytest


def test_the_installed_backends_are_sim_and_can():
    assert {'sim', 'can'} <= set(hardware_plugins.available_hardware())


def test_an_unknown_backend_names_the_installed_ones():
    with pytest.raises(hardware_plugins.HardwarePluginError, match="'ethercat'.*can, sim"):
        hardware_plugins.hardware_node_class('ethercat')
