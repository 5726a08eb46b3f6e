# Robot parameters of the Schoenflies CDPR, ROS 2 parameter file (SI units).
# Source: Table 1 of the paper (mm -> m, kg cm^2 -> kg m^2), except the values
# marked "not in the paper". Every double has a decimal point: rclpy parameters
# are statically typed. Read by cdpr_kinematics.params.load_robot_params and by
# the nodes (parameter names robot.base.L_A1, ...).
/**:
  ros__parameters:
    robot:
      base:
        L_A1: 1.2            # [m] length of the base (Table 1: 1200 mm)
        L_A2: 1.2            # [m] width of the base (1200 mm)
        L_A3: 0.8            # [m] height of the base (800 mm)
      platform:
        L_B1: 0.12           # [m] length of the moving platform (120 mm)
        L_B2: 0.12           # [m] height of the moving platform (120 mm)
        dL_B: 0.0175         # [m] offset of the platform height (17.5 mm)
        eta: 4.25            # [-] amplification ratio of the gearbox
        theta10: -0.7853981633974483   # [rad] initial theta1 (-pi/4)
        theta20: 0.7853981633974483    # [rad] initial theta2 (pi/4)
        phi0: 0.0            # [rad] initial end-effector angle
        theta_min: 0.17453292519943295   # [rad] 10 deg, internal angle limit (not in the paper)
        theta_max: 2.9670597283903604    # [rad] 170 deg, internal angle limit (not in the paper)
      subplatform_1:
        mass: 0.6            # [kg]
        com: [0.0, 0.0, -0.075]          # [m] in frame T_p1 (-75 mm)
        inertia: [0.00012, 0.00025, 0.00044, 0.0, 0.0, 0.0]   # [kg m^2] xx yy zz xy xz yz (1.2 2.5 4.4 kg cm^2)
      subplatform_2:
        mass: 0.35           # [kg]
        com: [0.0, 0.0, -0.075]          # [m] in frame T_p2
        inertia: [0.00005, 0.00009, 0.00015, 0.0, 0.0, 0.0]   # [kg m^2] (0.5 0.9 1.5 kg cm^2)
      end_effector:
        mass: 0.18           # [kg]
        com: [0.0, 0.0, -0.1]            # [m] in frame T_ee (-100 mm)
        inertia: [0.00001, 0.00001, 0.00002, 0.0, 0.0, 0.0]   # [kg m^2] (0.1 0.1 0.2 kg cm^2)
      gravity: [0.0, 0.0, -9.81]         # [m/s^2] in frame T_A
      drive:
        # Winch radius: not in the paper; a 60 mm drum (r_w = 30 mm) on a small servo.
        winch_radius: [0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.03]   # [m]
        # Inertia about the motor axis: not in the paper. Rotor ~2e-5 kg m^2 plus an
        # aluminium drum ~5e-5 kg m^2 each; axes 1-4 drive two winches (parallel pair).
        motor_inertia: [0.00012, 0.00012, 0.00012, 0.00012, 0.00007, 0.00007, 0.00007, 0.00007]   # [kg m^2]
        coulomb_friction: [0.042, 0.042, 0.042, 0.042, 0.042, 0.042, 0.042, 0.042]   # [N m] K_c (Table 1)
        viscous_friction: [0.00053, 0.00053, 0.00053, 0.00053, 0.00053, 0.00053, 0.00053, 0.00053]   # [N m s/rad] K_v (Table 1)
      cables:
        # Tension bounds per actuated cable (Table 1); for a parallel pair the sum f_i1 + f_i2.
        f_min: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]          # [N]
        f_max: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]  # [N]
        # Cable length limits: not in the paper (longest diagonal of the base is 1.88 m).
        l_min: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05]  # [m]
        l_max: [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]          # [m]
        # Cable diameter: not in the paper; 2 mm, a usual braided UHMWPE line for a
        # 50 N cable. The planner's goal check and the controller's admission keep
        # two cable axes at least one diameter apart (the cables do not rub) and a
        # cable axis half a diameter from a sub-platform plate (the plate is the
        # plane rectangle of its attachment points, its thickness not modelled).
        diameter: 0.002      # [m]
      # Calibration (optional; all zero = the nominal geometry of Eq. 1-2, as here).
      # `cdpr calibrate` writes a complete robot file with this section; every node and
      # tool reads it. One row per actuated cable in JOINT_NAMES order
      # (l1, l2, l3, l4, l13, l23, l33, l43); |offset| <= 0.05 m.
      # calibration:
      #   # [m] added to the base anchor a_k in T_A (pair: midpoint of a_i1, a_i2;
      #   # single: a_i3), (8, 3) row-major: x1, y1, z1, x2, y2, z2, ...
      #   base_anchor_offsets: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      #                         0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      #   # [m] added to the platform anchor 0b_k in its sub-platform frame, before the
      #   # rotation R_z(theta_sub) of Eq. (3); may have a y component. (8, 3) row-major.
      #   platform_anchor_offsets: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      #                             0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      #   # [m] delta_k: the encoders report |a_k - p - R_z b_k| + delta_k (home-length error).
      #   length_offsets: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
