"""A deep-RL peer (Stable-Baselines3 SAC or PPO) on `putter experiment generalize`'s greens (putter.lab.deep_rl).

    pip install torch==2.13.0 && pip install -e '.[deeprl]'
    nice -n 10 python scripts/deep_rl_peer.py --budget-multiple 1 --seed 0 --out runs/sac_x1
    nice -n 10 python scripts/deep_rl_peer.py --budget-multiple 50 --seed 0 --out runs/sac_x50

Trains on generalize's training greens for --train-putts putts (or --budget-multiple times the putts
generalize gives the fuzzy agent, counted by replaying its training), then plays the deterministic policy's first
putt on held-out greens 0..--heldout-1 and prints generalize's bins. The directory gets config.json (the
resolved settings), training.csv (one row per putt, as it is played), policy.pt, heldout.csv (one row
per held-out green, as it is played; a re-run resumes it) and summary.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
from pathlib import Path

from putter.lab.run_dirs import RunDirectoryError, owned_run_directory, run_config, write_run_config


def generalize_train_putts() -> int:
    """The putts of `putter experiment generalize`'s training (its preset, training greens and putt
    budget, agent seed 0), counted by replaying it (deterministic; some seconds)."""
    from putter.lab.experiments import EXPERIMENTS
    from putter.lab.experiments.generalize import train_agent

    generalize = EXPERIMENTS["generalize"]
    return train_agent(generalize.preset, train_greens=generalize.train_greens, max_putts=generalize.max_putts,
                       seed=0)


def parse_args(argv=None):
    from putter.lab.deep_rl import DeepRLConfig

    defaults = DeepRLConfig()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=("sac", "ppo"), default=defaults.algo)
    budget = parser.add_mutually_exclusive_group(required=True)
    budget.add_argument("--train-putts", type=int, help="training putts (one step each)")
    budget.add_argument("--budget-multiple", type=int,
                        help="training putts as a multiple of the putts generalize trains the fuzzy agent with")
    parser.add_argument("--heldout", type=int, default=200, help="held-out greens 0..N-1 (generalize's)")
    parser.add_argument("--seed", type=int, default=defaults.seed, help="SB3's seed= (networks, exploration)")
    parser.add_argument("--out", type=Path, required=True, help="the results directory")
    for field in dataclasses.fields(DeepRLConfig):
        if field.name in ("algo", "train_putts", "seed"):
            continue
        flag = "--" + field.name.replace("_", "-")
        if field.name == "net_arch":
            parser.add_argument(flag, type=lambda text: tuple(int(n) for n in text.split(",")),
                                default=field.default, help="hidden layer widths, e.g. 256,256")
        elif field.name == "n_steps":
            parser.add_argument(flag, type=int, default=None,
                                help="PPO's putts per rollout; they must divide the training putts (default: with "
                                     f"--budget-multiple the fuzzy agent's budget, which does; else {field.default})")
        else:
            parser.add_argument(flag, type=type(field.default), default=field.default)
    return parser, parser.parse_args(argv)


def main(argv=None) -> None:
    missing = [name for name in ("stable_baselines3", "torch") if importlib.util.find_spec(name) is None]
    if missing:
        sys.exit(f"deep_rl_peer: needs {' and '.join(missing)}: pip install torch==2.13.0 && pip install -e '.[deeprl]'")
    from putter.lab.deep_rl import DeepRLConfig, run_deep_rl
    from putter.lab.experiments.generalize import format_bins

    parser, args = parse_args(argv)
    generalize_putts = generalize_train_putts() if args.budget_multiple is not None else None
    train_putts = args.train_putts if args.train_putts is not None else args.budget_multiple * generalize_putts
    if args.n_steps is None:
        args.n_steps = generalize_putts if generalize_putts is not None else DeepRLConfig.n_steps
    settings = {field.name: getattr(args, field.name) for field in dataclasses.fields(DeepRLConfig)
                if field.name not in ("train_putts",)}
    try:
        config = DeepRLConfig(train_putts=train_putts, **settings)
    except ValueError as error:
        parser.error(str(error))
    if args.heldout < 1:
        parser.error(f"--heldout: {args.heldout} must be at least 1")
    recorded = run_config("deep_rl_peer", {"heldout": args.heldout, **dataclasses.asdict(config),
                                           "generalize_train_putts": generalize_putts}, {})
    try:
        with owned_run_directory(args.out, recorded, free=("heldout",)):
            write_run_config(args.out, recorded)
            table = run_deep_rl(config, heldout=args.heldout, out=args.out)
    except RunDirectoryError as error:
        parser.error(str(error))
    print(f"{config.algo.upper()}, {config.train_putts} training putts, seed {config.seed}: first putt on held-out greens")
    print(format_bins(table))
    summary = json.loads((args.out / "summary.json").read_text())
    print(f"mean miss {summary['mean_miss_m']} m over {summary['heldout']} held-out greens; results: {args.out}")


if __name__ == "__main__":
    main()
