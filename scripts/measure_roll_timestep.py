"""Where a putt's time goes, and what a longer roll timestep would change.

    python scripts/measure_roll_timestep.py [--seeds 3 7]

For random greens (putter.experiments.random_green_for), plays six putts (swing 1.0, 1.6 and
2.2 rad/s, aimed 60 and 80 deg) and prints the mj_step calls per phase and the wall time per
putt; then replays them with the roll (only) stepped at 2 and 3 ms instead of 1 ms, and prints
how far the balls' resting points move.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from putter.experiments import random_green_for
from putter.sim import PuttSimulator

COMMANDS = [(swing, aim) for swing in (1.0, 1.6, 2.2) for aim in (60.0, 80.0)]


class _RollTimestep(PuttSimulator):
    """The same putts with only the roll stepped at `roll_timestep_s`."""

    def __init__(self, green, roll_timestep_s: float):
        super().__init__(green)
        self.roll_timestep_s = roll_timestep_s

    def _roll(self, samples, *args, **kwargs):
        self.model.opt.timestep = self.roll_timestep_s
        return super()._roll(samples, *args, **kwargs)


def play(sim) -> tuple[np.ndarray, list[dict], float]:
    start = time.perf_counter()
    results = [sim.putt(swing, aim) for swing, aim in COMMANDS]
    seconds = (time.perf_counter() - start) / len(COMMANDS)
    return np.array([r.final_position_m[:2] for r in results]), [r.step_counts for r in results], seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[3, 7])
    for seed in parser.parse_args().seeds:
        green = random_green_for(seed)
        reference, steps, seconds = play(PuttSimulator(green))
        print(f"seed {seed}: {seconds * 1000:.0f} ms per putt; mj_step calls per putt: "
              + ", ".join(f"{phase} {int(np.median([s[phase] for s in steps]))}" for phase in steps[0]))
        for timestep_s in (0.002, 0.003):
            finals, _, seconds = play(_RollTimestep(green, timestep_s))
            moved_mm = 1000 * np.hypot(*(finals - reference).T)
            print(f"  roll at {timestep_s * 1000:g} ms: {seconds * 1000:.0f} ms per putt; resting points move "
                  f"by a median {np.median(moved_mm):.0f} mm, at most {moved_mm.max():.0f} mm")


if __name__ == "__main__":
    main()
