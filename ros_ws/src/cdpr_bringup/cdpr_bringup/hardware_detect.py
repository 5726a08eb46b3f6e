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
Decide whether the launch starts the real drive bridge or the simulated drive.

``sim:=auto`` (the fallback the user asked for) starts the real drive bridge
only when every CAN interface named in the CAN configuration exists on this
machine, is a CAN device and is administratively up; otherwise the simulated
drive. ``sim:=true`` and ``sim:=false`` force the choice (``false`` with a
missing interface is allowed, the bridge then fails at configure with its own
message; the decision carries a warning).

SocketCAN interfaces are network interfaces: ``/sys/class/net/<iface>``
exists, its ``type`` is 280 (``ARPHRD_CAN``) and bit 0 of ``flags``
(``IFF_UP``) is set after ``ip link set can0 up type can bitrate 1000000``.

No ROS import: the launch file calls :func:`decide_drive` from an
``OpaqueFunction``, the tests call it with a temporary ``sys_class_net``.
"""

import dataclasses
import enum
import os

from cdpr_kinematics.parameter_file import (flatten_parameters, guess_file_kind,
                                            read_parameter_file)

#: ``/sys/class/net/<iface>/type`` of a SocketCAN device (linux/if_arp.h).
ARPHRD_CAN = 280
#: Bit of ``/sys/class/net/<iface>/flags`` set when the interface is up.
IFF_UP = 0x1
#: Parameter names (last dotted segment) that name CAN interfaces in can.yaml.
CHANNEL_KEYS = ('channel', 'channels', 'interfaces', 'buses')
#: Top-level sections of the other configuration files: a file holding one is
#: not a CAN configuration (a robot or controller file given as can_config:=).
OTHER_KIND_SECTIONS = ('robot', 'controller', 'plant', 'mismatch', 'offline', 'workspace')


class SimMode(str, enum.Enum):
    """Values of the launch argument ``sim``."""

    AUTO = 'auto'
    TRUE = 'true'
    FALSE = 'false'


class HardwareDetectError(ValueError):
    """Bad launch argument or unreadable CAN configuration."""


@dataclasses.dataclass(frozen=True)
class InterfaceState:
    """What ``/sys/class/net`` says about one interface."""

    name: str
    exists: bool
    is_can: bool
    up: bool


@dataclasses.dataclass(frozen=True)
class DriveDecision:
    """Outcome of :func:`decide_drive`: which hardware the controller process loads."""

    use_sim: bool
    reason: str
    interfaces: tuple
    warning: str = ''

    @property
    def hardware(self):
        """Return the controller process's hardware backend: ``'sim'`` or ``'can'``."""
        return 'sim' if self.use_sim else 'can'


def parse_sim_mode(value):
    """Return the :class:`SimMode` of a launch argument string (case-insensitive)."""
    text = str(value).strip().lower()
    aliases = {'1': 'true', 'yes': 'true', 'on': 'true',
               '0': 'false', 'no': 'false', 'off': 'false'}
    text = aliases.get(text, text)
    try:
        return SimMode(text)
    except ValueError:
        raise HardwareDetectError(
            'sim:=%r is not valid; allowed: auto, true, false' % (value,)) from None


def _can_parameters(can_config_path):
    """
    Return the ``ros__parameters`` of the CAN file, read as the drive bridge reads it.

    The file-level checks are those of every loader (UTF-8, layout, no null);
    only the interface names are needed here, so the layout of the buses is
    free (``channels: [...]`` or ``buses.can0.channel``), but a file of
    another kind (a robot parameter file ...) is refused.
    """
    try:
        parameters = read_parameter_file(can_config_path, HardwareDetectError)
    except OSError as error:
        raise HardwareDetectError(
            'cannot read CAN configuration %s: %s' % (can_config_path, error)) from None
    other = sorted(set(parameters) & set(OTHER_KIND_SECTIONS))
    if other:
        raise HardwareDetectError(
            '%s is not a CAN configuration: it has the section %r; it looks like %s'
            % (can_config_path, other[0], guess_file_kind(parameters)))
    interface = parameters.get('interface', 'socketcan')
    if not isinstance(interface, str) or not interface:
        raise HardwareDetectError('%s: interface must be the name of a python-can interface '
                                  '(a string), got %r' % (can_config_path, interface))
    return parameters


