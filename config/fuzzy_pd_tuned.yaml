# Fuzzy PD sets tuned on the nonlinear plant (headless loop, QuadSim at 2 ms), flown with the
# altitude observer (beyond the paper: observer rate, disturbance feed-forward, authority
# scheduling); see docs/tuning.md. Use as a second params file:
#   controller_node --ros-args --params-file config/hover.yaml --params-file config/fuzzy_pd_tuned.yaml
# Five sets NB, NS, Z, PS, PB in the P part (5 breakpoints), three in the D part.
# Produced by (each step starts from the preset the step before committed; git history):
#   1. hover_tune --scenario hover_8m_gust --scenario step_1m --popsize 6 --generations 27 --out config/fuzzy_pd_tuned.yaml
#   2. hover_tune --polish --start-from config/fuzzy_pd_tuned.yaml --polish-overshoot 0.9 --out config/fuzzy_pd_tuned.yaml
#      (the observer-free preset of commit 949cb22)
#   3. hover_tune --polish --start-from config/fuzzy_pd_tuned.yaml --observer-bandwidth 10 --disturbance-feedforward true
#        --authority-scheduling true --polish-overshoot 0.9 --polish-robust-draws 16 --polish-step 0.02
#        --polish-iterations 12 --out config/fuzzy_pd_tuned.yaml
#      (polish cost 1.1361 after iteration 12/12, 3457 sets flown, 16 Monte-Carlo draws per set; deterministic)
# Targets (docs/tuning.md): all met -- settling <= 1.1 x bound, overshoot <= 1 %, gust <= 0.5 m, and
# overshoot <= 5 % without saturation oscillation in 99.4 % of 1000 Monte-Carlo draws (seed 1).
# Verified with headless.fly (2 % band; bound = time-optimal climb under the rotor limits):
#   hover_8m_gust: settling 3.157 s = 1.013 x bound, overshoot 0.49 %, ITAE 14.729, saturation switches 7, gust deviation 0.100 m
#   step_1m: settling 1.182 s = 1.073 x bound, overshoot 0.90 %, ITAE 0.241, saturation switches 1
/**/controller_node:
  ros__parameters:
    controller: fuzzy_pd
    fuzzy_pd:
      error_range_m: 6.7437
      error_points_m: [-0.813899, -0.0258451, 0.0, 0.513664, 6.7437]
      p_output_range_rad_s: 636.998
      p_output_points_rad_s: [-636.998, -346.256, 0.0, 362.262, 509.693]
      error_rate_range_m_s: 1.69887
      error_rate_points_m_s: [-1.69887, 0.0, 1.257]
      d_output_range_rad_s: 457.643
      d_output_points_rad_s: [-457.643, 0.0, 331.064]
      defuzz: height
      rate_cutoff_hz: 10.0
      observer_bandwidth_rad_s: 10.0
      disturbance_feedforward: true
      authority_scheduling: true
