"""Calibrate rolling friction against the stimpmeter and write models/stimp_calibration.toml.

A stimpmeter releases the ball rolling at 1.83 m/s; the green's speed is how far
it rolls, in feet. For each target reading this bisects the rolling-friction
coefficient (third friction component of ball and green) on the bundled flat
green until the simulated roll matches.

    python scripts/calibrate_stimp.py [--check] [--roll-contact hfield|tangent_plane] [--plane-physics rolling_sphere]
"""

from __future__ import annotations

import argparse
import dataclasses
import tomllib

import numpy as np

from putter.world.greens import load_green, resolve_green
from putter.world.rules import FOOT_M, STIMP_LAUNCH_SPEED_MPS
from putter.world.scene import PLANE_PHYSICS, ROLL_CONTACTS, STIMP_CALIBRATION, SceneSettings, calibration_of
from putter.world.sim import PuttSimulator

TARGETS_FT = (7.0, 10.0, 13.0)
RELEASE_M = (2.5, 0.5)


def stimp_reading_ft(sim: PuttSimulator, rolling_friction: float | None = None) -> float:
    """Feet rolled by a ball released at 1.83 m/s straight up the flat green."""
    if rolling_friction is not None:
        sim.scene.set_rolling_friction(sim.model, rolling_friction)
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
    parser.add_argument("--roll-contact", choices=ROLL_CONTACTS, default=SceneSettings.roll_contact,
                        help="the roll's contact whose table to calibrate (default: %(default)s)")
    parser.add_argument("--plane-physics", choices=PLANE_PHYSICS, default=SceneSettings.plane_physics,
                        help="what moves the ball on the tangent plane (default: %(default)s)")
    args = parser.parse_args()
    flat = load_green(resolve_green("flat"))
    settings = SceneSettings(roll_contact=args.roll_contact, plane_physics=args.plane_physics)
    calibration = calibration_of(settings)
    if args.check:
        for stimp in (7.0, 8.5, 10.0, 11.5, 13.0):
            sim_s = PuttSimulator(dataclasses.replace(flat, stimp_ft=stimp), settings=settings)
            print(f"stimp {stimp:5.2f} ft -> rolls {stimp_reading_ft(sim_s):6.3f} ft")
        return
    sim = PuttSimulator(flat, settings=settings)
    frictions = [calibrate(t, sim) for t in TARGETS_FT]
    tables = tomllib.loads(STIMP_CALIBRATION.read_text())
    tables[calibration] = {"stimp_ft": list(TARGETS_FT), "rolling_friction": frictions}
    lines = [
        "# Rolling friction (third friction component of ball and green) that reproduces each",
        "# stimpmeter reading on flat ground: ball released rolling at 1.83 m/s; one table per",
        "# SceneSettings.roll_contact, and one for plane_physics \"rolling_sphere\" (scene.calibration_of).",
        "# Written by scripts/calibrate_stimp.py; recalibrate if the timestep or contact settings change.",
    ]
    for contact in (*ROLL_CONTACTS, "rolling_sphere"):
        if contact in tables:
            table = tables[contact]
            lines += ["", f"[{contact}]", f"stimp_ft = [{', '.join(f'{t:.1f}' for t in table['stimp_ft'])}]",
                      f"rolling_friction = [{', '.join(f'{mu:.7f}' for mu in table['rolling_friction'])}]"]
    STIMP_CALIBRATION.write_text("\n".join(lines) + "\n")
    for t, mu in zip(TARGETS_FT, frictions):
        print(f"stimp {t:4.1f} ft: rolling friction {mu:.7f} ({calibration})")


if __name__ == "__main__":
    main()
