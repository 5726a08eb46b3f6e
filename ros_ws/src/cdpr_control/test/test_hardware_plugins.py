# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""The hardware backends are found by name through their entry points, lazily."""

from cdpr_control import hardware_plugins
import pytest


def test_the_installed_backends_are_sim_and_can():
    assert {'sim', 'can'} <= set(hardware_plugins.available_hardware())


def test_an_unknown_backend_names_the_installed_ones():
    with pytest.raises(hardware_plugins.HardwarePluginError, match="'ethercat'.*can, sim"):
        hardware_plugins.hardware_node_class('ethercat')
