"""Topic and service names and their QoS profiles: the one definition.

Names are relative, so ``--ros-args -r __ns:=/quad1`` (or the bringup's
``--namespace``/``--vehicles``) gives each vehicle its own set.
"""

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile,
                       ReliabilityPolicy)

# Streams produced at the sim rate (pose, altitude, odom) and the command
# answering each sample. Reliable, so lockstep never loses a step and a count of
# messages is meaningful; KEEP_LAST, so a slow reader never blocks the sim.
#
# STREAM_PUB_QOS (publishers) keeps 4 s of history at 500 Hz (about 1.5 MB a
# vehicle, mostly odom) for readers that fall behind, and offers it to late
# joiners (TRANSIENT_LOCAL). Live consumers (the controller, the sim, a test)
# read with STREAM_QOS, VOLATILE: they never get old samples. Recorders read
# with RECORD_QOS and receive the history too, so a recorder that matched the
# controller a moment after its first command still has every sample.
_STREAM_DEPTH = 2000
STREAM_PUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=_STREAM_DEPTH,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=_STREAM_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
RECORD_QOS = STREAM_PUB_QOS

# Slow state whose latest value matters to late joiners (setpoint, wind):
# published latched, like a parameter.
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

# What a plain `ros2 topic pub` offers (rclpy's default profile): reliable,
# volatile, depth 10. Every input a user may type must accept it: a
# TRANSIENT_LOCAL reader does not match a VOLATILE writer. The setpoint is read
# with quad_sim.ros.inputs.subscribe_input (latched and plain writers both
# reach it); the sim reads wind with PLAIN_QOS alone, since a wind sample
# expires after wind_timeout_s anyway and needs no history.
PLAIN_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

# /clock, published by sim_node in both time modes (sim time).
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
CLOCK = "/clock"                         # rosgraph_msgs/Clock; remapped per vehicle by the bringup

TRIGGER_GUST = "trigger_gust"                  # hover_msgs/srv/TriggerGust
TRIGGER_DEFAULT_GUST = "trigger_default_gust"  # std_srvs/srv/Trigger

WORLD_FRAME = "world"
BODY_FRAME = "base_link"
