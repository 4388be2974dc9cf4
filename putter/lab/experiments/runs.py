"""An experiment's runs (THESIS.md §6): one independent run per seed, spread over worker processes.

Each run draws its own random green from its seed ("the putting green is built randomly"),
trains a fresh agent with the thesis's protocol, and appends one row to `runs.csv` as soon
as it finishes. Re-running the same command resumes: finished seeds are skipped.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import time
from concurrent.futures import as_completed
from pathlib import Path

import numpy as np

from controllers.presets import load_preset
from putter.lab.peers import PEERS, peer_row
from putter.lab.training import make_agent, make_env, play_training, run_training, training_putts
from putter.lab.workers import backend_pool
from putter.world.green_maker import draw_green, make_random_green
from putter.world.greens import load_green, resolve_green
from putter.world.sim import PuttSimulator

RUN_COLUMNS = ("seed", "first_episode_putts", "total_putts", "holed_in_episode", "putts_before_first_hole",
               "putts_per_episode", "putt_length_m", "stimp_ft", "hill_height", "seconds")


def random_green_for(seed: int, index: int = 0):
    """The run's random green: drawn from (seed, index) alone."""
    return make_random_green(np.random.default_rng([seed, index]), name=f"random_{seed}_{index}")


def hilliest_first(experiment, seeds: list[int]) -> list[int]:
    """The order to start runs in: on random greens, the highest hill first, since the hills take the
    most putts (RESULTS, Table 5 by hill height) and a long run started last sets the wall time
    (longest-first scheduling). Only the hill's height is drawn, not the green. Results do not depend
    on the order."""
    if experiment.green or experiment.pretrain_greens:
        return list(seeds)
    return sorted(seeds, key=lambda seed: -draw_green(np.random.default_rng([seed, 0])).hill_height_m)


def trainee(green, preset, agent_seed: int, *, max_putts: int, agent=None, survey_seed=None):
    """(env, agent) of a run on `green`: its own simulator, and a fresh agent from `agent_seed` unless
    `agent`; a [perception]'s survey of it from `survey_seed` (ints; by default (agent_seed, 0))."""
    simulator = PuttSimulator(green)
    env = make_env(green, preset, max_putts=max_putts, simulator=simulator,
                   survey_seed=(agent_seed, 0) if survey_seed is None else survey_seed)
    return env, agent or make_agent(preset, simulator, agent_seed)


def first_episode_commands(experiment, seed: int, *, max_putts: int | None = None
                           ) -> tuple[object, list[tuple[float, float]]]:
    """The run `seed` of `experiment` (as `run_one` builds it, at most `max_putts` putts, by default the
    experiment's) played through its first episode: its env, holding the trained simulator, and the
    commands (swing_radps, direction_deg) its agent gave, in order."""
    env, agent = trainee(measured_green(experiment, seed), load_preset(experiment.preset), seed,
                         max_putts=max_putts or experiment.max_putts)
    commands = []

    def play(swing_radps, direction_deg):
        commands.append((swing_radps, direction_deg))
        return env.simulator.putt(swing_radps, direction_deg)

    play_training(training_putts(env, agent, episodes=1), play)
    return env, commands


def train_on(green, preset, agent_seed: int, *, episodes: int, max_putts: int, agent=None, putt_log=None,
             recorder=None, survey_seed=None):
    env, agent = trainee(green, preset, agent_seed, max_putts=max_putts, agent=agent, survey_seed=survey_seed)
    if recorder is not None:
        recorder.log_green(green, env.simulator.scene, survey=env.survey)
    return run_training(env, agent, episodes=episodes, putt_log=putt_log, recorder=recorder), agent, env


def run_recording_path(rerun_path: str | Path, seed: int, variant: str = "") -> Path:
    """One recording per run: runs/x/putts.rrd -> runs/x/putts.seed17.rrd (.fql.seed17.rrd for a variant)."""
    path = Path(rerun_path)
    return path.with_name(f"{path.stem}{'.' + variant if variant else ''}.seed{seed}.rrd")


