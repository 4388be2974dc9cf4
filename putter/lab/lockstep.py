"""An experiment's runs as lockstep putts (docs/BATCHED.md): N runs held at once, each with its own
green, simulator and agent built from its seed as `run_one` builds them; each batch takes the next
putt of every run still going, plays the whole batch, and then lets each run's learner learn from its
putt and choose the next one. Every run sees the same putts in the same order as when played alone,
so its runs.csv row is the same (but for `seconds`).

The batch is played by a backend, anything with `play(putts) -> results` (`PuttBackend`): here on the
CPU, one putt after another (`SerialBackend`) or spread over threads (`ThreadBackend`: MuJoCo's
mj_step and the tangent-plane kernel release the GIL, the Python between their calls does not). A
batched physics engine (MuJoCo Warp, MJX) would slot in as another backend.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Protocol, Sequence

from controllers.presets import load_preset
from putter.lab.experiments.runs import measured_green, run_row, trainee
from putter.lab.training import training_putts
from putter.world.sim import PuttResult, PuttSimulator


@dataclasses.dataclass(frozen=True)
class Putt:
    """One putt of a batch: the run's simulator and the command its learner chose."""

    simulator: PuttSimulator
    swing_radps: float
    direction_deg: float


class PuttBackend(Protocol):
    def play(self, putts: Sequence[Putt]) -> list[PuttResult]:
        """The results of `putts` (each on its own simulator), in their order; each the same result
        as `putt.simulator.putt(putt.swing_radps, putt.direction_deg)`."""


class SerialBackend:
    """The batch's putts one after another, in this thread."""

    def play(self, putts: Sequence[Putt]) -> list[PuttResult]:
        return [p.simulator.putt(p.swing_radps, p.direction_deg) for p in putts]

    def close(self) -> None:
        pass


class ThreadBackend:
    """The batch's putts spread over `threads` threads (a simulator is never stepped by two at once:
    a batch holds one putt per run)."""

    def __init__(self, threads: int):
        if threads < 1:
            raise ValueError(f"threads: must be at least 1, got {threads}")
        self.threads = threads
        self._pool = ThreadPoolExecutor(threads, thread_name_prefix="putts")

    def play(self, putts: Sequence[Putt]) -> list[PuttResult]:
        if len({id(p.simulator) for p in putts}) != len(putts):
            raise ValueError("a batch holds one putt per simulator")
        return list(self._pool.map(lambda p: p.simulator.putt(p.swing_radps, p.direction_deg), putts))

    def close(self) -> None:
        self._pool.shutdown()


@dataclasses.dataclass
class LockstepReport:
    """What a lockstep experiment did: its rows (in the order the runs finished), the putts in each
    batch, and the seconds spent playing batches, building the runs (their scenes and agents) and
    learning between the batches."""

    rows: list[dict]
    batch_putts: list[int]
    physics_s: float = 0.0
    building_s: float = 0.0
    learning_s: float = 0.0

    @property
    def putts(self) -> int:
        return sum(self.batch_putts)


@dataclasses.dataclass
class _Run:
    seed: int
    env: object
    training: object  # its training_putts generator
    command: tuple[float, float]  # the putt it waits for
    started: float


def _start(experiment, seed: int, preset, *, episodes: int, max_putts: int) -> _Run:
    """Run `seed` as `run_one` builds it, up to its first putt's command."""
    started = time.perf_counter()
    env, agent = trainee(measured_green(experiment, seed), preset, seed, max_putts=max_putts)
    training = training_putts(env, agent, episodes=episodes)
    return _Run(seed, env, training, next(training), started)


def run_lockstep(experiment, seeds: Sequence[int], backend: PuttBackend, *, width: int | None = None,
                 preset_name: str | None = None, episodes: int | None = None, max_putts: int | None = None,
                 on_row=None) -> LockstepReport:
    """Run `experiment`'s `seeds` in lockstep, at most `width` at once (all when None; a finished run's
    place goes to the next seed, in the order given), their batches played by `backend`;
    `on_row(row)` gets each run's runs.csv row as it finishes. The runs train the experiment's agent
    with its preset or `preset_name` (one variant: peer methods are not played here); an experiment that
    pretrains on other greens is refused (ValueError)."""
    if experiment.pretrain_greens:
        raise ValueError(f"{experiment.name}: pretrain_greens: lockstep runs train on their measured green only")
    width = len(seeds) if width is None else width
    if width < 1:
        raise ValueError(f"width: must be at least 1, got {width}")
    preset = load_preset(preset_name or experiment.preset)
    options = dict(episodes=episodes or experiment.episodes, max_putts=max_putts or experiment.max_putts)
    waiting = list(seeds)
    report = LockstepReport(rows=[], batch_putts=[])

    def start_next() -> _Run:
        started = time.perf_counter()
        run = _start(experiment, waiting.pop(0), preset, **options)
        report.building_s += time.perf_counter() - started
        return run

    running = [start_next() for _ in range(min(width, len(waiting)))]
    while running:
        played = time.perf_counter()
        results = backend.play([Putt(run.env.simulator, *run.command) for run in running])
        learning = time.perf_counter()
        report.physics_s += learning - played
        report.batch_putts.append(len(running))
        still, finished = [], 0
        for run, result in zip(running, results):
            try:
                run.command = run.training.send(result)
                still.append(run)
            except StopIteration as stop:
                finished += 1
                row = run_row(run.seed, stop.value, run.env, started=run.started)
                report.rows.append(row)
                if on_row is not None:
                    on_row(row)
        report.learning_s += time.perf_counter() - learning
        running = still + [start_next() for _ in range(min(finished, len(waiting)))]
    return report
