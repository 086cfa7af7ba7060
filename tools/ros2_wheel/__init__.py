"""``ros2`` for the wheel set-up: the verbs a user of this suite needs.

ROS 2 Jazzy's own command line (ros2cli) is not on PyPI. This small package is
ours: a thin layer over rclpy's graph API, the generated message modules' own
introspection and the ament index, giving ``ros2 run``, ``pkg``, ``topic``,
``service``, ``param``, ``node`` and ``interface`` with the real command line's
syntax, output and exit statuses. ``tools/bootstrap.py`` installs it as
``.venv/bin/ros2`` in wheels mode only; a stock install keeps its own ``ros2``.

One module per verb group; ``convert`` holds the message <-> YAML functions,
which need no DDS.
"""
