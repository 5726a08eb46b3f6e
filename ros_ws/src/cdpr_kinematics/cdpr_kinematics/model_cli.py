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
Subcommands ``cdpr model``, ``cdpr ik`` and ``cdpr fk``: the robot model from a terminal.

SI units by default (metres, radians); ``--mm`` and ``--deg`` switch lengths
and angles (inputs and outputs alike, rates included). ``--json`` prints one
JSON object for scripts (always SI units, keys named with their unit).
"""

import functools
import json
import math

from cdpr_kinematics.cli_args import add_parser, finite_float, positive_float
from cdpr_kinematics.drive_train import motor_torques
from cdpr_kinematics.dynamics import dynamics_terms
from cdpr_kinematics.forward_kinematics import forward_kinematics
from cdpr_kinematics.geometry import (end_effector_angle, generalized_coordinates, JOINT_NAMES,
                                      PHYSICAL_CABLE_NAMES, POSE_COORDINATES)
from cdpr_kinematics.inverse_kinematics import (cable_accelerations, cable_lengths,
                                                cable_velocities, physical_cable_lengths)
from cdpr_kinematics.jacobian import jacobian
from cdpr_kinematics.params import load_robot_params
from cdpr_kinematics.tension_distribution import distribute_tensions
import numpy as np

__all__ = ['model_report', 'register', 'run_fk', 'run_ik', 'run_model']

_ANGULAR = (False, False, False, True, True)   # which pose coordinates are angles


class _Units:
    """Unit conversion between the terminal and SI."""

    def __init__(self, args):
        self.length = 1e-3 if getattr(args, 'mm', False) else 1.0       # to metres
        self.angle = math.pi / 180.0 if getattr(args, 'deg', False) else 1.0   # to radians
        self.length_name = 'mm' if self.length != 1.0 else 'm'
        self.angle_name = 'deg' if self.angle != 1.0 else 'rad'

    def pose_to_si(self, values):
        return np.array([v * (self.angle if ang else self.length)
                         for v, ang in zip(values, _ANGULAR)])

    def pose_from_si(self, values):
        return [float(v) / (self.angle if ang else self.length)
                for v, ang in zip(values, _ANGULAR)]

    def pose_units(self, suffix=''):
        return [(self.angle_name if ang else self.length_name) + suffix for ang in _ANGULAR]


def _add_common(parser):
    parser.add_argument('--params', metavar='FILE',
                        help='robot parameter file (default: the shipped robot.yaml)')
    parser.add_argument('--mm', action='store_true',
                        help='lengths in millimetres instead of metres')
    parser.add_argument('--deg', action='store_true',
                        help='angles in degrees instead of radians')
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object in SI units (for scripts)')


def _pose_argument(parser, name, help_text, required):
    parser.add_argument(name, nargs=5, type=finite_float, required=required,
                        metavar=('X', 'Y', 'Z', 'PSI', 'THETA'), help=help_text)


def register(subparsers):
    """Add the ``model``, ``ik`` and ``fk`` subcommands to the ``cdpr`` parser."""
    model = add_parser(
        subparsers, 'model', help='cable lengths, J, M, G, tensions and motor torques at a pose',
        description='Evaluate the robot model at one state: inverse kinematics, Jacobian '
                    '(Eq. 32), mass matrix, velocity products and gravity (Eq. 56-58), '
                    'tension distribution (-J^T f = M X_ddot + c + G) and motor torques '
                    '(Eq. 60).')
    _pose_argument(model, '--pose', 'pose x y z [m] psi theta [rad]', True)
    _pose_argument(model, '--vel', 'pose rates (default zero) [m/s, rad/s]', False)
    _pose_argument(model, '--acc', 'pose accelerations (default zero) [m/s^2, rad/s^2]',
                   False)
    _add_common(model)
    model.set_defaults(func=run_model)

    ik = add_parser(subparsers, 'ik', help='inverse kinematics: cable lengths of a pose',
                    description='Cable lengths of a pose, Eq. (9).')
    _pose_argument(ik, '--pose', 'pose x y z [m] psi theta [rad]', True)
    _add_common(ik)
    ik.set_defaults(func=run_ik)

    fk = add_parser(subparsers, 'fk', help='forward kinematics: pose from 8 cable lengths',
                    description='Closed-form forward kinematics, Eq. (10-23), '
                                'refined by Gauss-Newton on all 8 lengths.')
    fk.add_argument('--lengths', nargs=8, type=positive_float, required=True,
                    metavar=('L1', 'L2', 'L3', 'L4', 'L13', 'L23', 'L33', 'L43'),
                    help='actuated cable lengths [m] in the order l1 l2 l3 l4 l13 l23 l33 l43')
    fk.add_argument('--no-refine', action='store_true',
                    help='closed form only (no Gauss-Newton refinement)')
    fk.add_argument('--candidates', action='store_true',
                    help='also list every branch combination of Eq. (20)-(21)')
    _add_common(fk)
    fk.set_defaults(func=run_fk)


def _load(args):
    return load_robot_params(getattr(args, 'params', None))


def _rates_to_si(values, units):
    if values is None:
        return np.zeros(5)
    return units.pose_to_si(values)


def _table(rows, header):
    widths = [max(len(str(r[k])) for r in rows + [header]) for k in range(len(header))]
    lines = ['  '.join(str(h).rjust(w) for h, w in zip(header, widths))]
    for row in rows:
        lines.append('  '.join(str(v).rjust(w) for v, w in zip(row, widths)))
    return '\n'.join(lines)


def _matrix_text(name, matrix, unit):
    lines = ['%s [%s]:' % (name, unit)]
    for row in np.atleast_2d(matrix):
        lines.append('  ' + ' '.join('%11.5g' % v for v in row))
    return '\n'.join(lines)


def model_report(q, qd, qdd, params):
    """
    Return the model quantities at one state as a JSON-ready dict (SI units).

    Parameters
    ----------
    q, qd, qdd : ndarray, shape (5,)
        Pose [m, rad], rates [m/s, rad/s], accelerations [m/s^2, rad/s^2].
    params : RobotParams
        Robot parameters.

    Returns
    -------
    dict
        Keys name their units, e.g. ``cable_lengths_m``.

    """
    lengths = cable_lengths(q, params)
    l_dot = cable_velocities(q, qd, params)
    l_ddot = cable_accelerations(q, qd, qdd, params)
    jac = jacobian(q, params)
    mass, coriolis, gravity = dynamics_terms(q, qd, params)
    wrench = mass @ generalized_coordinates(qdd) + coriolis + gravity
    solution = distribute_tensions(jac, wrench, params.f_min, params.f_max)
    torques = motor_torques(l_dot, l_ddot, solution.tensions, params)
    return {
        'pose': dict(zip(POSE_COORDINATES, map(float, q))),
        'phi_rad': float(end_effector_angle(q[3], q[4], params)),
        'joint_names': list(JOINT_NAMES),
        'cable_lengths_m': lengths.tolist(),
        'physical_cable_names': list(PHYSICAL_CABLE_NAMES),
        'physical_cable_lengths_m': physical_cable_lengths(q, params).reshape(12).tolist(),
        'cable_velocities_m_s': l_dot.tolist(),
        'cable_accelerations_m_s2': l_ddot.tolist(),
        'jacobian': jac.tolist(),
        'mass_matrix': mass.tolist(),
        'coriolis_vector': coriolis.tolist(),
        'gravity_vector': gravity.tolist(),
        'platform_wrench': wrench.tolist(),
        'tensions_N': solution.tensions.tolist(),
        'tensions_feasible': bool(solution.feasible),
        'tension_margin_N': solution.margin,
        'tension_violated': list(solution.violated) if solution.violated else None,
        'tension_method': solution.method,
        'tension_message': solution.message,
        'motor_torques_Nm': torques.tolist(),
    }


def _quiet_overflow(run):
    """Run without numpy's overflow warnings: the model refuses non-finite results itself."""
    @functools.wraps(run)
    def quiet(args):
        with np.errstate(over='ignore', invalid='ignore', divide='ignore'):
            return run(args)
    return quiet


