# Simulation of the Schoenflies CDPR (ROS 2 parameter file, SI units).
#
# plant:    the simulated robot (cdpr_simulation.simulated_robot): cables, encoders,
#           IMU, integration.
# mismatch: presets of how the plant differs from the controller's model
#           (selected with `cdpr sim ... --mismatch NAME`).
# offline:  the offline run of the whole stack (cdpr_simulation.offline_stack).
#
# Doubles carry a decimal point (ROS 2 parameters are statically typed).
/**:
  ros__parameters:
    plant:
      # Elastic, unilateral cables: f = max(0, k (l - l0) + d (l_dot - l0_dot)),
      # k = EA / (l0 + dead_length), d = damping_time * k (Kelvin-Voigt).
      # 5e+4 N: a 1.5 mm Dyneema (UHMWPE) braid, ~1.8 mm^2 at an effective
      # modulus of ~30 GPa under working loads.
      cable_axial_stiffness: 5.0e+4        # [N] E*A of one cable
      cable_dead_length: 1.0              # [m] cable from the winch drum to the exit point A_ij
      cable_damping_time: 1.5e-4          # [s] d = damping_time * k (~5 % damping at 100 Hz)
      encoder_counts_per_revolution: 10000  # [1] 2500-line incremental encoder, x4
      imu_noise_std: 0.0017               # [rad] white noise of the yaw (0.1 deg)
      imu_bias: 0.0087                    # [rad] yaw bias (0.5 deg residual alignment)
      imu_bias_random_walk: 0.0           # [rad/sqrt(s)] bias drift (0 = constant)
      max_substep: 5.0e-4                 # [s] upper bound of the integration substep
      substep_omega_dt: 0.8               # [1] omega_max * h bound that chooses the substep
      rigid_body_period: 0.01             # [s] refresh of M, c, G (0 = every step)
    mismatch:
      # Each relative error is applied with a random sign (seeded), so its size is exact.
      # attachment_distribution: sphere (default; every distinct point moved by exactly
      # attachment_error) or ball (see geometry-1mm). home_length_error: encoder zero
      # errors [m] (default 0). homing_pose: where the encoders are homed (default: the
      # start pose of each run).
      none:
        mass_error: 0.0                   # [1] m_p1, m_p2, m_ee
        inertia_error: 0.0                # [1] I_c1, I_c2, I_ce
        motor_inertia_error: 0.0          # [1] I_m per axis
        friction_error: 0.0               # [1] K_c, K_v per axis
        attachment_error: 0.0             # [m] offset of every attachment point (radius)
        com_offset: 0.0                   # [m] horizontal offset of every centre of mass
        cable_axial_stiffness: 5.0e+5      # [N] rigid-ish: 10x stiffer, ~4 um stretch per N
        cable_damping_time: 5.0e-5        # [s]
      default:
        mass_error: 0.1
        inertia_error: 0.1
        motor_inertia_error: 0.1
        friction_error: 0.3
        # 0.5 mm on every point (exactly): the preset of the README's circle figures.
        # It was chosen when the PID still acted on all 8 length errors (at 1 mm its
        # integral slackened cables); the range-projected PID (controller.pid.
        # error_projection) holds 3 mm (geometry-3mm, 50 seeds without slack).
        attachment_error: 0.0005
        com_offset: 0.002
        cable_axial_stiffness: 5.0e+4
        cable_damping_time: 1.5e-4
      # A hand-built prototype: every distinct attachment point (8 base eyelets, 8
      # platform points; coincident points of Eq. 1-2 move together) off by a random
      # offset uniform in the ball of radius attachment_error, and every encoder zero
      # off by delta_k uniform in [-home_length_error, home_length_error] (one per
      # motor). The 7 components no encoder sees (gauges) are removed from the drawn
      # offsets, as a real frame is defined by its measured anchors: a common
      # translation (3) and z-rotation (1) of the base anchors, a common vertical
      # shift (1) and a z-rotation per sub-platform (2) of the platform points,
      # least squares on the 8 actuated cables' anchors, then all offsets scaled so
      # that none exceeds the radius (cdpr_simulation.simulation_config). The encoders
      # are homed at homing_pose (the centre of the circle, Eq. 65) with the nominal
      # model, so the encoder zeros belong to the plant, not to the run. Mass,
      # inertia and friction errors as in `default`. The true geometry is recorded
      # (MCAP metadata `cdpr_simulation_truth`, summary.json `truth`).
      geometry-1mm:
        mass_error: 0.1
        inertia_error: 0.1
        motor_inertia_error: 0.1
        friction_error: 0.3
        attachment_error: 0.001           # [m] radius of the ball of each point's offset
        attachment_distribution: ball     # uniform in the ball, gauges removed
        home_length_error: 0.001          # [m] bound of each encoder zero error
        homing_pose: [0.0, 0.0, 0.1, 0.0, 1.5707963267948966]   # [m, m, m, rad, rad]
        com_offset: 0.002
        cable_axial_stiffness: 5.0e+4
        cable_damping_time: 1.5e-4
      geometry-3mm:
        mass_error: 0.1
        inertia_error: 0.1
        motor_inertia_error: 0.1
        friction_error: 0.3
        attachment_error: 0.003
        attachment_distribution: ball
        home_length_error: 0.003
        homing_pose: [0.0, 0.0, 0.1, 0.0, 1.5707963267948966]
        com_offset: 0.002
        cable_axial_stiffness: 5.0e+4
        cable_damping_time: 1.5e-4
    offline:
      settle_time: 0.5                    # [s] hold at the start pose before the motion
      final_hold_time: 0.3                # [s] hold at the end pose after the motion
      control_rate: 1000.0                # [Hz] controller, plant step, joint states
      fk_rate: 1000.0                     # [Hz] forward kinematics and cdpr/pose: every cycle
                                          # (warm-started Gauss-Newton, closed form as fallback)
      imu_rate: 250.0                     # [Hz] cdpr/imu and cdpr/end_effector_angle
      tension_rate: 250.0                 # [Hz] cdpr/cable_tensions (ground truth)
      diagnostics_rate: 1.0               # [Hz] /diagnostics
      mismatch_seed: 1                    # seed of the mismatch signs and offsets
