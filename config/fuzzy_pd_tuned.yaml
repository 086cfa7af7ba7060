# Fuzzy PD sets tuned on the nonlinear plant (headless loop, QuadSim at 2 ms) by
# differential evolution; see docs/tuning.md. Use as a second params file:
#   controller_node --ros-args --params-file config/hover.yaml --params-file config/fuzzy_pd_tuned.yaml
# Produced by: hover_tune --scenario hover_8m_gust --popsize 6 --generations 40 --out config/fuzzy_pd_tuned.yaml
#   (cost 1.2152 after generation 40/40)
# Verified with headless.fly (2 % band; bound = time-optimal climb under the rotor limits):
#   hover_8m_gust: settling 2.967 s = 0.952 x bound, overshoot 0.41 %, ITAE 12.624, saturation switches 3, gust deviation 0.064 m
/**/controller_node:
  ros__parameters:
    controller: fuzzy_pd
    fuzzy_pd:
      error_range_m: 4.58272
      error_points_m: [-0.245261, 0.0, 4.58272]
      p_output_range_rad_s: 585.433
      p_output_points_rad_s: [-585.433, 0.0, 347.9]
      error_rate_range_m_s: 2.35927
      error_rate_points_m_s: [-2.35927, 0.0, 0.349778]
      d_output_range_rad_s: 499.36
      d_output_points_rad_s: [-160.903, 0.0, 499.36]
      defuzz: height
      rate_cutoff_hz: 10.0
