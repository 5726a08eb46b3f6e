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
    cdpr workspace --scenario 1 2 3 4 --cable-diameter --json
    cdpr workspace --rotation-map --z 0.0 --scenario 4 --plot runs/rotation
    cdpr workspace --rotation-map --full-turn-volume --z-step 0.05 --spacing 0.01

Scenarios come from ``config/workspace.yaml`` (the four presets of Eq. 64, with
the paper's collision criterion: clearance 0, cable centre lines);
``--box`` adds a custom acceleration box; ``--cable-diameter`` uses the robot's
cable diameter (``robot.cables.diameter``) as the clearance, the criterion of
the planner's goal check. ``--rotation-map``: the feasible theta and phi
(Eq. 6) intervals over a grid at one height instead of the hulls. Lengths in
metres, angles in radians.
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
    clearance = parser.add_mutually_exclusive_group()
    clearance.add_argument('--clearance', type=non_negative_float, metavar='M',
                           help='smallest distance of two cable axes [m] (half of it to a '
                                "plate); 0: the paper's centre lines (the config default)")
    clearance.add_argument('--cable-diameter', action='store_true',
                           help='clearance = the cable diameter of the robot parameters '
                                "(robot.cables.diameter), as the planner's goal check")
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
    rotation = parser.add_argument_group(
        'rotation map', 'feasible theta / phi (Eq. 6) intervals over an x-y grid at one z')
    rotation.add_argument('--rotation-map', action='store_true',
                          help='compute the rotation map (PNG and JSON with --plot DIR)')
    rotation.add_argument('--z', type=finite_float, default=0.0, metavar='M',
                          help='height of the rotation map [m] (default 0)')
    rotation.add_argument('--spacing', type=positive_float, default=0.005, metavar='M',
                          help='x-y grid step of the rotation map [m] (default 0.005)')
    rotation.add_argument('--theta-cells', type=positive_int, default=256, metavar='N',
                          help='theta lattice cells over [theta_min, theta_max] (default 256)')
    rotation.add_argument('--full-turn-volume', action='store_true',
                          help='also the volume where a full +-180 deg turn of phi is '
                               'feasible (rotation maps every --z-step)')
    rotation.add_argument('--z-step', type=positive_float, default=0.05, metavar='M',
                          help='height step of --full-turn-volume [m] (default 0.05)')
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
        'clearance': (params.cable_diameter if args.cable_diameter else
                      config.clearance if args.clearance is None else args.clearance),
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
    if args.rotation_map or args.full_turn_volume:
        return run_rotation_map(args, params, psi, scenarios, options, started)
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
    files, sections = _plots(args, params, scenarios, result, options) if args.plot else ([], {})
    for row in rows:
        if row['name'] in sections:
            row['slices'] = sections[row['name']]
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


def run_rotation_map(args, params, psi, scenarios, options, started):
    """Compute the rotation map of each scenario at ``--z``; print, plot; return 0."""
    from cdpr_kinematics.workspace import base_bounds, plot_rotation_map, rotation_map
    settings = {'psi': psi, 'spacing': args.spacing, 'collisions': options['collisions'],
                'clearance': options['clearance'], 'f_min': options['f_min'],
                'f_max': options['f_max'], 'theta_cells': args.theta_cells}
    rows = []
    files = []
    for scenario in scenarios:
        rmap = rotation_map(params, args.z, scenario.box, **settings)
        row = {'name': scenario.name, 'description': scenario.description}
        row.update(rmap.as_dict())
        if args.full_turn_volume:
            row['full_turn'] = _full_turn_volume(params, scenario.box, args.z_step, settings)
        if args.plot:
            stem = os.path.join(args.plot, 'rotation_map_%s' % scenario.name)
            plot_rotation_map(rmap, base_bounds(params), stem + '.png',
                              'Reachable end-effector rotation, %s' % scenario.name)
            with open(stem + '.json', 'w', encoding='utf-8') as stream:
                json.dump(row, stream)
            files += [stem + '.png', stem + '.json']
        rows.append(row)
    report = {'rotation_map': True, 'z_m': args.z, 'psi_rad': psi,
              'collisions': options['collisions'], 'clearance_m': options['clearance'],
              'theta_range_rad': [params.theta_min, params.theta_max], 'eta': params.eta,
              'scenarios': rows, 'files': files,
              'timings_s': {'wall': time.perf_counter() - started}}
    if args.json:
        json.dump(report, sys.stdout)
        sys.stdout.write('\n')
    else:
        _print_rotation_table(report)
    return 0


def _full_turn_volume(params, box, z_step, settings):
    """Return the volume [m^3] where a full +-180 deg turn of phi is feasible, and per z."""
    from cdpr_kinematics.workspace import rotation_map
    half = 0.5 * params.L_A3
    n = max(1, int(round(2.0 * half / z_step)))
    heights = -half + (np.arange(n) + 0.5) * (2.0 * half / n)
    areas = [rotation_map(params, float(z), box, **settings).full_turn_area()
             for z in heights]
    return {'volume_m3': float(np.sum(areas) * 2.0 * half / n),
            'z_m': heights.tolist(), 'area_m2': [float(a) for a in areas]}


def _print_rotation_table(report):
    print('Rotation map at z = %.4g m, psi = %.4g rad, theta in [%.4g, %.4g] rad, '
          'collisions %s (clearance %g m)'
          % (report['z_m'], report['psi_rad'], report['theta_range_rad'][0],
             report['theta_range_rad'][1], 'on' if report['collisions'] else 'off',
             report['clearance_m']))
    print('%-12s %8s %9s %14s %9s %8s %8s' % ('scenario', 'nodes', 'area m^2',
                                              'full turn m^2', 'phi step', 'time s', 'cpu s'))
    for row in report['scenarios']:
        print('%-12s %8d %9.4f %14.4f %7.2f deg %8.2f %8.2f' % (
            row['name'], len(row['x_m']) * len(row['y_m']), row['feasible_area_m2'],
            row['full_turn_area_m2'], row['phi_step_deg'], row['time_s'], row['cpu_time_s']))
        if 'full_turn' in row:
            print('%-12s full +-180 deg turn of phi in %.4f m^3 (%d heights)'
                  % ('', row['full_turn']['volume_m3'], len(row['full_turn']['z_m'])))
    for path in report['files']:
        print('wrote %s' % path)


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
    sections = {}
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
            cell = (x[1] - x[0] if len(x) > 1 else 0.0) * (y[1] - y[0] if len(y) > 1 else 0.0)
            extent = None
            if np.any(mask):
                xs, ys = x[np.any(mask, axis=1)], y[np.any(mask, axis=0)]
                extent = [[float(xs.min()), float(xs.max())], [float(ys.min()), float(ys.max())]]
            sections.setdefault(scenario.name, []).append(
                {'z_m': float(z), 'area_m2': float(np.count_nonzero(mask)) * cell,
                 'extent_m': extent})
        slice_path = os.path.join(args.plot, 'slices_%s.png' % scenario.name)
        plot_slices(slices, base_bounds(params), slice_path,
                    '%s z-slices (green: feasible grid cells, blue: hull section)'
                    % titles[scenario.name], hull)
        files += [stem + '.png', stem + '.stl', stem + '.ply', slice_path]
    return files, sections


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
    for row in report['scenarios']:
        for section in row.get('slices', ()):
            print('%-12s slice z = %+.3f m: %.4f m^2 feasible' % (
                row['name'], section['z_m'], section['area_m2']))
    for path in report['files']:
        print('wrote %s' % path)
