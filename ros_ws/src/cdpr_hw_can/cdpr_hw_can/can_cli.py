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
Subcommands ``cdpr can ...``: bus-load table and simulated drives in another process.

* ``cdpr can busload [--config FILE] [--rate HZ] [--ceiling PCT] [--json]``: per bus
  the frames per cycle, worst-case bits per cycle and load; exit 0 if every bus
  is under the ceiling, 1 if not (with what would fit).
* ``cdpr can sim-drives [--config FILE] [--interface udp_multicast] [--channels ...]``:
  run the 8 simulated CiA 402 drives on the stand-in winch plant until
  interrupted (or ``--duration``), for a bridge in another process.

Homing is a service of the drive bridge node (``/cdpr/home``), not a CLI command.
"""

import json
import math
import time

from cdpr_hw_can import busload
from cdpr_hw_can import can_config
from cdpr_kinematics.cli_args import add_parser, non_negative_float, positive_float, real_type

#: ``--ceiling``: the largest accepted bus load [%], in (0, 100].
ceiling_percent = real_type(low=0.0, high=100.0, low_open=True, name='load in (0, 100] %')


def busload_command(args):
    """Print the bus-load table; return 0 if accepted, 1 if a bus is over the ceiling."""
    config = can_config.load_can_config(args.config)
    rate = config.rate_hz if args.rate is None else args.rate
    ceiling = config.load_ceiling_percent if args.ceiling is None else args.ceiling
    loads = busload.config_loads(config, rate, ceiling)
    accepted = all(load.accepted for load in loads)
    advice = busload.fit_advice(config, rate, ceiling)
    if args.json:
        print(json.dumps({
            'rate_hz': rate, 'bitrate': config.bitrate, 'ceiling_percent': ceiling,
            'accepted': accepted, 'advice': advice,
            'frame_bits': 'worst case 55 + 10 n bits per classic frame of n data bytes',
            'buses': [load.as_dict() for load in loads]}, indent=2))
    else:
        print('%-6s %6s %8s %10s %12s %8s  %s' % ('bus', 'drives', 'frames', 'bits/cyc',
                                                  'other bit/s', 'load %', 'accepted'))
        for load in loads:
            print('%-6s %6d %8d %10d %12.0f %8.2f  %s' % (
                load.bus, load.drives, load.frames_per_cycle, load.bits_per_cycle,
                load.background_bits_per_s, load.load_percent,
                'yes' if load.accepted else 'NO'))
        print('rate %.1f Hz, %d bit/s, ceiling %.1f %%: %s' % (
            rate, config.bitrate, ceiling, 'accepted' if accepted else 'REFUSED'))
        print(advice)
    return 0 if accepted else 1


def sim_drives_command(args):
    """Run simulated drives on the configured buses until interrupted."""
    import numpy as np
    from cdpr_hw_can import sim_can_robot
    from cdpr_hw_can import winch_plant
    config = can_config.load_can_config(args.config)
    channels = None
    if args.channels:
        names = args.channels.split(',')
        if len(names) != len(config.bus_names):
            raise ValueError('--channels needs %d comma-separated channels (%s), got %d'
                             % (len(config.bus_names), ', '.join(config.bus_names),
                                len(names)))
        channels = dict(zip(config.bus_names, names))
    buses = sim_can_robot.open_sim_buses(config, args.interface, channels)
    plant = winch_plant.WinchPlant(inertia=np.full(8, 1.2e-4), winch_radius=0.03,
                                   tension=10.0, viscous=5.3e-4)
    robot = sim_can_robot.SimCanRobot(config, plant, buses, real_time=True)
    robot.start()
    print('simulated drives %s on %s (%s); Ctrl-C to stop'
          % ([d.node_id for d in config.drives], ', '.join(
              str(b.channel_info) for b in buses.values()), args.interface or config.interface))
    try:
        deadline = time.monotonic() + args.duration if args.duration else math.inf
        while time.monotonic() < deadline:
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    finally:
        robot.shutdown()
    print('%d cycles' % robot.cycles)
    return 0


def register(subparsers):
    """Add ``cdpr can busload`` and ``cdpr can sim-drives``."""
    parser = add_parser(subparsers, 'can', help='CAN bus tools: bus load, simulated drives')
    sub = parser.add_subparsers(dest='can_command', metavar='CAN_COMMAND')
    parser.set_defaults(func=lambda args: parser.print_help() or 2)
    load = add_parser(sub, 'busload', help='worst-case load of each CAN bus')
    load.add_argument('--config', default=None, help='CAN parameter file (default: shipped)')
    load.add_argument('--rate', type=positive_float, default=None, help='control / SYNC rate [Hz]')
    load.add_argument('--ceiling', type=ceiling_percent, default=None,
                      help='largest accepted load [%%]')
    load.add_argument('--json', action='store_true', help='print JSON')
    load.set_defaults(func=busload_command)
    sim = add_parser(sub, 'sim-drives', help='run the simulated CiA 402 drives')
    sim.add_argument('--config', default=None, help='CAN parameter file (default: shipped)')
    sim.add_argument('--interface', default=None,
                     help='python-can interface (e.g. udp_multicast, virtual)')
    sim.add_argument('--channels', default=None,
                     help='comma-separated channel per configured bus')
    sim.add_argument('--duration', type=non_negative_float, default=0.0,
                     help='stop after [s] (0: never)')
    sim.set_defaults(func=sim_drives_command)
