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
``cdpr workspace``: dynamic feasible workspace volumes, pictures and meshes (Section 5).

Examples::

    cdpr workspace --scenario 1 2 3 4 --json
    cdpr workspace --scenario 4 --directions 2562 --accuracy 0.0005 --plot runs/ws
    cdpr workspace --box -1 -1 -1 0 0 1 1 1 0 0 --theta 1.2 --no-collisions

Scenarios come from ``config/workspace.yaml`` (the four presets of Eq. 64);
``--box`` adds a custom acceleration box. Lengths in metres, angles in radians.
"""

import json
import os
import sys
import time

from cdpr_kinematics.cli_args import (
    add_parser, finite_float, non_negative_float, positive_float, positive_int)
import numpy as np


def register(subparsers):
    """Add the ``workspace`` subcommand to the ``cdpr`` parser."""
    parser = add_parser(
        subparsers, 'workspace',
        help='dynamic feasible workspace: volumes, 3-D hulls, z-slices, meshes',
        description='Dynamic feasible workspace of the Schoenflies CDPR (Section 5, Eq. 61-64) '
                    'by the hull method: rays from a centre, line search and bisection, volume '
                    'from tetrahedra. SI units (m, rad, N).')
    parser.add_argument('--scenario', nargs='+', metavar='S',
                        help='scenarios by number or name (default: all of the config file)')
    parser.add_argument('--box', nargs=10, type=finite_float, metavar='A',
                        help='custom acceleration box: 5 lower then 5 upper bounds of '
                             '(x_dd, y_dd, z_dd, psi_dd, theta_dd) [m/s^2, rad/s^2]')
    parser.add_argument('--config', metavar='YAML',
                        help='workspace settings (default: the shipped config/workspace.yaml)')
    parser.add_argument('--robot', metavar='YAML',
                        help='robot parameters (default: the shipped config/robot.yaml)')
    parser.add_argument('--directions', type=positive_int, metavar='N',
                        help='number of rays: 12, 42, 162, 642, 2562, ...')
    parser.add_argument('--accuracy', type=positive_float, metavar='M',
                        help='boundary accuracy [m] (e.g. 0.001)')
    parser.add_argument('--step', type=positive_float, metavar='M',
                        help='coarse line-search step [m]')
    parser.add_argument('--psi', type=finite_float, metavar='RAD',
                        help='platform orientation [rad]')
    parser.add_argument('--theta', type=finite_float, metavar='RAD', help='internal angle [rad]')
    parser.add_argument('--centre', nargs=3, type=finite_float, metavar=('X', 'Y', 'Z'),
                        help='hull centre [m] (default: estimated)')
    parser.add_argument('--no-collisions', action='store_true',
                        help='leave out the collision tests (n_c = 0)')
    parser.add_argument('--clearance', type=non_negative_float, metavar='M',
                        help='collision clearance [m]')
    parser.add_argument('--f-min', nargs='+', type=non_negative_float, metavar='N',
                        help='lower tension bound(s) [N]: 1 or 8 values')
    parser.add_argument('--f-max', nargs='+', type=positive_float, metavar='N',
                        help='upper tension bound(s) [N]: 1 or 8 values')
    parser.add_argument('--grid', type=positive_float, metavar='M',
                        help='also evaluate a grid of this spacing [m] (volume cross-check)')
    parser.add_argument('--plot', metavar='DIR',
                        help='write PNG pictures (3-D hulls, z-slices) and STL/PLY meshes here')
    parser.add_argument('--slices', nargs='+', type=finite_float, metavar='Z',
                        help='heights of the z-slices [m] (default: 6 across each hull)')
    parser.add_argument('--slice-spacing', type=positive_float, default=0.015, metavar='M',
                        help='grid spacing of the z-slices [m] (default 0.015)')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    parser.set_defaults(func=run_workspace)


def _settings(args):
    from cdpr_kinematics.params import load_robot_params
    from cdpr_kinematics.workspace import AccelerationBox, load_workspace_config, Scenario
    params = load_robot_params(args.robot)
    config = load_workspace_config(args.config)
    psi = config.psi if args.psi is None else args.psi
    theta = config.theta if args.theta is None else args.theta
    if args.scenario:
        scenarios = [config.scenario(key) for key in args.scenario]
    elif args.box is not None:
        scenarios = []
    else:
        scenarios = list(config.scenarios.values())
    if args.box is not None:
        scenarios.append(Scenario(name='custom', box=AccelerationBox(args.box[:5], args.box[5:]),
                                  description='custom box from the command line'))
    options = {
        'n_directions': config.directions if args.directions is None else args.directions,
        'accuracy': config.accuracy if args.accuracy is None else args.accuracy,
        'step': config.step if args.step is None else args.step,
        'collisions': config.collisions and not args.no_collisions,
        'clearance': config.clearance if args.clearance is None else args.clearance,
        'f_min': config.f_min if args.f_min is None else args.f_min,
        'f_max': config.f_max if args.f_max is None else args.f_max,
        'centre': args.centre,
    }
    return params, psi, theta, scenarios, options


def run_workspace(args):
    """Compute the hulls of the chosen scenarios; print them; optionally plot; return 0."""
    from cdpr_kinematics.workspace import scenario_hulls
    started = time.perf_counter()
    params, psi, theta, scenarios, options = _settings(args)
    if args.plot:
        os.makedirs(args.plot, exist_ok=True)
    result = scenario_hulls(params, {s.name: s.box for s in scenarios}, psi, theta, **options)
    base_volume = params.L_A1 * params.L_A2 * params.L_A3
    rows = []
    first = next(iter(result.hulls.values())).volume
    for scenario in scenarios:
        hull = result.hulls[scenario.name]
        row = {'name': scenario.name, 'description': scenario.description,
               'box': scenario.box.as_dict()}
        row.update(hull.summary())
        row['reduction_vs_first_percent'] = 100.0 * (1.0 - hull.volume / first)
        if args.grid is not None:
            row.update(_grid_row(params, scenario, psi, theta, result.centre, options,
                                 args.grid))
        rows.append(row)
    files = _plots(args, params, scenarios, result, options) if args.plot else []
    report = {
        'orientation_rad': {'psi': psi, 'theta': theta},
        'centre_m': [float(v) for v in result.centre],
        'directions': options['n_directions'], 'accuracy_m': options['accuracy'],
        'step_m': options['step'], 'collisions': options['collisions'],
        'clearance_m': options['clearance'], 'base_volume_m3': base_volume,
        'scenarios': rows,
        'timings_s': dict(result.timings, wall=time.perf_counter() - started),
        'files': files,
    }
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        sys.stdout.write('\n')
    else:
        _print_table(report)
    return 0


def _grid_row(params, scenario, psi, theta, centre, options, spacing):
    from cdpr_kinematics.workspace import grid_workspace
    tic = time.perf_counter()
    grid = grid_workspace(params, scenario.box, psi, theta, spacing, centre=centre,
                          collisions=options['collisions'], clearance=options['clearance'],
                          f_min=options['f_min'], f_max=options['f_max'])
    return {'grid_spacing_m': float(spacing), 'grid_volume_m3': grid.volume,
            'grid_fraction_of_base': grid.fraction,
            'grid_boundary_volume_m3': grid.boundary_cell_volume(),
            'grid_time_s': time.perf_counter() - tic}


def _plots(args, params, scenarios, result, options):
    from cdpr_kinematics.workspace import (
        base_bounds, plot_hull, plot_hulls, plot_slices, workspace_slice, write_ply, write_stl)
    files = []
    titles = {s.name: '%s: %s' % (s.name, s.description) for s in scenarios}
    path = os.path.join(args.plot, 'hulls.png')
    plot_hulls(result.hulls, path, params, titles)
    files.append(path)
    for scenario in scenarios:
        hull = result.hulls[scenario.name]
        stem = os.path.join(args.plot, 'hull_%s' % scenario.name)
        plot_hull(hull, stem + '.png', params, titles[scenario.name])
        write_stl(stem + '.stl', hull.vertices, hull.faces, name='cdpr %s' % scenario.name)
        write_ply(stem + '.ply', hull.vertices, hull.faces,
                  comment='cdpr workspace hull %s, metres, frame cdpr_base' % scenario.name)
        heights = args.slices if args.slices else list(
            np.linspace(hull.bbox[0, 2] + 0.02, hull.bbox[1, 2] - 0.02, 6))
        slices = []
        for z in heights:
            x, y, mask = workspace_slice(params, scenario.box, float(z), result.psi,
                                         result.theta, args.slice_spacing, result.centre,
                                         options['collisions'], options['clearance'],
                                         options['f_min'], options['f_max'])
            slices.append((float(z), x, y, mask))
        slice_path = os.path.join(args.plot, 'slices_%s.png' % scenario.name)
        plot_slices(slices, base_bounds(params), slice_path,
                    '%s z-slices (green: feasible grid cells, blue: hull section)'
                    % titles[scenario.name], hull)
        files += [stem + '.png', stem + '.stl', stem + '.ply', slice_path]
    return files


def _print_table(report):
    print('Dynamic feasible workspace at psi = %.4g rad, theta = %.4g rad, centre %s m'
          % (report['orientation_rad']['psi'], report['orientation_rad']['theta'],
             np.round(report['centre_m'], 4).tolist()))
    print('%d directions, accuracy %g m, collisions %s (clearance %g m), base %.4g m^3'
          % (report['directions'], report['accuracy_m'],
             'on' if report['collisions'] else 'off', report['clearance_m'],
             report['base_volume_m3']))
    print('%-12s %12s %10s %12s %9s' % ('scenario', 'volume m^3', 'of base', 'vs first', 'time s'))
    for row in report['scenarios']:
        print('%-12s %12.5f %9.2f%% %11.2f%% %9.3f' % (
            row['name'], row['volume_m3'], 100.0 * row['fraction_of_base'],
            -row['reduction_vs_first_percent'], row['time_s']))
        if 'grid_volume_m3' in row:
            print('%-12s %12.5f %9.2f%%   grid %.3g m (boundary cells %.4f m^3)' % (
                '  grid', row['grid_volume_m3'], 100.0 * row['grid_fraction_of_base'],
                row['grid_spacing_m'], row['grid_boundary_volume_m3']))
    print('total %.3f s' % report['timings_s']['total'])
    for path in report['files']:
        print('wrote %s' % path)
