# Internal state of the altitude controller, one per command, for plotting.

std_msgs/Header header          # stamp: of the altitude sample answered
string controller               # "fuzzy_pd", "pd" or "pid"
string mode                     # "control", "failsafe" (stale or non-finite input) or "idle"
float64 setpoint_m              # altitude setpoint [m], positive up
float64 setpoint_x_m            # position mode: the setpoint's x (world ENU, with its step) [m]; altitude mode: NaN
float64 setpoint_y_m            # position mode: the setpoint's y (world ENU, with its step) [m]; altitude mode: NaN
float64 altitude_m              # altitude measured (the sample answered) [m]
float64 error_m                 # e = setpoint - altitude (the observer's, if on) [m]
float64 error_rate_m_s          # filtered de/dt, or -(observer climb rate) [m/s]
float64 p_part_rad_s            # P part output (fuzzy P or kp*e) [rad/s]
float64 d_part_rad_s            # D part output (fuzzy D or kd*de/dt) [rad/s]
float64 i_part_rad_s            # PID: I part; fuzzy_pd with disturbance_feedforward:
                                # observer hover speed - nominal; else 0 [rad/s]
float64 hover_speed_rad_s       # nominal feed-forward hover rotor speed [rad/s]
float64 command_rad_s           # rotor speed sent to all four rotors, after clamping [rad/s]
bool saturated                  # true when the command was clamped to a rotor limit
