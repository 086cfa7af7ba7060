"""``hover_bringup --rviz``: RViz2 with config/hover.rviz where it is installed, one line where not.

RViz2 comes with a stock install (``ros-jazzy-desktop``, or ``ros-jazzy-rviz2``); the
wheel set-up has none (no rviz2 on PyPI). There the bringup says so in one line and
flies on: the live view (``--view``, Foxglove) or a ``--record`` MCAP opened in
Foxglove show the same topics.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Callable, Optional

RVIZ_CONFIG = "hover.rviz"
NOT_INSTALLED = ("--rviz: rviz2 is not installed here (the wheel set-up has none; on a stock "
                 "install: sudo apt install ros-jazzy-rviz2); flying on without it: watch with "
                 "the live view (--view, in Foxglove) or open the --record MCAP in Foxglove")


def rviz_command(config_dir: Path, which: Callable[[str], Optional[str]] = shutil.which,
                 ) -> Optional[list[str]]:
    """``rviz2 -d <config_dir>/hover.rviz``, or None where rviz2 is not on PATH."""
    exe = which("rviz2")
    return None if exe is None else [exe, "-d", str(config_dir / RVIZ_CONFIG)]
