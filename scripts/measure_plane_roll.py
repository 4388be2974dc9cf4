"""How close the roll's settings come to a fine reference, and what each costs.

    python scripts/measure_plane_roll.py [--seeds 3 7 41 72]

For random greens (putter.lab.experiments.runs.random_green_for) it plays 12 putts each (swing 1.0, 1.5,
2.0 and 2.5 rad/s, aimed 2 deg either side of and at the hole) with every candidate setting and
prints, against the same putts on MuJoCo's tangent plane stepped with RK4 at 0.25 ms (the reference),
the median, 90th percentile and largest distance between resting points, and the time per putt
relative to the default (measured in this run). Each setting uses its roll contact's stimp
table as is, so part of a difference is the calibration's (a 0.25 ms roll is not recalibrated).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from putter.lab.experiments.runs import random_green_for
from putter.world.scene import SceneSettings
from putter.world.sim import PuttSimulator

MUJOCO = dict(plane_physics="mujoco")
SETTINGS = {
    "MuJoCo's plane, RK4 0.25 ms (reference)": SceneSettings(**MUJOCO, plane_integrator="RK4", plane_timestep_s=0.00025),
    "the rolling sphere, skidding in 0.5 ms and rolling in 2 ms substeps (default)": SceneSettings(),
    "the rolling sphere, 0.1 ms substeps": SceneSettings(sphere_timestep_s=0.0001, sphere_roll_timestep_s=0.0001),
    "the rolling sphere, rolling in 0.5 ms substeps": SceneSettings(sphere_roll_timestep_s=0.0005),
    "MuJoCo's plane, RK4 10 ms": SceneSettings(**MUJOCO),
    "MuJoCo's plane, RK4 5 ms": SceneSettings(**MUJOCO, plane_integrator="RK4", plane_timestep_s=0.005),
    "MuJoCo's plane, implicitfast 2 ms, the skid RK4": SceneSettings(**MUJOCO, plane_integrator="implicitfast",
                                                                     plane_timestep_s=0.002, skid_integrator="RK4"),
    "heightfield, RK4 1 ms, crossed twin": SceneSettings(roll_contact="hfield"),
}


def commands(green) -> list[tuple[float, float]]:
    to_hole = np.subtract(green.hole_m, green.start_m)
    bearing = float(np.degrees(np.arctan2(to_hole[1], to_hole[0])))
    return [(swing, bearing + offset) for swing in (1.0, 1.5, 2.0, 2.5) for offset in (-2.0, 0.0, 2.0)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[3, 7, 41, 72])
    args = parser.parse_args()
    names = list(SETTINGS)
    distances = {name: [] for name in names}
    seconds = dict.fromkeys(names, 0.0)
    for seed in args.seeds:
        green = random_green_for(seed)
        ends = {}
        for name in names:
            sim = PuttSimulator(green, settings=SETTINGS[name], result_cache_size=0)
            start = time.perf_counter()
            ends[name] = np.array([sim.putt(*command).final_position_m[:2] for command in commands(green)])
            seconds[name] += time.perf_counter() - start
        for name in names:
            distances[name] += np.hypot(*(ends[name] - ends[names[0]]).T).tolist()
    print(f"seeds {args.seeds}: {len(distances[names[0]])} putts per setting\n")
    print("| setting | median (mm) | 90th pct (mm) | largest (mm) | time per putt vs default |")
    print("|---|---|---|---|---|")
    for name in names[1:] + names[:1]:
        mm = 1000 * np.array(distances[name])
        print(f"| {name} | {np.median(mm):.1f} | {np.percentile(mm, 90):.1f} | {mm.max():.1f} "
              f"| {seconds[name] / seconds[names[1]]:.2f} |")


if __name__ == "__main__":
    main()
