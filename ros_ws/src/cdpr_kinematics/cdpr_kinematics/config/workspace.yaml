# Workspace analysis of the Schoenflies CDPR (Section 5 of the paper), ROS 2
# parameter file, SI units. Read by cdpr_kinematics.workspace.config and by
# `cdpr workspace`; command-line options override these values. Every double
# has a decimal point (rclpy parameters are statically typed).
/**:
  ros__parameters:
    workspace:
      orientation:
        psi: 0.0                      # [rad] platform orientation of the analysis (paper: 0)
        theta: 1.5707963267948966     # [rad] internal angle (paper: pi/2)
      hull:
        directions: 642               # rays: icosphere vertex count 12, 42, 162, 642, 2562
        accuracy: 0.001               # [m] largest bracket width of a boundary point
        step: 0.02                    # [m] coarse line-search step along a ray
      collisions:
        enabled: true                 # n_c = 0 of Eq. (63)
        # [m] smallest distance of two cable axes; a cable axis and a plate
        # need half of it (a cable of diameter `clearance`). 0.0 is the paper's
        # criterion of Table 2 and Fig. 6: n_c counts cable centre lines that
        # touch each other or the platform (the paper gives no cable diameter).
        # The volumes depend on it (cables 13 and 22 pass about 15 mm apart at
        # the centre, by the offset dL_B): see the README. The robot's goal
        # check uses robot.cables.diameter instead (`cdpr workspace
        # --cable-diameter` for that setting).
        clearance: 0.0
      cables:
        # Tension bounds of the actuated cables, Eq. (62) (Table 1: 0 N and 50 N).
        f_min: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]          # [N]
        f_max: [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]  # [N]
      # Acceleration boxes of Eq. (61) over (x_dd, y_dd, z_dd, psi_dd, theta_dd)
      # [m/s^2, m/s^2, m/s^2, rad/s^2, rad/s^2]. The four presets of Eq. (64):
      # 1500 mm/s^2 = 1.5 m/s^2; 150 rad/s^2 as printed.
      scenarios:
        names: ['scenario_1', 'scenario_2', 'scenario_3', 'scenario_4']
        scenario_1:
          description: 'static (wrench-feasible) workspace'
          acceleration_min: [0.0, 0.0, 0.0, 0.0, 0.0]
          acceleration_max: [0.0, 0.0, 0.0, 0.0, 0.0]
        scenario_2:
          description: 'linear accelerations |p_dd| <= 1.5 m/s^2'
          acceleration_min: [-1.5, -1.5, -1.5, 0.0, 0.0]
          acceleration_max: [1.5, 1.5, 1.5, 0.0, 0.0]
        scenario_3:
          description: 'angular accelerations |alpha_dd| <= 150 rad/s^2'
          acceleration_min: [0.0, 0.0, 0.0, -150.0, -150.0]
          acceleration_max: [0.0, 0.0, 0.0, 150.0, 150.0]
        scenario_4:
          description: 'linear 1.5 m/s^2 and angular 150 rad/s^2 accelerations'
          acceleration_min: [-1.5, -1.5, -1.5, -150.0, -150.0]
          acceleration_max: [1.5, 1.5, 1.5, 150.0, 150.0]
