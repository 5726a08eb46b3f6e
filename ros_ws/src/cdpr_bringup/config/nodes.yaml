# Options of the node shells of the Schoenflies CDPR stack (ROS 2 parameter file).
# The robot model itself (Table 1) comes from cdpr_kinematics/config/robot.yaml,
# the controller gains from cdpr_control/config/controller.yaml, the CAN layout from
# cdpr_hw_can/config/can.yaml: this file holds only rates, limits and options of the
# nodes. Every double is written with a decimal point (parameters are statically typed).
# SI units: m, rad, s, Hz.
planner:
  ros__parameters:
    fk_rate: 50.0                    # [Hz] FK, pose/TF while moving; supervision of a motion
    idle_rate: 10.0                  # [Hz] pose/TF while the platform rests
    marker_rate: 10.0                # [Hz] RViz markers (0 = off)
    publish_tf: true                 # TF cdpr_base -> platform, sub-platforms, end-effector
    max_linear_velocity: 0.2         # [m/s] default limit of a goal
    max_angular_velocity: 0.5        # [rad/s]
    max_linear_acceleration: 0.5     # [m/s^2]
    max_angular_acceleration: 2.0    # [rad/s^2]
    goal_tolerance: 0.002            # [m] final position error for success
    settle_time: 0.5                 # [s] waiting after the end of the motion before judging
    start_timeout: 2.0               # [s] the controller may track this long past the planned end
    circle_duration: 5.0             # [s] the paper's circle, Eq. (65)
controller:
  ros__parameters:
    # The control rate is controller.rate of cdpr_control/config/controller.yaml; the
    # launch file sets `hardware` (sim | can) from sim:=auto|true|false.
    loop: thread                     # RealtimeLoop thread (timer: executor timer, tests only)
    realtime: true                   # try SCHED_FIFO + mlockall, warn and carry on if refused
    publish_rate: 100.0              # [Hz] sample batches (every cycle), state changes
    joint_state_rate: 50.0           # [Hz] the newest measurement on cdpr/joint_states
    diagnostics_period: 1.0          # [s] loop statistics on /diagnostics
sim_drive:                           # in the controller's process (hardware: sim)
  ros__parameters:
    tension_rate: 100.0              # [Hz] ground-truth cable tensions
    imu_rate: 100.0                  # [Hz] simulated end-effector IMU
    mismatch: default                # plant/model mismatch preset: none | default
    seed: 0                          # noise seed of encoder and IMU
drive_bridge:                        # in the controller's process (hardware: can)
  ros__parameters:
    diagnostics_period: 1.0          # [s] drive states and faults on /diagnostics
    # Starts unconfigured: the launch (autostart:=configure|true) or the user
    # (ros2 lifecycle set /drive_bridge configure|activate) drives its life cycle.
imu_listener:
  ros__parameters:
    # The IMU source (vendor driver topic, LP-BUS, CAN) is in cdpr_hw_can/config/imu.yaml;
    # in simulation the launch file points ros_topic at cdpr/imu.
    publish_rate: 50.0               # [Hz] EndEffectorAngle publication
