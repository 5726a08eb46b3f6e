# Joint-space controller of the Schoenflies CDPR, ROS 2 parameter file (SI units).
# Read by cdpr_control.controller_config.load_controller_config and declared by the
# controller node (names controller.pid.kp, ...). Every double has a decimal point:
# rclpy parameters are statically typed. PID gains map cable-length error [m] to
# motor torque [N m]; r_w = 0.03 m, so 1 N m at the motor is 33 N on the cable.
/**:
  ros__parameters:
    controller:
      rate: 1000.0                   # [Hz] control rate (paper: 1 kHz)
      pid:
        kp: 100.0                    # [N m/m]
        ki: 500.0                    # [N m/(m s)]
        kd: 2.0                      # [N m s/m]
        derivative_on: error         # error | measurement
        derivative_filter_time: 0.002   # [s] first-order filter of the D term
        anti_windup: back_calculation   # conditional | back_calculation
        tracking_time: 0.02          # [s] back-calculation time constant
        integral_limit: 0.3          # [N m] bound of the integral term
        # range: the PID acts on the part of the length error that a pose can produce
        # (projection onto the range of dl/dq, 5 of 8 directions); the other 3 are
        # geometric mismatch, held by the tension feedforward. none: on all of it.
        error_projection: range      # range | none
      feedforward:
        drive_train: true            # winch inertia + Coulomb/viscous friction, Eq. (60)
        tensions: true               # -r_w f_ff from dynamics + tension distribution
        friction_velocity: 0.002     # [m/s] tanh(l_dot / v) replaces sign(l_dot)
      limits:
        torque_max: 2.0              # [N m] per motor
        torque_rate_max: 200.0       # [N m/s]
        tension_tolerance: 3.0       # [N] guard: fault outside [f_min - tol, f_max + tol]
      safety:
        feedback_timeout_periods: 10     # periods without a new measurement -> fault
        stop_ramp_time: 0.3          # [s] stop: path deceleration + torque ramp to holding
        fault_ramp_time: 0.1         # [s] torque ramp to the holding torques after a fault
        estop_mode: hold             # hold (gravity-holding torques) | zero
        start_tolerance: 0.005       # [m] cable-length error accepted at a trajectory start
        # The set point and the first sample differ by up to start_tolerance (homing
        # errors, geometry): the difference leaves the reference smoothly (quintic)
        # over this time instead of in one step (a 3 mm step kicked cables slack).
        start_blend_time: 0.3        # [s] (0 = step)
