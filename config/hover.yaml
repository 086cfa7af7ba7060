# Parameters of the fuzzy hover workspace: the defaults users edit.
# Every node reads this file:  <node> --ros-args --params-file config/hover.yaml
# Units are in the names (SI); ranges and meanings: README "Parameters", or
# `ros2 param describe /sim_node <name>` on a running node.

# The vehicle: shared by sim_node (physics) and controller_node (hover speed,
# rotor limits). The paper's Table 1 (Iswanto et al. 2016) with Corke's rotor
# limits; see src/quad_sim/quad_sim/core/params.py for where each value comes from.
/**:
  ros__parameters:
    gravity_m_s2: 9.81
    mass_kg: 4.0
    ixx_kg_m2: 0.0820
    iyy_kg_m2: 0.0845
    izz_kg_m2: 0.1377
    thrust_coeff_n_s2: 1.2953e-5
    torque_coeff_n_m_s2: 1.0368e-7
    arm_length_m: 0.165
    min_rotor_speed_rad_s: 700.0
    max_rotor_speed_rad_s: 1000.0
    motor_time_constant_s: 0.0
    air_density_kg_m3: 1.225
    drag_coeff: 1.0
    drag_area_xy_m2: 0.05
    drag_area_z_m2: 0.342
    ground_contact: true

sim_node:
  ros__parameters:
    rate_hz: 500.0
    substeps: 1
    time_mode: realtime            # realtime | lockstep
    lockstep_timeout_s: 1.0
    lockstep_wait_for_wind: false
    command_timeout_s: 0.5
    stale_command_policy: hover    # hover | hold | min
    wind_timeout_s: 0.5
    initial_x_m: -1.0              # the paper starts at (x, y) = (-1, 0) on the ground
    initial_y_m: 0.0
    initial_z_m: 0.0
    initial_yaw_rad: 0.0
    odom_decimation: 10
    stats_period_s: 10.0

disturbance_node:
  ros__parameters:
    publish_rate_hz: 50.0
    publish_on_clock: false        # true in lockstep (one wind sample per /clock tick)
    max_gust_speed_m_s: 20.0
    max_gust_duration_s: 60.0
    max_start_delay_s: 3600.0
    max_active_gusts: 16
    default_gust_speed_m_s: 5.0    # upward; see README "Gusts" for the calibration
    default_gust_duration_s: 2.0   # the paper: 2 s
    default_gust_shape: constant   # constant | one_minus_cosine
    schedule_enabled: false        # the hover_8m_gust scenario turns this on
    schedule_start_s: 15.0         # the paper: t = 15 s
