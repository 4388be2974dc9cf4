"""The thesis's table shape for an experiment's runs: the summary, the table beside the thesis's
numbers, summary.json, and Figs. 4.6a, 4.6b and 4.7."""

from __future__ import annotations

import json
import statistics
from pathlib import Path

import numpy as np

from controllers.presets import load_preset
from putter.lab.experiments.runs import measured_green, train_on


def summarise(rows: list[dict]) -> dict:
    """Runs, min, max and mean putts in the first episode (the thesis's table shape)."""
    first = [int(r["first_episode_putts"]) for r in rows]
    holed = [int(r["putts_before_first_hole"]) for r in rows if r["putts_before_first_hole"]]
    return {"runs": len(rows), "min": min(first), "max": max(first), "mean": round(statistics.fmean(first), 2),
            "median": statistics.median(first), "holed_first_episode": sum(r["holed_in_episode"] == "1" for r in rows),
            "never_holed": len(rows) - len(holed),
            "best_putts_before_first_hole": sorted(holed)[:3]}


def mean_putts_per_episode(rows: list[dict]) -> list[float]:
    episodes = [list(map(int, r["putts_per_episode"].split(";"))) for r in rows]
    return [round(statistics.fmean(e[i] for e in episodes), 3) for i in range(min(map(len, episodes)))]


def format_table(experiment, summary: dict) -> str:
    """Our numbers beside the thesis's, in the thesis's table shape."""
    lines = [experiment.title, f"{'':10s}{'runs':>6s}{'min':>6s}{'max':>6s}{'mean':>9s}"]
    ours = f"{'ours':10s}{summary['runs']:6d}{summary['min']:6d}{summary['max']:6d}{summary['mean']:9.2f}"
    lines.append(ours)
    thesis = experiment.thesis
    if {"runs", "min", "max", "mean"} <= set(thesis):
        lines.append(f"{'thesis':10s}{thesis['runs']:6d}{thesis['min']:6d}{thesis['max']:6d}{thesis['mean']:9.2f}")
    if "best_putts_before_first_hole" in thesis:
        lines.append(f"putts before the first hole-in-one, best 3: ours {summary['best_putts_before_first_hole']}"
                     f"  thesis {thesis['best_putts_before_first_hole']}")
    lines.append(f"first episode holed in {summary['holed_first_episode']} of {summary['runs']} runs; "
                 f"never holed in {summary['never_holed']}")
    return "\n".join(lines)


def write_summary(out: Path, experiment, rows: list[dict], *, preset_name: str) -> dict:
    summary = {"experiment": experiment.name, "preset": preset_name, "title": experiment.title,
               "ours": summarise(rows), "thesis": experiment.thesis,
               "mean_putts_per_episode": mean_putts_per_episode(rows)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def first_episode_paths(experiment, seed: int, **run_options) -> tuple[object, list[np.ndarray]]:
    """Re-run one seed (runs are deterministic) and keep the ball's paths of its first episode."""
    preset = load_preset(run_options.get("preset_name") or experiment.preset)
    green = measured_green(experiment, seed)
    paths: list[np.ndarray] = []

    def keep(record, result):
        if record["episode"] == 1:
            paths.append(result.ball_positions_m[:, :2])

    train_on(green, preset, seed, episodes=1, max_putts=run_options.get("max_putts") or experiment.max_putts,
             putt_log=keep)
    return green, paths


def make_figures(experiment, rows: list[dict], out: Path, **run_options) -> list[Path]:
    """Fig. 4.6a (putts per episode), 4.6b (first-episode histogram) and 4.7 (a median run's paths)."""
    from putter.lab import figures

    first = [int(r["first_episode_putts"]) for r in rows]
    median_row = sorted(rows, key=lambda r: int(r["first_episode_putts"]))[len(rows) // 2]
    green, paths = first_episode_paths(experiment, int(median_row["seed"]), **run_options)
    return [
        figures.putts_per_episode({"ours": mean_putts_per_episode(rows)}, out / "putts_per_episode.png",
                                  title=f"{experiment.title} ({len(rows)} runs)"),
        figures.first_episode_histogram(first, out / "first_episode_histogram.png",
                                        title=f"{experiment.name}: putts in the first episode"),
        figures.green_top_view(green, paths, out / "median_run_paths.png",
                               title=f"seed {median_row['seed']}: {len(paths)} putts to the hole-in-one"),
    ]
