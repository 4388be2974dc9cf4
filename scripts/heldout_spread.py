"""How much a held-out table's first-putt rates owe to the draw of greens: the agent `putter experiment
generalize` trained, putting once on other sets of greens drawn as its held-out ones, by length bin.

    python scripts/heldout_spread.py runs/generalize [--bases 20000,30000,40000,50000] [--greens 200] [--workers 2]

Set b's green k is `putter.lab.experiments.generalize.binned_green(b + k, k)`, so its putt length falls in
bin k % 4 as the held-out greens' do; base 20000 is the experiment's own held-out set (its "first putt
holed" column, green for green). Each green is one first putt from the trained state, as
`generalize` plays it, with the directory's preset and agent seed (and, for a preset with a
[perception], the survey generalize would take of it).
"""

from __future__ import annotations

import argparse
import functools
import json
from multiprocessing import get_context
from pathlib import Path

from controllers.presets import PresetError, load_preset
from putter.lab.experiments.generalize import BINS_M, binned_green
from putter.lab.training import make_agent, make_env, start_episode
from putter.world.sim import PuttSimulator


def first_putt_holed(index: int, *, base: int, preset: str, agent_seed: int, trained: Path) -> bool:
    """Whether the trained agent's first putt holes on set `base`'s green `index` (generalize's `evaluate`,
    its first putt alone)."""
    green = binned_green(base + index, index, f"set{base}_{index}")
    simulator, settings = PuttSimulator(green), load_preset(preset)
    env = make_env(green, settings, max_putts=1, simulator=simulator, survey_seed=(agent_seed, base + index))
    agent = make_agent(settings, simulator, agent_seed)
    agent.load(trained)
    decisions = agent.act(start_episode(env, agent))
    return simulator.putt(decisions["strength"].command, decisions["direction"].command).holed


def read_run(directory: Path) -> tuple[str, int, Path]:
    """(the preset, by its source file or bundled name; the agent's seed; the trained agent) of a
    generalize directory; ValueError, one line naming the file and the field, otherwise."""
    config, trained = directory / "config.json", directory / "trained.npz"
    try:
        settings = json.loads(config.read_text())
        preset, agent_seed = settings["preset"].get("source") or settings["preset"]["name"], int(settings["agent_seed"])
        load_preset(preset)
    except OSError as error:
        raise ValueError(f"{config}: cannot read it ({error.strerror}); is {directory} a generalize directory?") from None
    except PresetError as error:
        raise ValueError(f"{config}: preset: {error}") from None
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        raise ValueError(f"{config}: preset, agent_seed: not a generalize run's configuration ({error})") from None
    if not trained.is_file():
        raise ValueError(f"{trained}: no trained agent (putter experiment generalize writes it first)")
    return preset, agent_seed, trained


def add_set_arguments(parser: argparse.ArgumentParser, *, bases: str) -> None:
    """--bases (default `bases`), --greens and --workers: which sets of greens, played on how many processes."""
    parser.add_argument("--bases", default=bases, help="comma-separated seed bases")
    parser.add_argument("--greens", type=int, default=200, help="greens a set (a multiple of 4)")
    parser.add_argument("--workers", type=int, default=2)


def parsed_bases(parser: argparse.ArgumentParser, args) -> list[int]:
    """The --bases as integers, with --greens and --workers checked; parser.error (one line, exit code 2) if not."""
    try:
        bases = [int(b) for b in args.bases.split(",")]
    except ValueError:
        parser.error(f"--bases: {args.bases!r} is not a comma-separated list of integers")
    if args.greens < 4 or args.greens % 4:
        parser.error(f"--greens: {args.greens} is not a positive multiple of 4")
    if args.workers < 1:
        parser.error(f"--workers: {args.workers} is not a positive integer")
    return bases


def table_header(first_column: str) -> str:
    """A Markdown table's head: `first_column`, the length bins, all."""
    return (f"| {first_column} | " + " | ".join(f"{low:g}-{high:g} m" for low, high in BINS_M) + " | all |\n"
            + "|---" * (len(BINS_M) + 2) + "|")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="a `putter experiment generalize` results directory")
    add_set_arguments(parser, bases="20000,30000,40000,50000")
    args = parser.parse_args()
    try:
        preset, agent_seed, trained = read_run(args.directory)
    except ValueError as error:
        parser.error(str(error))  # one line, exit code 2
    bases = parsed_bases(parser, args)
    print(f"{trained} ({preset}, agent seed {agent_seed}); first putt holed of {args.greens // 4} greens a bin")
    print(table_header("seed base"))
    with get_context("spawn").Pool(args.workers) as pool:
        for base in bases:
            play = functools.partial(first_putt_holed, base=base, preset=preset, agent_seed=agent_seed, trained=trained)
            holed = pool.map(play, range(args.greens))
            per_bin = [sum(holed[k] for k in range(b, args.greens, len(BINS_M))) for b in range(len(BINS_M))]
            print(f"| {base} | " + " | ".join(f"{n / (args.greens // 4):.0%}" for n in per_bin)
                  + f" | {sum(per_bin) / args.greens:.0%} |", flush=True)


if __name__ == "__main__":
    main()
