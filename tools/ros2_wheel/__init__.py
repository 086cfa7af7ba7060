"""``ros2`` for the wheel set-up: the verbs a user of this suite needs.

ROS 2 Jazzy's own command line (ros2cli) is not on PyPI. This small package is
ours: a thin layer over rclpy's graph API, the generated message modules' own
introspection and the ament index, giving ``ros2 run``, ``pkg``, ``topic``,
``service``, ``param``, ``node`` and ``interface`` with the real command line's
syntax, output and exit statuses. ``tools/bootstrap.py`` installs it as
``.venv/bin/ros2`` in wheels mode only; a stock install keeps its own ``ros2``.

One module per verb group; ``convert`` holds the message <-> YAML functions,
which need no DDS.

Known differences from the real command line (compared side by side):

* no daemon: each command waits for discovery itself (``graph.discover``), so
  a list takes a second or two, and a name not found is reported after a few
  seconds of waiting; ``param --timeout`` is at least 5 s for that reason;
* YAML that does not parse: the error's text (``yaml.parser.ParserError: ...``)
  without the real one's Python traceback; same exit status 1;
* ``pub``/``service call`` check the YAML against the type before they wait
  for a reader, so bad input fails at once (the real one waits first);
  values are checked per field (an int8 of 300 or a bool given as text is an
  error naming the field; a ``byte`` given as 7 is that byte, not 7 zeros);
* ``interface show`` drops the comments of nested types entirely (the real
  one leaves a bare ``#`` on some lines);
* ``pub`` waits silently up to 2 s for its readers before it prints
  ``Waiting for at least 1 matching subscription(s)...``;
* ``interface proto`` of a type that does not exist is one line, status 1;
* a service's reply is waited for at most ``graph.CALL_TIMEOUT_S`` (then one
  line, status 1; the real one waits for good for a reply that was lost),
  and a parameter request is sent again every ``graph.REPLY_WAIT_S``;
* Ctrl-C ends a verb with status 130 (the real one returns 2, ``signal.SIGINT``).

Alike, on purpose: ``param load`` reads its file with rclpy's reader (YAML
1.1, as the real one does), not as rcl reads a ``--params-file``
(quad_sim.params_yaml): ``1e-7`` is a string there, which a float parameter
refuses; write ``1.0e-7``.
"""
