"""Calibrate the putter on the bundled flat green and print the `tuned` preset's calibration as TOML:
the planner's `putter_launches` and the strength ANFIS's flat-green prior (putter.lab.putter_calibration).

    python scripts/calibrate_putter.py [--preset tuned]

Recalibrate when the putter, the strike or the stimp calibration changes; tests/test_putter_calibration.py
fails while the bundled preset and the simulator disagree.
"""

from __future__ import annotations

import argparse

from controllers.presets import PresetError, load_preset
from putter.lab.putter_calibration import CALIBRATION_SWINGS_RADPS, PRIOR_LENGTHS_M, calibrate_putter


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="tuned", help="a preset with a [planner] (its settings read the putts)")
    args = parser.parse_args()
    try:
        preset = load_preset(args.preset)
    except PresetError as error:
        parser.error(str(error))
    if preset.planner is None:
        parser.error(f"{args.preset}: planner: the preset has no [planner] to calibrate")
    calibration = calibrate_putter(preset.planner, aim_past_hole_m=preset.strength.aim_past_hole_m)
    slope, intercept = calibration.prior
    low, high = PRIOR_LENGTHS_M
    print(f"# flat green: roll = {calibration.roll_per_swing2_m:.4f} m x swing^2; the line through the swings that roll "
          f"{low:g} and {high:g} m + {preset.strength.aim_past_hole_m:g} m")
    print("[strength.anfis]")
    print(f"prior_slope = {slope:.4f}")
    print(f"prior_intercept = {intercept:.4f}")
    print(f"[planner]  # swings {', '.join(f'{s:g}' for s in CALIBRATION_SWINGS_RADPS)} rad/s")
    print("putter_launches = [")
    for row in calibration.launches:
        print("    [" + ", ".join(f"{v:.6g}" for v in row) + "],")
    print("]")


if __name__ == "__main__":
    main()
