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
"""Exceptions of the workspace analysis (all are ``ValueError`` subclasses)."""


class WorkspaceError(ValueError):
    """Bad input to the workspace analysis; the message names it and the allowed range."""


class AccelerationBoxError(WorkspaceError):
    """An acceleration box of Eq. (61) that is malformed (shape, NaN, lower > upper)."""


class TensionLimitsError(WorkspaceError):
    """Cable tension limits of Eq. (62) that are malformed (shape, NaN, f_min > f_max)."""


class CentreError(WorkspaceError):
    """A hull centre that is outside the base cuboid or not itself feasible."""
