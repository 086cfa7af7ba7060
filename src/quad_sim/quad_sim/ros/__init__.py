"""ROS 2 glue shared by every node of the workspace (rclpy is imported here,
never in ``core``): topic names and QoS, parameters declared from the cores'
specs, message conversions and the node entry-point runner."""