def configured_can_interfaces(can_config_path):
    """
    Return the CAN interface names configured in a CAN parameter file.

    Parameters
    ----------
    can_config_path : str or os.PathLike
        ROS 2 parameter file (``/**: ros__parameters: ...``) of the drive
        bridge. Every parameter whose last dotted segment is one of
        :data:`CHANNEL_KEYS` contributes its string value(s), e.g.
        ``buses.can0.channel: can0`` or ``channels: [can0, can1]``.

    Returns
    -------
    tuple of str
        Interface names in order of first appearance, without duplicates.

    Raises
    ------
    HardwareDetectError
        If the file cannot be read, is not a parameter file (not UTF-8 YAML, a
        null, a file of another kind), or names no interface.

    """
    names = []
    for dotted, value in flatten_parameters(_can_parameters(can_config_path)).items():
        if dotted.rsplit('.', 1)[-1] not in CHANNEL_KEYS:
            continue
        values = value if isinstance(value, list) else [value]
        for item in values:
            if not isinstance(item, str) or not item:
                raise HardwareDetectError('%s: %s must name CAN interfaces (strings), got %r'
                                          % (can_config_path, dotted, value))
            if item not in names:
                names.append(item)
    if not names:
        raise HardwareDetectError(
            'CAN configuration %s names no CAN interface (expected a parameter '
            'ending in one of %s)' % (can_config_path, ', '.join(CHANNEL_KEYS)))
    return tuple(names)


def configured_can_backend(can_config_path):
    """Return the python-can interface of a CAN parameter file (``socketcan`` if unset)."""
    return _can_parameters(can_config_path).get('interface', 'socketcan')


def _read_text(path):
    try:
        with open(path, encoding='ascii') as stream:
            return stream.read().strip()
    except (OSError, UnicodeDecodeError):
        return ''


def interface_state(name, sys_class_net='/sys/class/net'):
    """Return the :class:`InterfaceState` of one network interface."""
    folder = os.path.join(sys_class_net, name)
    if '/' in name or not os.path.isdir(folder):
        return InterfaceState(name, False, False, False)
    kind = _read_text(os.path.join(folder, 'type'))
    flags = _read_text(os.path.join(folder, 'flags'))
    operstate = _read_text(os.path.join(folder, 'operstate'))
    try:
        is_up = bool(int(flags, 0) & IFF_UP)
    except ValueError:
        is_up = operstate == 'up'
    if operstate == 'down':
        is_up = False
    return InterfaceState(name, True, kind == str(ARPHRD_CAN), is_up)


def decide_drive(sim, can_config_path, sys_class_net='/sys/class/net'):
    """
    Decide between the real drive bridge and the simulated drive.

    Parameters
    ----------
    sim : str or SimMode
        Launch argument ``sim``: ``auto``, ``true`` or ``false``.
    can_config_path : str or os.PathLike
        CAN parameter file of the drive bridge (read for ``auto`` and ``false``).
    sys_class_net : str
        Folder of the network interfaces (a temporary folder in tests).

    Returns
    -------
    DriveDecision
        ``use_sim`` and a one-line reason for the launch log.

    """
    mode = parse_sim_mode(sim.value if isinstance(sim, SimMode) else sim)
    if mode is SimMode.TRUE:
        return DriveDecision(True, 'sim:=true: simulated drive requested', ())
    names = configured_can_interfaces(can_config_path)
    backend = configured_can_backend(can_config_path)
    if backend != 'socketcan':
        # virtual / udp_multicast buses are not hardware: nothing to look for in /sys.
        if mode is SimMode.FALSE:
            return DriveDecision(False, 'sim:=false: drive bridge on the %s interface'
                                 % backend, tuple(names))
        return DriveDecision(True, 'sim:=auto: simulated drive, because the CAN interface '
                             'is %r, not socketcan hardware' % backend, tuple(names))
    states = [interface_state(name, sys_class_net) for name in names]
    problems = []
    for state in states:
        if not state.exists:
            problems.append('%s does not exist' % state.name)
        elif not state.is_can:
            problems.append('%s is not a CAN interface' % state.name)
        elif not state.up:
            problems.append('%s is down (ip link set %s up type can bitrate 1000000)'
                            % (state.name, state.name))
    if mode is SimMode.FALSE:
        warning = ('CAN interfaces not ready: %s' % '; '.join(problems)) if problems else ''
        return DriveDecision(False, 'sim:=false: real drive bridge requested',
                             tuple(names), warning)
    if problems:
        return DriveDecision(True, 'sim:=auto: simulated drive, because %s'
                             % '; '.join(problems), tuple(names))
    return DriveDecision(False, 'sim:=auto: real drive bridge on %s (all up)'
                         % ', '.join(names), tuple(names))
