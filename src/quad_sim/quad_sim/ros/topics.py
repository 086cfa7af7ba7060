"""Topic and service names and their QoS profiles: the one definition.

Names are relative, so ``--ros-args -r __ns:=/quad1`` (or the bringup's
``--namespace``/``--vehicles``) gives each vehicle its own set.
"""

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile,
                       ReliabilityPolicy)

# Streams produced at the sim rate (pose, altitude, odom) and the command
# answering each sample. Reliable so that lockstep never loses a step and a
# count of messages is meaningful; KEEP_LAST (never blocks the sim) with 0.4 s of
# history at 500 Hz, so a reader that falls behind for a moment (a recorder)
# catches up instead of losing samples.
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=200,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)

# Slow state whose latest value matters to late joiners (setpoint, wind):
# latched, like a parameter.
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

# /clock in lockstep mode.
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

POSE = "pose"                            # geometry_msgs/PoseStamped, frame "world"
ALTITUDE = "altitude"                    # hover_msgs/Altitude
ODOM = "odom"                            # nav_msgs/Odometry, world -> base_link
MOTOR_SPEEDS = "motor_speeds"            # hover_msgs/MotorSpeeds (command)
WIND = "wind"                            # geometry_msgs/Vector3Stamped, world ENU [m/s]
ALTITUDE_SETPOINT = "altitude_setpoint"  # std_msgs/Float64 [m]
CONTROLLER_STATE = "controller_state"    # hover_msgs/ControllerState
CLOCK = "/clock"                         # rosgraph_msgs/Clock (lockstep only)

TRIGGER_GUST = "trigger_gust"                  # hover_msgs/srv/TriggerGust
TRIGGER_DEFAULT_GUST = "trigger_default_gust"  # std_srvs/srv/Trigger

WORLD_FRAME = "world"
BODY_FRAME = "base_link"
