# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Kinematics, dynamics and workspace of the Schoenflies CDPR.

Kinematics, dynamics, tension distribution and dynamic feasible workspace of
the Schoenflies CDPR (ROS-free cores) and the kinematics/planner node.
"""
