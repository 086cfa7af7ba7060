"""The bringup's child processes: their output forwarded whole, line by line."""

from __future__ import annotations

import os
import subprocess
import sys

CHILDREN = 4
LINES = 5000

# A bringup in miniature: children printing at once, forwarded to this process's stdout
# (a pipe, as when the bringup runs under a test or a log collector). The short switch
# interval makes the reader threads trade the GIL often, as a busy bringup does.
HARNESS = f"""
import sys
from fuzzy_hover_control.mission.processes import ProcessGroup
sys.setswitchinterval(1e-6)
code = "for i in range({LINES}): print(f'line {{i}} ' + 'x' * 100, flush=True)"
group = ProcessGroup()
children = [group.start(f"child{{c}}", [sys.executable, "-c", code], {{}}) for c in range({CHILDREN})]
for child in children:
    child.proc.wait(timeout=60)
    child.join_output(timeout_s=20)
group.stop()
"""


def test_lines_of_children_writing_at_once_never_run_together():
    """Each forwarded line is one whole line of one child with its prefix (print() from
    several threads writes text and newline apart, and two lines can run together)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}  # each write a system call, as in the bringup
    res = subprocess.run([sys.executable, "-c", HARNESS], capture_output=True, text=True,
                         timeout=120, env=env)
    assert res.returncode == 0, res.stderr[-2000:]
    lines = res.stdout.splitlines()
    assert len(lines) == CHILDREN * LINES
    for line in lines:
        name, _, rest = line.partition("] ")
        assert name in {f"[child{c}" for c in range(CHILDREN)}, line[:120]
        assert rest.startswith("line ") and rest.endswith("x" * 100) and "[child" not in rest, line[:120]
