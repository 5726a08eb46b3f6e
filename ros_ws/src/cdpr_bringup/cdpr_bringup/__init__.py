# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""Launch, configuration and the cdpr command-line tool of the Schoenflies CDPR."""

__version__ = '0.1.0'
