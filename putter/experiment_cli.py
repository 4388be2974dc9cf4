"""`putter experiment NAME`: run, resume, summarise and draw one of the thesis's results."""

from __future__ import annotations

import sys
from pathlib import Path

from controllers.presets import load_preset
from putter import figures
from putter.experiments import EXPERIMENTS, format_table, make_figures, run_experiment, summarise, write_summary
from putter.peers import peer_config_dict
from putter.run_dirs import claim_run_directory

# The settings that shape a directory's rows: re-running there with others would mix two experiments.
FIXED_SETTINGS = ("experiment", "episodes", "max_putts", "preset")
UNKNOWN_IF_NONE = ("episodes", "max_putts")  # directories of session 8 and before recorded the defaults as None


def _progress(total: int):
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", leave=False)


def format_baselines(summaries: dict, seconds: dict) -> str:
    """Putts to the first hole-in-one per method, on the same random greens, and each method's seconds
    (the sum of its runs' own times)."""
    lines = [f"{'method':14s}{'runs':>6s}{'holed':>7s}{'min':>6s}{'median':>8s}{'mean':>8s}{'max':>6s}{'seconds':>9s}"]
    for name, summary in summaries.items():
        ours = summary["ours"]
        holed = ours["runs"] - ours["never_holed"]
        lines.append(f"{name:14s}{ours['runs']:6d}{holed:7d}{ours['min']:6d}{ours['median']:8.1f}"
                     f"{ours['mean']:8.2f}{ours['max']:6d}{seconds[name]:9.1f}")
    return "\n".join(lines) + "\n(putts in the first episode; a run that never holed counts its putt budget)"


def _run_generalize(args, experiment, out: Path) -> None:
    from putter.generalize import format_bins, run_generalize

    preset_name = args.preset or experiment.preset
    preset = load_preset(preset_name)  # a bad preset fails before any run
    max_putts = args.max_putts or experiment.max_putts
    claim_run_directory(out, {"experiment": experiment.name, "heldout": args.runs,
                              "train_greens": experiment.train_greens, "agent_seed": args.first_seed,
                              "max_putts": max_putts, "preset": preset.to_dict()},
                        fixed=(*FIXED_SETTINGS, "train_greens", "agent_seed"), ignore=("preset.source",),
                        unknown_if_none=UNKNOWN_IF_NONE)
    table = run_generalize(preset_name=preset_name, heldout=args.runs, workers=args.workers, out=out,
                           train_greens=experiment.train_greens, max_putts=max_putts, seed=args.first_seed)
    print(experiment.title)
    print(format_bins(table))
    print(f"results: {out}")


def run_experiment_command(args, out: Path) -> None:
    experiment = EXPERIMENTS[args.name]
    if experiment.train_greens:
        return _run_generalize(args, experiment, out)
    if experiment.name == "oracle":
        from putter.oracle import run_oracle_command

        return run_oracle_command(args, experiment, out)
    preset_name = args.preset or experiment.preset
    preset = load_preset(preset_name)  # a bad preset fails before any run
    options = {"preset_name": args.preset, "episodes": args.episodes or experiment.episodes,
               "max_putts": args.max_putts or experiment.max_putts, "rerun_path": args.rerun,
               "rerun_every": args.rerun_every or 1}
    variants = experiment.variants or {"": {}}
    chosen = getattr(args, "methods", None) or list(variants)
    # a bad peer file, or a missing library, fails here, before the directory is claimed
    peers = {v: peer_config_dict(v) for v in chosen if "method" in variants[v]}
    claim_run_directory(out, {"experiment": experiment.name, "runs": args.runs, "workers": args.workers,
                              "first_seed": args.first_seed, **options, "preset": preset.to_dict()},
                        fixed=FIXED_SETTINGS, ignore=("preset.source",), unknown_if_none=UNKNOWN_IF_NONE)

    summaries, seconds = {}, {}
    for variant in chosen:
        variant_options = variants[variant]
        target = out / variant if variant else out
        if variant in peers:  # its resolved hyper-parameters beside its runs
            claim_run_directory(target, {"method": variant, "config": peers[variant]}, fixed=("method", "config"))
        bar = _progress(args.runs)
        rows = run_experiment(experiment, runs=args.runs, workers=args.workers, out=target,
                              first_seed=args.first_seed, on_row=(lambda _row: bar.update(1)) if bar else None,
                              **(options | {"variant": variant} | variant_options))
        if bar:
            bar.close()
        summaries[variant] = write_summary(target, experiment, rows,
                                           preset_name=variant_options.get("preset_name", preset_name))
        seconds[variant] = sum(float(row["seconds"]) for row in rows)
        if not variant:
            make_figures(experiment, rows, target, preset_name=args.preset, max_putts=args.max_putts)
        print(format_table(experiment, summarise(rows)) if not variant
              else f"{variant}: first-episode putts {summarise(rows)}")
    if experiment.name == "baselines":
        print(format_baselines(summaries, seconds))
    if experiment.pretrain_greens:
        figures.putts_per_episode({v.replace("_", " ") + " data": s["mean_putts_per_episode"]
                                   for v, s in summaries.items()}, out / "transfer_curve.png",
                                  title=experiment.title)
        thesis = experiment.thesis
        print(f"thesis: {thesis['with_learned_data']} putts with the learned data, "
              f"{thesis['without_best']} (best) without")
    print(f"results: {out}")
