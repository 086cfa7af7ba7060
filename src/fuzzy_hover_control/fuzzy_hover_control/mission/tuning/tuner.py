"""The differential-evolution run over the tuning space: settings, one
generation at a time, a JSON checkpoint after each (resumable, exactly)."""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from fuzzy_hover_control.flight.controllers import FuzzyPDParams
from fuzzy_hover_control.mission.parallel import Executor
from fuzzy_hover_control.mission.tuning.cost import CostWeights, evaluate_candidates, summary_line
from fuzzy_hover_control.mission.tuning.evolution import DifferentialEvolution
from fuzzy_hover_control.mission.tuning.space import BOUNDS, params_from_vector
from fuzzy_hover_control.mission.scenario import Scenario
from quad_sim.vehicle import QuadParams

__all__ = ["TuneSettings", "Tuner"]


@dataclasses.dataclass(frozen=True)
class TuneSettings:
    """Differential-evolution settings (the defaults produced the preset)."""

    seed: int = 1
    popsize: int = 5              # population = popsize * len(SPACE) (12) candidates
    generations: int = 25
    mutation: tuple = (0.5, 1.0)
    recombination: float = 0.7
    strategy: str = "best1bin"
    tol: float = 0.0              # 0: always run every generation
    x0: Optional[tuple] = None    # a point of SPACE put into the initial population


class Tuner:
    """Differential evolution over :data:`SPACE` with a JSON checkpoint after
    every generation. ``run()`` continues from the checkpoint if ``resume``."""

    VERSION = 4   # checkpoint format, part of its config: another version is refused (load)

    def __init__(self, scenarios: Sequence[Scenario], settings: TuneSettings = TuneSettings(),
                 quad: Optional[QuadParams] = None, weights: CostWeights = CostWeights(),
                 checkpoint: Optional[Path] = None, dt_s: float = 0.002,
                 log: Callable[[str], None] = print,
                 base: Optional[FuzzyPDParams] = None,
                 executor: Optional[Executor] = None) -> None:
        self.scenarios = list(scenarios)
        #: Everything but the sets (observer, feed-forward, rate filter): the
        #: structure every candidate flies with (params_from_vector's base).
        self.base = base if base is not None else FuzzyPDParams()
        self.settings = settings
        self.quad = quad if quad is not None else QuadParams()
        self.weights = weights
        self.checkpoint = Path(checkpoint) if checkpoint is not None else None
        self.dt_s = dt_s
        #: Where the generations fly (None: here, one task); not part of the
        #: checkpoint: any executor gives the same answer.
        self.executor = executor
        self.log = log
        self._info: dict = {}
        self.generation = 0
        self.history: list[str] = []
        s = settings
        self.de = DifferentialEvolution(
            self._objective, BOUNDS, popsize=s.popsize, seed=s.seed, mutation=s.mutation,
            recombination=s.recombination, strategy=s.strategy, x0=s.x0)

    @property
    def population_size(self) -> int:
        return self.de.size

    # -- objective: the points of a generation, shape (S, D) --
    def _objective(self, x: np.ndarray) -> np.ndarray:
        cols = np.atleast_2d(x)
        params = [params_from_vector(c, self.base) for c in cols]
        costs, info = evaluate_candidates(params, self.scenarios, self.quad, self.weights,
                                          self.dt_s, self.executor)
        for c, j, d in zip(cols, costs, info):
            self._info[tuple(float(v) for v in c)] = (float(j), d)
        return costs

    def _config(self) -> dict:
        return {"version": self.VERSION, "settings": dataclasses.asdict(self.settings),
                "weights": dataclasses.asdict(self.weights), "bounds": BOUNDS,
                "scenarios": [dataclasses.asdict(sc) for sc in self.scenarios],
                "quad": dataclasses.asdict(self.quad), "dt_s": self.dt_s,
                "base": dataclasses.asdict(self.base)}

    @property
    def best_x(self) -> np.ndarray:
        return self.de.x

    @property
    def best_params(self) -> FuzzyPDParams:
        return params_from_vector(self.best_x, self.base)

    @property
    def best_cost(self) -> float:
        return self.de.cost

    def best_info(self) -> dict:
        key = tuple(float(v) for v in self.best_x)
        if key not in self._info:
            self._objective(np.asarray(self.best_x)[None, :])
        return self._info[key][1]

    # -- checkpoint --
    def save(self) -> None:
        if self.checkpoint is None:
            return
        data = {"config": self._config(), "generation": self.generation, "de": self.de.state(),
                "history": self.history}
        tmp = self.checkpoint.with_suffix(".tmp")
        tmp.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(data))
        tmp.replace(self.checkpoint)

    def load(self) -> None:
        if self.checkpoint is None:
            raise ValueError("no checkpoint to resume from")
        data = json.loads(self.checkpoint.read_text())
        if json.loads(json.dumps(self._config())) != data.get("config"):
            raise ValueError(f"{self.checkpoint}: written by a tuning with other settings, "
                             "scenarios or bounds; delete it or drop --resume")
        self.de.restore(data["de"])
        self.generation = int(data["generation"])
        self.history = list(data["history"])

    # -- the loop --
    def run(self, resume: bool = False, stop_after: Optional[int] = None) -> FuzzyPDParams:
        """Run the generations left (up to ``stop_after`` more, for tests).
        KeyboardInterrupt stops after the last finished generation; the best
        so far is kept (and in the checkpoint)."""
        if resume and self.checkpoint is not None and self.checkpoint.is_file():
            self.load()
            self.log(f"resumed at generation {self.generation} from {self.checkpoint}")
        if self.generation == 0 and np.all(np.isinf(self.de.energies)):
            t0 = time.perf_counter()
            self.de.initialise()
            self._report(time.perf_counter() - t0)
            self.save()
        done = 0
        while self.generation < self.settings.generations:
            if stop_after is not None and done >= stop_after:
                break
            t0 = time.perf_counter()
            self.de.step()
            self.generation += 1
            done += 1
            self._report(time.perf_counter() - t0)
            self.save()
            if self.settings.tol > 0.0 and self.de.converged(self.settings.tol):
                self.log("converged")
                break
        return self.best_params

    def _report(self, wall_s: float) -> None:
        line = (f"gen {self.generation:3d}/{self.settings.generations}  best cost "
                f"{self.best_cost:8.4f}  {summary_line(self.best_info())}")
        self.history.append(line)      # no wall time: the checkpoint depends on the seed only
        self.log(f"{line}  [{wall_s:.1f} s]")
