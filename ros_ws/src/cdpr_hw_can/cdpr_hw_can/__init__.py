# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""SocketCAN CiA 402 servo-drive bridge, simulated CAN drives, simulated drive node and LPMS-IG1 IMU listener."""
