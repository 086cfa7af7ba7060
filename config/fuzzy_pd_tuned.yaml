# Fuzzy PD sets tuned on the nonlinear plant (headless loop, QuadSim at 2 ms): differential
# evolution, then a local polish; see docs/tuning.md. Use as a second params file:
#   controller_node --ros-args --params-file config/hover.yaml --params-file config/fuzzy_pd_tuned.yaml
# Five sets NB, NS, Z, PS, PB in the P part (5 breakpoints), three in the D part.
# Produced by:
#   1. hover_tune --scenario hover_8m_gust --scenario step_1m --popsize 6 --generations 40 --out config/fuzzy_pd_tuned.yaml
#      (cost 2.6468 after generation 27/40, interrupted by Ctrl-C; --generations 27 replays it;
#       the previous preset, git history)
#   2. hover_tune --polish --start-from config/fuzzy_pd_tuned.yaml --polish-overshoot 0.9 --out runs/polished_m.yaml
#      (start = the set of step 1; polish cost 1.0713 after iteration 12/40, 3457 sets flown;
#       deterministic) and the result copied here with this header.
# Targets (docs/tuning.md): both met -- settling <= 1.1 x bound, overshoot <= 1 %, gust <= 0.5 m.
# Monte-Carlo (1000 draws) not re-run for this set; the numbers in docs/tuning.md are the step-1 set's.
# Verified with headless.fly (2 % band; bound = time-optimal climb under the rotor limits):
#   hover_8m_gust: settling 3.186 s = 1.022 x bound, overshoot 0.56 %, ITAE 15.024, saturation switches 7, gust deviation 0.014 m
#   step_1m: settling 1.179 s = 1.070 x bound, overshoot 0.90 %, ITAE 0.241, saturation switches 1
/**/controller_node:
  ros__parameters:
    controller: fuzzy_pd
    fuzzy_pd:
      error_range_m: 6.7437
      error_points_m: [-0.834777, -0.0265081, 0.0, 0.504289, 6.7437]
      p_output_range_rad_s: 596.382
      p_output_points_rad_s: [-596.382, -324.178, 0.0, 332.162, 471.188]
      error_rate_range_m_s: 1.69887
      error_rate_points_m_s: [-1.69887, 0.0, 1.257]
      d_output_range_rad_s: 422.886
      d_output_points_rad_s: [-422.886, 0.0, 313.856]
      defuzz: height
      rate_cutoff_hz: 10.0
