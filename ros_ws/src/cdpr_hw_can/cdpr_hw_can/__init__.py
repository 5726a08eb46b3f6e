# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
CiA 402 drive bridge, simulated drives and IMU listener of the Schoenflies CDPR.

SocketCAN CiA 402 servo-drive bridge, simulated CAN drives, simulated drive
node and LPMS-IG1 IMU listener.
"""
