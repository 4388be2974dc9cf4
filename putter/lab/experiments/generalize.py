"""`putter experiment generalize`: one agent trained across many random greens, then measured on
held-out greens it never saw: the first-putt hole rate and the putts to hole, by putt length.

Training greens are drawn from seeds TRAIN_SEED_BASE + k, held-out greens from
HELDOUT_SEED_BASE + j. Both draw the hole at a putt length within one of the distance bins in
turn (green k or j gets bin k % 4 or j % 4, `DRAW_LENGTHS_M`), so that every bin is populated
and the training greens come from the same distribution as the held-out ones. Each held-out
green starts from the same trained agent (its state is restored after each), plays one episode,
and appends a row to heldout.csv, so a killed run resumes where it stopped.
"""

from __future__ import annotations

import dataclasses
import json
import os
import statistics
from pathlib import Path

import numpy as np

from controllers.presets import load_preset
from putter.lab.experiments.experiment import Experiment, Request
from putter.lab.experiments.runs import appending_rows, read_runs, train_on
from putter.lab.run_dirs import owned_run_directory, run_config, write_run_config
from putter.world.green_maker import make_random_green
from putter.world.rules import FOOT_M
from putter.world.sim import PuttSimulator
from putter.lab.training import make_agent
from putter.lab.workers import backend_pool

TRAIN_SEED_BASE = 10_000
HELDOUT_SEED_BASE = 20_000
BINS_M = ((0.0, 1.5), (1.5, 3.0), (3.0, 6.0), (6.0, float("inf")))
# The putt lengths drawn for each bin: no putt under 0.3 m; none over 7.5 m fits a 5 x 7 m green well.
DRAW_LENGTHS_M = ((0.3, 1.5), (1.5, 3.0), (3.0, 6.0), (6.0, 7.5))
# Mark Broadie's PGA Tour make rates (ShotLink) by putt length: (feet, share holed). 0 ft is a ball at
# the hole; between the points the rate is interpolated linearly, and beyond 60 ft held at 2 %.
TOUR_MAKE_RATE_BY_FT = ((0.0, 1.0), (2.0, 0.99), (3.0, 0.96), (4.0, 0.88), (5.0, 0.77), (10.0, 0.40),
                        (15.0, 0.23), (20.0, 0.15), (30.0, 0.07), (40.0, 0.04), (50.0, 0.03), (60.0, 0.02))
# The human anchor for each bin: the tour's rate at 3 ft, 10 ft, 20 ft and 30 ft.
PGA_ANCHOR_FT = (3.0, 10.0, 20.0, 30.0)
HELDOUT_COLUMNS = ("seed", "putt_length_m", "first_putt_holed", "putts_to_hole", "holed")
# the settings that may differ when a directory is resumed (putter.lab.experiments.experiment.FREE_SETTINGS)
FREE_SETTINGS = ("heldout", "workers", "backend", "address", "preset.source")


def binned_green(seed: int, index: int, name: str):
    """Green `index` of a set: drawn from `seed`, its putt length in bin index % 4."""
    return make_random_green(np.random.default_rng(seed), name=name,
                             putt_length_range_m=DRAW_LENGTHS_M[index % len(DRAW_LENGTHS_M)])


def heldout_green(index: int):
    return binned_green(HELDOUT_SEED_BASE + index, index, f"heldout_{index}")


def train_agent(preset_name: str, *, train_greens: int, max_putts: int, seed: int, path: Path | None = None) -> int:
    """Train one agent, one episode per random green, and save it to `path` (when given); returns the
    putts the training took (the deep-RL peer's budget is a multiple of it)."""
    preset, agent, putts = load_preset(preset_name), None, 0
    for k in range(train_greens):
        green = binned_green(TRAIN_SEED_BASE + k, k, f"train_{k}")
        result, agent, _ = train_on(green, preset, seed, episodes=1, max_putts=max_putts, agent=agent,
                                    survey_seed=(seed, TRAIN_SEED_BASE + k))
        putts += result.total_putts
    if path is not None:
        agent.save(path)
    return putts


def evaluate(preset_name: str, trained: Path, index: int, max_putts: int, seed: int) -> dict:
    """One held-out green, from the trained agent: is the first putt holed, and how many to hole?"""
    green = heldout_green(index)
    preset = load_preset(preset_name)
    agent = make_agent(preset, PuttSimulator(green), seed)
    agent.load(trained)
    result, _, _ = train_on(green, preset, seed, episodes=1, max_putts=max_putts, agent=agent,
                            survey_seed=(seed, HELDOUT_SEED_BASE + index))
    holed = result.holed_per_episode[0]
    return {"seed": index, "putt_length_m": round(green.putt_length_m, 4),
            "first_putt_holed": int(holed and result.first_episode_putts == 1),
            "putts_to_hole": result.first_episode_putts, "holed": int(holed)}


def tour_make_rate(length_m: float) -> float:
    """The PGA Tour's share of putts of this length holed (TOUR_MAKE_RATE_BY_FT)."""
    feet, rates = zip(*TOUR_MAKE_RATE_BY_FT)
    return float(np.interp(length_m / FOOT_M, feet, rates))


