"""Calibrate rolling friction against the stimpmeter and write models/stimp_calibration.toml.

A stimpmeter releases the ball rolling at 1.83 m/s; the green's speed is how far
it rolls, in feet. For each target reading this bisects the rolling-friction
coefficient (third friction component of ball and green) on the bundled flat
green until the simulated roll matches.

    python scripts/calibrate_stimp.py [--check]
"""

from __future__ import annotations

import argparse
import dataclasses

import mujoco
import numpy as np

from putter.greens import load_green, resolve_green
from putter.rules import FOOT_M, STIMP_LAUNCH_SPEED_MPS
from putter.scene import STIMP_CALIBRATION
from putter.sim import PuttSimulator

TARGETS_FT = (7.0, 10.0, 13.0)
RELEASE_M = (2.5, 0.5)


def stimp_reading_ft(sim: PuttSimulator, rolling_friction: float | None = None) -> float:
    """Feet rolled by a ball released at 1.83 m/s straight up the flat green."""
    if rolling_friction is not None:
        surfaces = np.flatnonzero(sim.model.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD)
        sim.model.geom_friction[[sim.scene.ball_geom, *surfaces], 2] = rolling_friction
    result = sim.release(RELEASE_M, (0.0, STIMP_LAUNCH_SPEED_MPS))
    return float(np.hypot(*(result.final_position_m[:2] - RELEASE_M))) / FOOT_M


def calibrate(target_ft: float, sim: PuttSimulator) -> float:
    low, high = 0.0005, 0.01  # roll distance falls as friction rises
    for _ in range(30):
        mid = np.sqrt(low * high)
        if stimp_reading_ft(sim, mid) > target_ft:
            low = mid
        else:
            high = mid
    return float(np.sqrt(low * high))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only print the readings of the current table")
    args = parser.parse_args()
    flat = load_green(resolve_green("flat"))
    sim = PuttSimulator(flat)
    if args.check:
        for stimp in (7.0, 8.5, 10.0, 11.5, 13.0):
            sim_s = PuttSimulator(dataclasses.replace(flat, stimp_ft=stimp))
            print(f"stimp {stimp:5.2f} ft -> rolls {stimp_reading_ft(sim_s):6.3f} ft")
        return
    frictions = [calibrate(t, sim) for t in TARGETS_FT]
    lines = [
        "# Rolling friction (third friction component of ball and green) that reproduces each",
        "# stimpmeter reading on flat ground: ball released rolling at 1.83 m/s.",
        "# Written by scripts/calibrate_stimp.py; recalibrate if the timestep or contact settings change.",
        f"stimp_ft = [{', '.join(f'{t:.1f}' for t in TARGETS_FT)}]",
        f"rolling_friction = [{', '.join(f'{mu:.7f}' for mu in frictions)}]",
    ]
    STIMP_CALIBRATION.write_text("\n".join(lines) + "\n")
    for t, mu in zip(TARGETS_FT, frictions):
        print(f"stimp {t:4.1f} ft: rolling friction {mu:.7f}")


if __name__ == "__main__":
    main()
