# Angular speeds of the four rotors [rad/s], always >= 0.
#
# Rotor order (Corke's quadrotor model, seen in the FLU body frame of REP 103):
#   index 0 = rotor 1: front (+x), spins counter-clockwise seen from above
#   index 1 = rotor 2: right (-y), spins clockwise
#   index 2 = rotor 3: back  (-x), spins counter-clockwise
#   index 3 = rotor 4: left  (+y), spins clockwise
# Thrust of rotor i is b * omega_i^2 along body +z.
#
# On the motor_speeds topic this is the controller's command; header.stamp
# equals the stamp of the Altitude sample it answers (so the sim can match
# command to step in lockstep mode).

std_msgs/Header header          # stamp: of the altitude sample answered; frame_id: "base_link"
float64[4] rotor_speeds_rad_s   # [rad/s], order as above