def run_one(experiment, seed: int, *, preset_name: str | None = None, learned: bool = True,
            episodes: int | None = None, max_putts: int | None = None, rerun_path: str | None = None,
            rerun_every: int = 1, method: str = "agent", variant: str = "") -> dict:
    """One run; returns its runs.csv row. With `rerun_path` the measured training is recorded to its
    own file (run_recording_path), one putt in `rerun_every` plus every hole-in-one."""
    start = time.perf_counter()
    preset = load_preset(preset_name or experiment.preset)
    episodes = episodes or experiment.episodes
    max_putts = max_putts or experiment.max_putts
    agent = None
    if experiment.pretrain_greens and learned:
        for index in range(1, experiment.pretrain_greens + 1):
            _, agent, _ = train_on(random_green_for(seed, index), preset, seed, episodes=1, max_putts=max_putts,
                                   agent=agent, survey_seed=(seed, index))
    green = measured_green(experiment, seed)
    if method in PEERS:
        return peer_row(method, seed, green, preset, max_putts=max_putts, started=start)
    if rerun_path is None:
        result, _, env = train_on(green, preset, seed, episodes=episodes, max_putts=max_putts, agent=agent)
    else:
        from putter.views.recording import Recorder

        with Recorder.open(rrd=run_recording_path(rerun_path, seed, variant), every=rerun_every,
                           application_id=f"putter_{experiment.name}",
                           recording_name=f"seed {seed}" + (f", {variant}" if variant else "")) as recorder:
            result, _, env = train_on(green, preset, seed, episodes=episodes, max_putts=max_putts, agent=agent,
                                      recorder=recorder)
    return run_row(seed, result, env, started=start)


def measured_green(experiment, seed: int):
    """The green a run of `experiment` is measured on: its fixed green, or the seed's random green."""
    return load_green(resolve_green(experiment.green)) if experiment.green else random_green_for(seed)


def run_row(seed: int, result, env, *, started: float) -> dict:
    """The runs.csv row of the run `seed` that trained to `result` on `env` (its `seconds` since `started`)."""
    green = env.green
    return {"seed": seed, "first_episode_putts": result.first_episode_putts, "total_putts": result.total_putts,
            "holed_in_episode": result.holed_in_episode or "", "putts_before_first_hole":
                result.putts_before_first_hole or "", "putts_per_episode": ";".join(map(str, result.putts_per_episode)),
            "putt_length_m": round(green.putt_length_m, 4), "stimp_ft": round(green.stimp_ft, 3),
            "hill_height": round(float(env.states[2]), 4), "seconds": round(time.perf_counter() - started, 2)}


def read_runs(csv_path: Path) -> list[dict]:
    """The complete rows of a results CSV; a line cut short by a kill mid-write is ignored (its run is redone)."""
    if not csv_path.exists():
        return []
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        return [row for row in reader if None not in row and None not in row.values() and row[reader.fieldnames[-1]]]


@contextlib.contextmanager
def appending_rows(csv_path: Path, columns: tuple[str, ...]):
    """Within: `keep(row)` appends one row to `csv_path` and flushes it (the header first in a new
    file); a line that a kill cut short is ended first, and read_runs skips it."""
    new_file = not csv_path.exists() or csv_path.stat().st_size == 0
    if not new_file and not csv_path.read_bytes().endswith(b"\n"):
        with open(csv_path, "a") as f:
            f.write("\n")
    with open(csv_path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        if new_file:
            writer.writeheader()
            f.flush()

        def keep(row):
            writer.writerow(row)
            f.flush()

        yield keep


def finished_seeds(csv_path: Path) -> set[int]:
    return {int(row["seed"]) for row in read_runs(csv_path)}


def run_experiment(experiment, *, runs: int, workers: int, out: Path, first_seed: int = 0,
                   on_row=None, backend: str = "local", address: str | None = None, **run_options) -> list[dict]:
    """Run seeds first_seed .. first_seed+runs-1 that `out/runs.csv` lacks, appending rows as they
    finish, in this process, in `workers` processes, or as Ray tasks (backend "ray", on the cluster at
    `address`); a signal stops the workers at once and keeps the rows written (putter.lab.workers)."""
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "runs.csv"
    done = finished_seeds(csv_path)
    todo = hilliest_first(experiment, [s for s in range(first_seed, first_seed + runs) if s not in done])
    with appending_rows(csv_path, experiment.columns) as write:
        def keep(row):
            write(row)
            if on_row is not None:
                on_row(row)

        if workers <= 1 and backend == "local":
            for seed in todo:
                keep(experiment.run_seed(seed, **run_options))
        else:
            with backend_pool(backend, workers, functools.partial(experiment.run_seed, **run_options),
                              [(seed,) for seed in todo], address=address) as futures:
                for future in as_completed(futures):
                    keep(future.result())
    rows = [r for r in read_runs(csv_path) if first_seed <= int(r["seed"]) < first_seed + runs]
    return sorted(rows, key=lambda r: int(r["seed"]))
