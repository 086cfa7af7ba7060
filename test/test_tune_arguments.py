"""hover_tune's arguments: each count has a range, checked by argparse before
anything starts (one error line naming the argument, the value and what is
allowed, exit status 2), and position tuning's options are refused in
altitude mode instead of being ignored. ROS-free (the no-ROS stage runs it)."""

from __future__ import annotations

import subprocess

import pytest

from fuzzy_hover_control.cli import tune


def _refused(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as exc:
        tune.parse_args(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("hover_tune: error: "), err
    return err[-1][len("hover_tune: error: "):]


@pytest.mark.parametrize("argv, line", [
    # the three cases: a traceback (IndexError, numpy's ValueError) or a budget ignored
    (["--robustness", "--draws", "0"], "argument --draws: invalid value: '0' (an integer >= 1)"),
    (["--robustness", "--draws", "-5"], "argument --draws: invalid value: '-5' (an integer >= 1)"),
    (["--robustness", "--draws", "3", "--seed", "-1"],
     "argument --seed: invalid value: '-1' (an integer in [0, 4294967295])"),
    (["--budget", "0", "--out", "x.yaml"],
     "argument --budget: invalid value: '0' (an integer >= 1)"),
    (["--budget", "5", "--out", "x.yaml"],
     "--budget is position tuning's (--controller fuzzy_position or cascade_pid); altitude "
     "tuning's size is --popsize and --generations"),
    (["--population=8"], "--population is position tuning's (--controller fuzzy_position or "
     "cascade_pid); altitude tuning's size is --popsize and --generations"),
    # and the same rule for every count, in both modes
    (["--controller", "fuzzy_position", "--budget", "-3"],
     "argument --budget: invalid value: '-3' (an integer >= 1)"),
    (["--controller", "cascade_pid", "--population", "4"],
     "argument --population: invalid value: '4' (an integer >= 5)"),
    (["--popsize", "abc"], "argument --popsize: invalid value: 'abc' (an integer >= 1)"),
    (["--generations", "-1"], "argument --generations: invalid value: '-1' (an integer >= 0)"),
    (["--robust-draws", "1.5"], "argument --robust-draws: invalid value: '1.5' (an integer >= 0)"),
    (["--workers", "0"], "argument --workers: invalid value: '0' (an integer >= 1)"),
    (["--seed", "4294967296"],
     "argument --seed: invalid value: '4294967296' (an integer in [0, 4294967295])"),
])
def test_a_count_out_of_its_range_is_one_line_and_status_2(capsys, argv, line):
    assert _refused(capsys, argv) == line


def test_counts_at_their_bounds_are_taken(capsys):
    args = tune.parse_args(["--robustness", "--draws", "1", "--seed", "0", "--workers", "1"])
    assert (args.draws, args.seed, args.workers) == (1, 0, 1)
    args = tune.parse_args(["--controller", "cascade_pid", "--budget", "1", "--population", "5",
                            "--seed", str(2 ** 32 - 1)])
    assert (args.budget, args.population, args.seed) == (1, 5, 2 ** 32 - 1)


@pytest.mark.parametrize("argv", [["--robustness", "--draws", "0"],
                                  ["--robustness", "--draws", "3", "--seed", "-1"],
                                  ["--budget", "0", "--out", "never.yaml"]])
def test_the_command_refuses_before_anything_starts(tmp_path, argv):
    """As a user types it: exit 2, no traceback, nothing written."""
    out = subprocess.run(["hover_tune", *argv], cwd=tmp_path, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""
    assert out.stderr.strip().splitlines()[-1].startswith("hover_tune: error: argument ")
    assert list(tmp_path.iterdir()) == []
