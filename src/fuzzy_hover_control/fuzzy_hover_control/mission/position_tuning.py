"""``hover_tune --controller fuzzy_position|cascade_pid|position``: the
position tuning and the position Monte-Carlo sweep behind the command line
(issue 18; see :mod:`.tuning.position` and :mod:`.position_robustness`)."""

from __future__ import annotations

import functools
import time
from pathlib import Path
from typing import Callable, Optional

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission import position_robustness
from fuzzy_hover_control.mission.params_file import controller_gains
from fuzzy_hover_control.mission.parallel import Executor
from fuzzy_hover_control.mission.position_mission import nest
from fuzzy_hover_control.mission.scenario import Scenario, load_scenario
from fuzzy_hover_control.mission.tuning import position_space
from fuzzy_hover_control.mission.tuning.position import PositionTuneSettings, run_and_write
from fuzzy_hover_control.flight.position import make_position_controller

__all__ = ["main", "preset_gains", "make_from_gains", "robustness_runs"]


def preset_gains(path: Path, kind: str) -> dict:
    """The ``kind`` section of a preset file as nested mappings (:func:`.position_mission.nest`)."""
    return nest(controller_gains(Path(path)).get(kind, {}))


def make_from_gains(kind: str, gains: dict, quad: QuadParams):
    """A position controller from a preset's gains (picklable through functools.partial)."""
    return make_position_controller(kind, gains or None, quad)


def robustness_runs(config: Path) -> dict[str, tuple[str, Optional[Callable]]]:
    """Label -> (kind, make) of the swept position controllers: the defaults
    and, where config/<kind>_tuned.yaml exists, the tuned presets."""
    runs: dict[str, tuple[str, Optional[Callable]]] = {}
    for kind in position_space.SPACES:
        runs[f"{kind} (defaults)"] = (kind, None)
        preset = config / f"{kind}_tuned.yaml"
        if preset.is_file():
            runs[f"{kind} (tuned)"] = (kind, functools.partial(make_from_gains, kind,
                                                               preset_gains(preset, kind)))
    return runs


def _scenario(args, config: Path) -> Scenario:
    sc = load_scenario((args.scenario or ["position_hold_wind"])[0], config / "scenarios")
    return sc.with_duration(args.duration) if args.duration is not None else sc


def guards_of(args, config: Path) -> list[Scenario]:
    """The guard scenarios of a position tuning (``--guard``, default
    position_step_x; ``none``: no guard), cut to ``--duration`` as the tuned
    scenario is. A guard is flown for its position step (its settling
    penalty): ValueError (one line) if the cut would end it before the step."""
    if args.controller not in position_space.SPACES or args.robustness:
        return []
    guards = [load_scenario(g, config / "scenarios") for g in (args.guard or ["position_step_x"])
              if g != "none"]
    if args.duration is None:
        return guards
    for g in guards:
        st = g.position_step
        if st is not None and st.start_s >= args.duration:
            raise ValueError(f"--duration {args.duration:g}: the guard {g.name} steps its setpoint "
                             f"at {st.start_s:g} s; --duration must be > {st.start_s:g} s "
                             "(or --guard none)")
    return [g.with_duration(args.duration) for g in guards]


def main(args, config: Path, quad: QuadParams, command: str, executor: Optional[Executor],
         say: Callable[[str], None], guards: Optional[list[Scenario]] = None) -> int:
    """Tune ``args.controller`` (or, with ``--robustness``, sweep) and report."""
    scenario = _scenario(args, config)
    if args.robustness:
        draws = position_robustness.draw(args.draws, args.seed, quad)
        runs = robustness_runs(config)
        say(f"position Monte-Carlo: {len(draws)} draws x {len(runs)} controllers on "
            f"{scenario.name}, {executor.describe() if executor else '1 worker'}")
        t0 = time.perf_counter()
        res = position_robustness.sweep(runs, draws, scenario, quad, executor)
        say(f"swept in {time.perf_counter() - t0:.0f} s")
        print(position_robustness.table(res, draws, scenario.name))
        return 0
    if args.controller not in position_space.SPACES:
        say(f"error: --controller {args.controller} tunes nothing (use --robustness)")
        return 2
    settings = PositionTuneSettings(budget=args.budget, population=args.population, seed=args.seed)
    space = position_space.space_of(args.controller)
    say(f"tuning {args.controller} on {scenario.name}: {len(space.dims)} numbers, budget "
        f"{settings.budget} evaluations (population {settings.population}, {settings.generations} "
        f"generations), seed {settings.seed}; {executor.describe() if executor else '1 worker'}")
    if guards is None:
        guards = guards_of(args, config)
    run_and_write(space, scenario, settings, quad, args.out, command, position_space.preset_text,
                  executor, say, guards=guards)
    return 0
