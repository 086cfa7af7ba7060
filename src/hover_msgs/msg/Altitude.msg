# Height of the vehicle above the ground plane z = 0, REP 103 (world ENU, z up).
# Published by quad_sim/sim_node at its rate_hz; the controller differentiates
# altitude_m using header.stamp (sim or wall time of the sample).

std_msgs/Header header          # stamp: time of the sample; frame_id: "world"
float64 altitude_m              # body origin height above ground [m], positive up
float64 vertical_velocity_m_s   # dz/dt in the world frame [m/s], positive up
