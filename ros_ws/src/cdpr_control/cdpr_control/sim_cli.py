# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""Subcommands of ``cdpr`` contributed by this package (filled in by its issue)."""


def register(subparsers):
    """Add this module's subcommands to the ``cdpr`` parser (none yet)."""
