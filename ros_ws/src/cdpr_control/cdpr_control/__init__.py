# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Joint-space control, trajectories and simulated robot of the Schoenflies CDPR.

1 kHz joint-space PID with friction, inertia and tension feedforward,
trajectories, real-time loop runner, simulated robot and offline run of the
stack.
"""
