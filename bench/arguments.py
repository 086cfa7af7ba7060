"""The long run of test/test_arguments.py: generated command lines for every tool.

    bash tools/with_env.sh python bench/arguments.py [--examples N]   # N per tool (2000)

``make test`` tries test_arguments.EXAMPLES per tool, derandomized; this runs
the same tests with HOVER_ARGUMENT_EXAMPLES=N and fresh random draws, and
reports how many command lines were tried and whether any ended in a
traceback (a failed test).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOOLS = 5   # hover_bringup, hover_tune, hover_results, hover_record, ros2


def run(examples: int = 2000) -> dict:
    env = dict(os.environ, HOVER_ARGUMENT_EXAMPLES=str(examples))
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "pytest", "test/test_arguments.py", "-q",
                          "-k", "generated"], cwd=ROOT, env=env, capture_output=True, text=True)
    last = (out.stdout.strip().splitlines() or [""])[-1]
    return {"examples_per_tool": examples, "tools": TOOLS, "command_lines": examples * TOOLS,
            "failed": out.returncode != 0, "summary": last,
            "wall_s": round(time.monotonic() - t0, 1)}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=2000, help="command lines per tool")
    result = run(ap.parse_args().examples)
    print(result)
    sys.exit(1 if result["failed"] else 0)
