# CAN configuration of the Schoenflies CDPR prototype (cdpr_hw_can).
# ROS 2 parameter file: doubles are written with a decimal point.
#
# Bus layout: a classic 1 Mbit/s bus at 1 kHz carries one SYNC plus, per drive,
# RPDO1 (4 B) + TPDO1 (6 B) + TPDO2 (4 B) = 305 bits worst case per cycle, so two
# drives per bus (66.5 % + heartbeats) fit under the 70 % ceiling, three do not.
# `cdpr can busload --json` prints the table.
/**:
  ros__parameters:
    interface: 'socketcan'        # any python-can interface ('virtual', 'udp_multicast', ...)
    bus_names: ['can0', 'can1', 'can2', 'can3']
    channels: ['can0', 'can1', 'can2', 'can3']   # python-can channel of each bus
    bitrate: 1000000              # [bit/s]
    rate_hz: 1000.0               # SYNC / control rate [Hz]
    load_ceiling_percent: 70.0    # refuse configurations above this worst-case load
    sync_mode: 'periodic'         # 'periodic': kernel broadcast manager; 'bridge': write() sends SYNC
    heartbeat_producer_ms: 100    # 0x1017 of every drive [ms]
    heartbeat_consumer_factor: 3.0   # heartbeat lost after factor * producer time
    watchdog_cycles: 10           # no write() for this many cycles -> quick stop
    stale_cycles: 3               # TPDOs older than this many periods are ignored
    sdo_timeout: 0.3              # [s]
    enable_timeout: 1.0           # CiA 402 enable / fault reset wait [s]
    fault_reset_retries: 3
    calibration_file: '~/.local/share/cdpr/can_calibration.json'
    # Home pose (x, y, z, psi, theta) [m, m, m, rad, rad]: theta = theta20 - theta10.
    home_pose: [0.0, 0.0, 0.0, 0.0, 1.5707963267948966]
    drives:
      joints: ['cable_1', 'cable_2', 'cable_3', 'cable_4',
               'cable_13', 'cable_23', 'cable_33', 'cable_43']
      node_ids: [1, 2, 3, 4, 5, 6, 7, 8]
      buses: ['can0', 'can0', 'can1', 'can1', 'can2', 'can2', 'can3', 'can3']
      direction_signs: [1, -1, 1, -1, 1, -1, 1, -1]
      rated_torque_nm: [1.27, 1.27, 1.27, 1.27, 1.27, 1.27, 1.27, 1.27]
      counts_per_rev: [131072, 131072, 131072, 131072, 131072, 131072, 131072, 131072]
      gear_ratios: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      torque_limit_nm: [2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5]
      # EDS / DCF (CiA 306) of each drive: the bridge's object dictionary.  Relative
      # paths: next to this file, then the package's config/.  A real drive: its
      # vendor's EDS, and its identity below (cdpr_bringup README, "Real drives").
      eds: ['cdpr_sim_drive.eds', 'cdpr_sim_drive.eds', 'cdpr_sim_drive.eds',
            'cdpr_sim_drive.eds', 'cdpr_sim_drive.eds', 'cdpr_sim_drive.eds',
            'cdpr_sim_drive.eds', 'cdpr_sim_drive.eds']
      # Identity 0x1018 expected at boot (decimal; ROS 2 integers): a node that
      # answers another one is refused. Vendor-ID 0 (none), product code
      # 0x0CD9402A, revision 0x00010000: the simulated drive (cdpr_sim_drive.eds).
      vendor_ids: [0, 0, 0, 0, 0, 0, 0, 0]
      product_codes: [215564330, 215564330, 215564330, 215564330,
                      215564330, 215564330, 215564330, 215564330]
      revision_numbers: [65536, 65536, 65536, 65536, 65536, 65536, 65536, 65536]
    imu:
      enabled: true               # LPMS-IG1 CAN output (CANopen-style TPDOs)
      bus: 'can3'
      node_id: 32                 # 0x20: no drive uses it
      rate_hz: 100.0
      frames_per_sample: 1        # quaternion TPDO only
