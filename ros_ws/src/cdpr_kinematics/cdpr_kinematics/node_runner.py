# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
The ``main()`` of every node executable of the stack, written once.

Jazzy's shape (rclpy examples): init, spin inside ``try``, return quietly on
``KeyboardInterrupt``/``ExternalShutdownException``, and in ``finally``
destroy the node and ``rclpy.try_shutdown()`` (no ``with rclpy.init()`` in
Jazzy). A ``ValueError`` from the constructor is a bad parameter: one clear
line on stderr and exit status 1, before anything moves.
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException


def run_node(node_class, executable, args=None, executor_class=None):
    """
    Create ``node_class()``, spin it until shutdown, return the exit status.

    Parameters
    ----------
    node_class : type
        The rclpy ``Node`` subclass; constructed without arguments.
    executable : str
        Name of the executable, the prefix of the error line.
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (None: ``sys.argv``).
    executor_class : type, optional
        Executor to spin with, created after ``rclpy.init`` (None:
        ``rclpy.spin``, a single-threaded executor).

    Returns
    -------
    int
        0 after a normal shutdown, 1 for bad parameters.

    """
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = node_class()
        if executor_class is None:
            rclpy.spin(node)
        else:
            executor = executor_class()
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:  # bad parameters: one clear line, no motion, exit 1
        print('%s: %s' % (executable, error), file=sys.stderr)
        status = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
