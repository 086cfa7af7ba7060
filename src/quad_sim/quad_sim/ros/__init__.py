"""The suite's ROS contract, shared by every node of the workspace: topic names
and QoS, the input subscriptions, parameters declared from the specs, message
conversions and the node entry-point runner. rclpy is imported here and in the
nodes, never in the ROS-free layers below (vehicle, spec, physics, wind,
runtime); ``domains`` and ``stop`` need no rclpy."""