@_quiet_overflow
def run_model(args):
    """Print the model at ``--pose`` (and ``--vel``, ``--acc``); return 0."""
    units = _Units(args)
    params = _load(args)
    q = units.pose_to_si(args.pose)
    qd = _rates_to_si(args.vel, units)
    qdd = _rates_to_si(args.acc, units)
    report = model_report(q, qd, qdd, params)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print('pose: %s [%s]' % (' '.join('%.6g' % v for v in units.pose_from_si(q)),
                             ', '.join(units.pose_units())))
    print('phi = %.6g %s (Eq. 6)' % (report['phi_rad'] / units.angle, units.angle_name))
    rows = [(name, '%.6f' % (l / units.length), '%.6g' % (v / units.length),
             '%.6g' % (a / units.length), '%.4f' % f, '%.5f' % t)
            for name, l, v, a, f, t in zip(JOINT_NAMES, report['cable_lengths_m'],
                                           report['cable_velocities_m_s'],
                                           report['cable_accelerations_m_s2'],
                                           report['tensions_N'], report['motor_torques_Nm'])]
    ul = units.length_name
    print(_table(rows, ('cable', 'l [%s]' % ul, 'l_dot [%s/s]' % ul, 'l_ddot [%s/s^2]' % ul,
                        'f [N]', 'tau [N m]')))
    print('tensions: %s' % report['tension_message'])
    print(_matrix_text('J (Eq. 32, columns x y z wx wy psi theta)', report['jacobian'], '-, m'))
    print(_matrix_text('M (Eq. 56)', report['mass_matrix'], 'kg, kg m, kg m^2'))
    print(_matrix_text('c (velocity products)', report['coriolis_vector'], 'N, N m'))
    print(_matrix_text('G (Eq. 58)', report['gravity_vector'], 'N, N m'))
    print(_matrix_text('M X_ddot + c + G', report['platform_wrench'], 'N, N m'))
    return 0