PGA_MAKE_RATE = tuple(tour_make_rate(ft * FOOT_M) for ft in PGA_ANCHOR_FT)


def summarise_bins(rows: list[dict]) -> list[dict]:
    """Per bin: the first-putt rate, the putts to hole, the tour's anchor, and the tour's rate
    at the bin's own putt lengths (the mean of tour_make_rate over its greens)."""
    table = []
    for (low, high), pga in zip(BINS_M, PGA_MAKE_RATE):
        inside = [r for r in rows if low <= float(r["putt_length_m"]) < high]
        tour_here = [tour_make_rate(float(r["putt_length_m"])) for r in inside]
        holed = [int(r["putts_to_hole"]) for r in inside if r["holed"] == "1"]
        table.append({"bin_m": f"{low:g}-{high:g}", "greens": len(inside),
                      "first_putt_rate": round(statistics.fmean(int(r["first_putt_holed"]) for r in inside), 3)
                      if inside else None,
                      "mean_putts_to_hole": round(statistics.fmean(holed), 2) if holed else None,
                      "never_holed": len(inside) - len(holed), "pga_make_rate": round(pga, 3),
                      "pga_rate_at_these_lengths": round(statistics.fmean(tour_here), 3) if inside else None})
    return table


def run_generalize(*, preset_name: str, heldout: int, workers: int, out: Path, train_greens: int,
                   max_putts: int, seed: int = 0, backend: str = "local", address: str | None = None) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    trained = out / "trained.npz"
    if not trained.exists():
        partial = out / "trained.partial.npz"  # replaced at once: a kill leaves no half-written agent
        train_agent(preset_name, train_greens=train_greens, max_putts=max_putts, seed=seed, path=partial)
        os.replace(partial, trained)
    csv_path = out / "heldout.csv"
    done = {int(r["seed"]) for r in read_runs(csv_path)}
    todo = [j for j in range(heldout) if j not in done]
    with appending_rows(csv_path, HELDOUT_COLUMNS) as keep:
        jobs = [(preset_name, trained, j, max_putts, seed) for j in todo]
        if workers <= 1 and backend == "local":
            for job in jobs:
                keep(evaluate(*job))
        else:
            with backend_pool(backend, workers, evaluate, jobs, address=address) as futures:
                for future in futures:  # in held-out order, each written once it and those before it are done
                    keep(future.result())
    rows = [r for r in read_runs(csv_path) if int(r["seed"]) < heldout]
    table = summarise_bins(rows)
    (out / "summary.json").write_text(json.dumps({"preset": preset_name, "train_greens": train_greens,
                                                  "heldout": len(rows), "bins": table}, indent=2) + "\n")
    return table


def format_bins(table: list[dict]) -> str:
    """The bins as a table; "PGA Tour" is the anchor (3, 10, 20, 30 ft), "same lengths" the
    tour's rate at the held-out putts' own lengths."""
    def percent(share, digits):
        return "-" if share is None else f"{share * 100:.{digits}f} %"

    lines = [f"{'putt length':>12s}{'greens':>8s}{'1st-putt holed':>16s}{'PGA Tour':>10s}{'same lengths':>14s}"
             f"{'putts to hole':>15s}"]
    for row in table:
        putts = "-" if row["mean_putts_to_hole"] is None else f"{row['mean_putts_to_hole']:.2f}"
        lines.append(f"{row['bin_m'] + ' m':>12s}{row['greens']:8d}{percent(row['first_putt_rate'], 1):>16s}"
                     f"{percent(row['pga_make_rate'], 0):>10s}{percent(row['pga_rate_at_these_lengths'], 1):>14s}"
                     f"{putts:>15s}")
    return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class Generalize(Experiment):
    """One agent trained on `train_greens` random greens, then one episode on each held-out green."""

    train_greens: int = 50

    def refusal(self, flag: str) -> str | None:
        if flag in ("episodes", "rerun"):
            return "generalize plays one episode per held-out green and records none"
        return super().refusal(flag)

    def run(self, request: Request) -> None:
        """The command: `--runs` held-out greens into heldout.csv (resumable), summary.json, the bins."""
        preset_name = request.preset or self.preset
        preset = load_preset(preset_name)  # a bad preset fails before any run
        max_putts = request.max_putts or self.max_putts
        config = run_config(f"experiment {self.name}", {
            "heldout": request.runs, "workers": request.workers, "backend": request.backend,
            "address": request.address, "train_greens": self.train_greens, "agent_seed": request.first_seed,
            "max_putts": max_putts, "preset": preset.to_dict()}, self.inputs(preset))
        with owned_run_directory(request.out, config, free=FREE_SETTINGS):
            write_run_config(request.out, config)
            table = run_generalize(preset_name=preset_name, heldout=request.runs, workers=request.workers,
                                   out=request.out, backend=request.backend, address=request.address,
                                   train_greens=self.train_greens, max_putts=max_putts, seed=request.first_seed)
        print(self.title)
        print(format_bins(table))
        print(f"results: {request.out}")


GENERALIZE = Generalize("generalize", "tuned", "Generalisation: one agent, held-out greens, by putt length",
                        max_putts=100, train_greens=50)
