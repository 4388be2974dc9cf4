"""Benchmark: putts per second on a fixed set of putts, beside the raw mj_step rate of the same model.

    python scripts/bench_putts.py [--green single_hill] [--repeats 3]

The raw rate replays the same number of steps per putt with a bare
`mujoco.mj_step(model, data, n)` call (no checks, no sampling); the ratio
"raw / ours" is the overhead of the putt loop. Reports medians over repeats.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np

from putter.greens import load_green, resolve_green
from putter.sim import PuttSimulator

# 16 putts of 1 to 5 m: swing speeds x directions around the hole's bearing
SWINGS_RADPS = (0.9, 1.3, 1.7, 2.1)
DIRECTION_OFFSETS_DEG = (-6.0, -2.0, 2.0, 6.0)


def fixed_putts(sim: PuttSimulator) -> list[tuple[float, float]]:
    to_hole = np.subtract(sim.green.hole_m, sim.green.start_m)
    bearing = float(np.degrees(np.arctan2(to_hole[1], to_hole[0])))
    return [(w, bearing + off) for w in SWINGS_RADPS for off in DIRECTION_OFFSETS_DEG]


def time_putts(sim: PuttSimulator, putts) -> tuple[float, list[int]]:
    steps = []
    start = time.perf_counter()
    for swing, direction in putts:
        result = sim.putt(swing, direction)
        steps.append(int(round(result.sim_time_s / sim.model.opt.timestep)))
    return time.perf_counter() - start, steps


def time_raw(sim: PuttSimulator, steps: list[int]) -> float:
    data = mujoco.MjData(sim.model)
    start = time.perf_counter()
    for n in steps:
        mujoco.mj_resetData(sim.model, data)
        sim._reset(1.0, 90.0)  # same start state as a putt, then bare stepping
        mujoco.mj_step(sim.model, sim.data, n)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--green", default="single_hill")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    sim = PuttSimulator(load_green(resolve_green(args.green)))
    putts = fixed_putts(sim)
    ours, raw = [], []
    for _ in range(args.repeats):
        seconds, steps = time_putts(sim, putts)
        ours.append(seconds)
        raw.append(time_raw(sim, steps))
    total_steps = sum(steps)
    ours_s, raw_s = statistics.median(ours), statistics.median(raw)
    print(f"green {args.green}: {len(putts)} putts, {total_steps} steps ({total_steps / len(putts):.0f} per putt)")
    print(f"putt loop : {len(putts) / ours_s:7.1f} putts/s  {ours_s / len(putts) * 1e3:6.2f} ms/putt  "
          f"{total_steps / ours_s / 1e3:6.1f} k steps/s")
    print(f"raw mj_step: {len(putts) / raw_s:7.1f} putts/s  {raw_s / len(putts) * 1e3:6.2f} ms/putt  "
          f"{total_steps / raw_s / 1e3:6.1f} k steps/s")
    print(f"overhead ratio (putt loop / raw): {ours_s / raw_s:.3f}  (median of {args.repeats})")


if __name__ == "__main__":
    main()