@_quiet_overflow
def run_ik(args):
    """Print the cable lengths at ``--pose``; return 0."""
    units = _Units(args)
    params = _load(args)
    q = units.pose_to_si(args.pose)
    lengths = cable_lengths(q, params)
    physical = physical_cable_lengths(q, params).reshape(12)
    phi = float(end_effector_angle(q[3], q[4], params))
    if args.json:
        print(json.dumps({
            'pose': dict(zip(POSE_COORDINATES, map(float, q))), 'phi_rad': phi,
            'joint_names': list(JOINT_NAMES), 'cable_lengths_m': lengths.tolist(),
            'physical_cable_names': list(PHYSICAL_CABLE_NAMES),
            'physical_cable_lengths_m': physical.tolist()}, indent=2))
        return 0
    print(_table([(n, '%.6f' % (v / units.length)) for n, v in zip(JOINT_NAMES, lengths)],
                 ('cable', 'length [%s]' % units.length_name)))
    print('phi = %.6g %s (Eq. 6)' % (phi / units.angle, units.angle_name))
    return 0


@_quiet_overflow
def run_fk(args):
    """Print the pose that produces ``--lengths``; return 0 (errors raise ValueError)."""
    units = _Units(args)
    params = _load(args)
    lengths = np.array(args.lengths, dtype=float) * units.length
    result = forward_kinematics(lengths, params, refine=not args.no_refine)
    if args.json:
        out = {
            'pose': dict(zip(POSE_COORDINATES, map(float, result.pose))),
            'phi_rad': result.phi, 'residual_m': result.residual.tolist(),
            'rms_m': result.rms, 'mismatch_m': result.mismatch,
            'branch': list(result.branch), 'iterations': result.iterations,
        }
        if args.candidates:
            out['candidates'] = [
                {'pose': dict(zip(POSE_COORDINATES, map(float, c.pose))),
                 'branch': list(c.branch), 'mismatch_m': c.mismatch, 'plausible': c.plausible}
                for c in result.candidates]
        print(json.dumps(out, indent=2))
        return 0
    values = units.pose_from_si(result.pose)
    rows = [(n, '%.6f' % v, u)
            for n, v, u in zip(POSE_COORDINATES, values, units.pose_units())]
    print(_table(rows, ('coordinate', 'value', 'unit')))
    print('phi = %.6g %s (Eq. 6)' % (result.phi / units.angle, units.angle_name))
    print('residual rms = %.3g %s, sub-platform mismatch = %.3g %s, branch %s, '
          '%d Gauss-Newton iterations'
          % (result.rms / units.length, units.length_name, result.mismatch / units.length,
             units.length_name, result.branch, result.iterations))
    if args.candidates:
        for c in result.candidates:
            print('  candidate %s: %s  mismatch %.3g %s%s'
                  % (c.branch, ' '.join('%.6g' % v for v in units.pose_from_si(c.pose)),
                     c.mismatch / units.length, units.length_name,
                     '' if c.plausible else '  (implausible)'))
    return 0
