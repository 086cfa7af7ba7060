# The paper's Figure 8(A): a 1 m step, taking off from the ground.
# Paper: rise 1.15 s, settling 1.94 s, no overshoot (fuzzy PD).
mission:
  description: "1 m step from the ground (paper Figure 8A)"
  duration_s: 10.0
  initial_position_m: [-1.0, 0.0, 0.0]   # world ENU [m]; z = 0 is on the ground
  setpoint_m: 1.0
  gust: null
