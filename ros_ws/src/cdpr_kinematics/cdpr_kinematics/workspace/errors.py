# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of the workspace analysis (all are ``ValueError`` subclasses)."""


class WorkspaceError(ValueError):
    """Bad input to the workspace analysis; the message names it and the allowed range."""


class AccelerationBoxError(WorkspaceError):
    """An acceleration box of Eq. (61) that is malformed (shape, NaN, lower > upper)."""


class TensionLimitsError(WorkspaceError):
    """Cable tension limits of Eq. (62) that are malformed (shape, NaN, f_min > f_max)."""


class CentreError(WorkspaceError):
    """A hull centre that is outside the base cuboid or not itself feasible."""
