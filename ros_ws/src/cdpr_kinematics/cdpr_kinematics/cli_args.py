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
The command line's validation layer: argument types and parsers of every ``cdpr`` CLI.

Argument types (for ``type=`` of ``add_argument``) check what the terminal gives
with :mod:`cdpr_kinematics.validation` and raise
``argparse.ArgumentTypeError``, so that argparse names the option in its error
(``argument --rate: value must be finite, got inf``) and exits with status 2:

- :func:`finite_float`: any finite number;
- :func:`positive_float`: finite and > 0 (rates, spacings, periods);
- :func:`non_negative_float`: finite and >= 0 (durations and limits where 0 means
  "default");
- :func:`real_type` (``low``, ``high``, open or closed): a finite number in a range;
- :func:`integer_type` (``low``, ``high``) and :func:`positive_int` (>= 1).

Negative numbers: argparse reads ``-1e-3`` (and ``-inf``) as an option, because
its pattern of a negative number has no exponent. :func:`accept_negative_numbers`
replaces that pattern of a parser, and :func:`add_parser` creates a subcommand
parser with it; every ``cdpr`` parser is made by one of them, so negative
coordinates are ordinary input everywhere (``--pose -1e-3 0 0 0 1.5708``).

Subcommands: each ``*_cli`` module of a package has ``register(subparsers)``;
:func:`command_parser` composes the modules it is given and :func:`run_command`
runs the chosen subcommand with the one error rule of the ``cdpr`` command (bad
input or unreadable files: one line on stderr, status 2). ``cdpr`` itself
(``cdpr_bringup.cli``) composes every package's modules; a package's tests compose
only its own.
"""

import argparse
import importlib
import re
import sys

from cdpr_kinematics.validation import integer, real

__all__ = [
    'accept_negative_numbers', 'add_parser', 'ArgumentParser', 'finite_float', 'integer_type',
    'NEGATIVE_NUMBER', 'non_negative_float', 'one_line', 'positive_float', 'positive_int',
    'real_type',
]

#: What argparse must take as a (negative) number, not as an option: decimals with
#: an optional exponent, and -inf / -nan (refused later as not finite, by name).
NEGATIVE_NUMBER = re.compile(
    r'^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$', re.IGNORECASE)


def accept_negative_numbers(parser):
    """Make ``parser`` read ``-1e-3``, ``-2.5E+2`` or ``-inf`` as values; return it."""
    # argparse keeps the pattern in this attribute (CPython 3.8 - 3.13).
    parser._negative_number_matcher = NEGATIVE_NUMBER
    return parser


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` that takes exponent negative numbers as values."""

    def __init__(self, *args, **kwargs):
        """Create the parser (its subcommand parsers are of this class too)."""
        super().__init__(*args, **kwargs)
        accept_negative_numbers(self)


def add_parser(subparsers, name, **kwargs):
    """Add the subcommand ``name`` to ``subparsers``; negative numbers are values in it."""
    return accept_negative_numbers(subparsers.add_parser(name, **kwargs))


def command_parser(modules, **kwargs):
    """
    Return an :class:`ArgumentParser` with the subcommands of ``modules``.

    ``modules`` are module names, each with ``register(subparsers)`` that adds its
    subcommands with ``set_defaults(func=callable)`` (the callable takes the parsed
    arguments and returns the exit status); ``kwargs`` go to the parser.
    """
    parser = ArgumentParser(**kwargs)
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    for name in modules:
        importlib.import_module(name).register(subparsers)
    return parser


def run_command(parser, argv=None):
    """
    Parse ``argv`` with ``parser`` (:func:`command_parser`), run the subcommand.

    Return its exit status; 2 (1 for a command group without its subcommand) with
    the help when no subcommand is given, and 2 with a one-line message on stderr
    when the subcommand raises ``ValueError`` or ``OSError`` (bad input, unreadable
    files; no traceback).
    """
    args = parser.parse_args(argv)
    if getattr(args, 'func', None) is None:
        parser.print_help()
        return 2 if args.command is None else 1
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as error:
        print('%s %s: error: %s' % (parser.prog, args.command, one_line(error)),
              file=sys.stderr)
        return 2


def one_line(error):
    """Return the message of ``error`` on one line (YAML and MCAP errors span several)."""
    text = ' '.join(part.strip() for part in str(error).splitlines() if part.strip())
    return text or type(error).__name__


def _number(text):
    """Parse ``text`` as a float (numbers given as numbers are kept as they are)."""
    if isinstance(text, str):
        try:
            return float(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError('expected a number, got %r' % text) from None
    return text


def real_type(low=None, high=None, low_open=False, high_open=False, name='number'):
    """
    Return an argparse type: a finite float in the range (see :func:`validation.real`).

    ``name`` is what argparse's own messages call the type.
    """
    def convert(text):
        return real('value', _number(text), error=argparse.ArgumentTypeError, low=low,
                    high=high, low_open=low_open, high_open=high_open)
    convert.__name__ = name
    return convert


def integer_type(low=None, high=None, name='integer'):
    """Return an argparse type: an integer in ``[low, high]`` (``3.0`` is refused)."""
    def convert(text):
        if isinstance(text, str):
            try:
                text = int(text.strip(), 10)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    'expected an integer, got %r' % text) from None
        return integer('value', text, error=argparse.ArgumentTypeError, low=low, high=high)
    convert.__name__ = name
    return convert


#: Any finite number.
finite_float = real_type(name='finite number')
#: A finite number > 0.
positive_float = real_type(low=0.0, low_open=True, name='positive number')
#: A finite number >= 0.
non_negative_float = real_type(low=0.0, name='non-negative number')
#: An integer >= 1.
positive_int = integer_type(low=1, name='positive integer')
