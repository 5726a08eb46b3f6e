# Pose of the Schoenflies platform of the cable-driven parallel robot.
#
# Position of the platform reference point P in the base frame cdpr_base
# (origin O at the centre of the base cuboid), the Schoenflies rotation psi
# about the vertical axis and the internal angle theta between the two
# sub-platforms, plus the derived end-effector angle phi (paper Eq. 6).

float64 x      # [m] position of P along x of cdpr_base
float64 y      # [m] position of P along y of cdpr_base
float64 z      # [m] position of P along z of cdpr_base
float64 psi    # [rad] rotation of the platform about z (bisectrix of the sub-platform angles)
float64 theta  # [rad] relative angle between the two sub-platforms
float64 phi    # [rad] end-effector angle derived from psi and theta through the gearbox, Eq. 6
