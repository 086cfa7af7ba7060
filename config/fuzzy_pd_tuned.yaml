# Fuzzy PD sets tuned on the nonlinear plant (headless loop, QuadSim at 2 ms) by
# differential evolution; see docs/tuning.md. Use as a second params file:
#   controller_node --ros-args --params-file config/hover.yaml --params-file config/fuzzy_pd_tuned.yaml
# Five sets NB, NS, Z, PS, PB in the P part (5 breakpoints), three in the D part.
# Produced by: hover_tune --scenario hover_8m_gust --scenario step_1m --popsize 6 --generations 40 --out config/fuzzy_pd_tuned.yaml
#   (cost 2.6468 after generation 27/40, interrupted by Ctrl-C: the time budget;
#    --generations 27 replays the same generations)
# Targets (docs/tuning.md): 8 m met (<= 1.1 x bound, os <= 1 %, gust <= 0.5 x the default's 1.008 m);
#   1 m: overshoot met, settling 1.175 x bound (target 1.1: NOT met).
# Monte-Carlo (1000 draws, seed 1): overshoot <= 5 % and no oscillation in 16.8 % (target 99 %: NOT met).
# Verified with headless.fly (2 % band; bound = time-optimal climb under the rotor limits):
#   hover_8m_gust: settling 3.297 s = 1.058 x bound, overshoot 0.12 %, ITAE 14.698, saturation switches 3, gust deviation 0.017 m
#   step_1m: settling 1.295 s = 1.175 x bound, overshoot 0.68 %, ITAE 0.268, saturation switches 1
/**/controller_node:
  ros__parameters:
    controller: fuzzy_pd
    fuzzy_pd:
      error_range_m: 6.7437
      error_points_m: [-1.03531, -0.032876, 0.0, 0.504289, 6.7437]
      p_output_range_rad_s: 587.184
      p_output_points_rad_s: [-587.184, -319.178, 0.0, 281.251, 463.921]
      error_rate_range_m_s: 1.69887
      error_rate_points_m_s: [-1.69887, 0.0, 1.257]
      d_output_range_rad_s: 401.59
      d_output_points_rad_s: [-401.59, 0.0, 335.152]
      defuzz: height
      rate_cutoff_hz: 10.0
