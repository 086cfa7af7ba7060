# The paper's Figure 8(B): start at (x, y) = (-1, 0) on the ground, climb to
# 8 m, an upward vertical gust at t = 15 s for 2 s, 30 s in all.
# Paper: fuzzy rise 4.02 s, settling 8.975 s, pushed up ~1 m by the gust;
# PD loop shaping rise 5.804 s, settling 13.9 s.
mission:
  description: "climb to 8 m, upward gust at 15 s for 2 s (paper Figure 8B)"
  duration_s: 30.0
  initial_position_m: [-1.0, 0.0, 0.0]   # world ENU [m]
  setpoint_m: 8.0
  gust:
    start_s: 15.0
    duration_s: 2.0
    speed_m_s: 6.5      # upward [m/s]: pushes fuzzy_pd 1.0 m as in the paper (README "Gusts")
    shape: constant
