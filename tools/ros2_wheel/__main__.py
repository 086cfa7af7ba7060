"""``python -m ros2_wheel ...`` is ``ros2 ...``."""

from ros2_wheel.cli import main

raise SystemExit(main())
