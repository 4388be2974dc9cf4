"""How the `perceived` preset's map fit was chosen: first putts of fresh `perceived` agents on sets of
held-out-style greens, for each bump spacing of the fit (0: the raw map), by length bin.

    python scripts/perception_fit.py [--bases 30000,40000] [--greens 200] [--spacings 0,0.3,0.4,0.5,0.6,0.7,0.8]
                                     [--noise-m 0.002] [--workers 2]

Set b's green k is `putter.lab.experiments.generalize.binned_green(b + k, k)`, as in
scripts/heldout_spread.py; each is surveyed as `generalize` surveys a green (agent seed 0, survey seed
(0, b + k)) with `--noise-m` of noise, and putted once by an agent that knows only its calibration.
Keep the held-out set (base 20000) out of it: it is what the choice is measured on.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
from multiprocessing import get_context

from controllers.presets import load_preset
from putter.lab.experiments.generalize import BINS_M, binned_green
from putter.lab.experiments.runs import trainee
from putter.lab.training import start_episode

from heldout_spread import add_set_arguments, parsed_bases, table_header  # scripts/, beside this one


def perceived_with(fit_spacing_m: float, noise_m: float):
    preset = load_preset("perceived")
    return dataclasses.replace(preset, perception=dataclasses.replace(preset.perception, fit_spacing_m=fit_spacing_m,
                                                                      noise_m=noise_m))


def first_putt_holed(green_at: tuple[int, int], *, preset) -> bool:
    """Whether a fresh agent of `preset` holes its first putt on set `base`'s green `index`."""
    base, index = green_at
    env, agent = trainee(binned_green(base + index, index, f"set{base}_{index}"), preset, 0, max_putts=1,
                         survey_seed=(0, base + index))
    decisions = agent.act(start_episode(env, agent))
    return env.simulator.putt(decisions["strength"].command, decisions["direction"].command).holed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_set_arguments(parser, bases="30000,40000")
    parser.add_argument("--spacings", default="0,0.3,0.4,0.5,0.6,0.7,0.8", help="comma-separated bump spacings, m")
    parser.add_argument("--noise-m", type=float, default=0.002, help="the survey's noise per cell, m")
    args = parser.parse_args()
    bases = parsed_bases(parser, args)
    try:
        spacings = [float(s) for s in args.spacings.split(",")]
    except ValueError:
        parser.error(f"--spacings: {args.spacings!r} is not a comma-separated list of numbers")
    try:
        presets = [perceived_with(spacing, args.noise_m) for spacing in spacings]
    except ValueError as error:  # out of the preset's ranges (PerceptionConfig)
        parser.error(f"--spacings, --noise-m: {error}")
    greens = [(base, index) for base in bases for index in range(args.greens)]
    per_bin_greens = len(bases) * args.greens // len(BINS_M)
    print(f"first putts of fresh perceived agents, noise {args.noise_m:g} m, sets {args.bases}; "
          f"{per_bin_greens} greens a bin")
    print(table_header("fit spacing"))
    with get_context("spawn").Pool(args.workers) as pool:
        for spacing, preset in zip(spacings, presets):
            holed = pool.map(functools.partial(first_putt_holed, preset=preset), greens)
            per_bin = [sum(h for (_, index), h in zip(greens, holed) if index % len(BINS_M) == b)
                       for b in range(len(BINS_M))]
            print(f"| {spacing:g} m | " + " | ".join(f"{n} ({n / per_bin_greens:.0%})" for n in per_bin)
                  + f" | {sum(per_bin)} |", flush=True)


if __name__ == "__main__":
    main()
