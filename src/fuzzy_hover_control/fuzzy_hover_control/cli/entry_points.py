"""Console entry points that load their tool first, quietly if interrupted.

``hover_bringup`` imports numpy, YAML and the cores before its ``main`` can
install its stop handlers; a Ctrl-C in that second would otherwise end in a
KeyboardInterrupt traceback. Here the import itself is guarded, so a Ctrl-C
at any moment of start-up is one line and exit status 130. (Only the
interpreter's own start, before this module runs, is outside its reach.)
This module imports nothing but the standard library until it is called.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable

EXIT_INTERRUPTED = 130


def _load_and_run(name: str, module: str) -> int:
    try:
        main: Callable[[], int] = importlib.import_module(module).main
    except KeyboardInterrupt:
        print(f"[{name}] interrupted while starting; nothing was started", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    return main()


def hover_bringup() -> None:
    sys.exit(_load_and_run("hover_bringup", "fuzzy_hover_control.cli.bringup"))
