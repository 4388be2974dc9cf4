"""The putter's calibration on a flat practice green: what a planner's launch map starts from, and
a flat-green rule of thumb for the strength ANFIS's prior.

A real putting robot is calibrated on a flat green before it meets a hilly one; here the bundled
flat green (stimp 10, the middle of the random greens' 7-13) stands in for it. Each calibration
putt is read exactly as the agent reads its own putts (controllers.roll_planner.RollPlanner.observe:
where and how fast the skid ends), and the flat-green roll of a swing gives the swing for a roll.
Nothing here knows any green but the flat one. `scripts/calibrate_putter.py` prints the result as
the preset's TOML.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from controllers.presets import PlannerConfig
from controllers.roll_planner import RollPlanner
from putter.task.putting_task import putt_path
from putter.world.greens import load_green, resolve_green
from putter.world.sim import PuttSimulator

CALIBRATION_SWINGS_RADPS = (1.6, 2.0, 2.4, 2.8)  # the random greens' putts of 2.7-6.5 m need 1.9-2.9 rad/s here
ROLL_SWINGS_RADPS = (1.2, 1.6, 2.0)  # faster balls run off the 5 x 7 m flat green (d = k swing², k ~ 0.86 m)
AIM_OFF_HOLE_DEG = 25.0  # the calibration putts pass well clear of the flat green's hole
PRIOR_LENGTHS_M = (2.7, 6.5)  # the random greens' putt lengths, over which the strength prior is a line


@dataclasses.dataclass(frozen=True)
class PutterCalibration:
    """`launches`: [swing_radps, skid_m, skid_bearing_offset_deg, speed_mps, velocity_offset_deg] per
    calibration swing (PlannerConfig.putter_launches); `roll_per_swing2_m`: the flat green's roll
    (skid included) per (rad/s)², d = k ω²; `prior`: (slope rad/s per m, intercept rad/s) of the line
    through ω(L) = sqrt((L + aim_past_hole_m) / k) at the ends of PRIOR_LENGTHS_M."""

    launches: tuple[tuple[float, float, float, float, float], ...]
    roll_per_swing2_m: float
    prior: tuple[float, float]


def calibrate_putter(planner: PlannerConfig, *, aim_past_hole_m: float) -> PutterCalibration:
    """The calibration putts on the bundled flat green, read by a planner of `planner`'s settings."""
    green = load_green(resolve_green("flat"))
    simulator = PuttSimulator(green)
    start, hole = np.asarray(green.start_m, float), np.asarray(green.hole_m, float)
    yaw_deg = float(np.degrees(np.arctan2(*(hole - start)[::-1]))) + AIM_OFF_HOLE_DEG
    reader = RollPlanner(dataclasses.replace(planner, putter_launches=()), swing_limits=simulator.swing_limits_radps,
                         yaw_limits=simulator.direction_limits_deg, aim_past_hole_m=aim_past_hole_m)
    for swing in CALIBRATION_SWINGS_RADPS:
        reader.observe([0.0], swing, yaw_deg, putt_path(simulator.putt(swing, yaw_deg), green))
    if len(reader.launches.launches) != len(CALIBRATION_SWINGS_RADPS):
        raise RuntimeError("a calibration putt's skid never ended on the flat green")
    launches = tuple((launch.swing_radps, launch.distance_m, launch.position_offset_deg, launch.speed_mps,
                      launch.velocity_offset_deg) for launch in reader.launches.launches)
    rests = [simulator.putt(swing, yaw_deg) for swing in ROLL_SWINGS_RADPS]
    if any(result.stop_reason.value != "at_rest" for result in rests):
        raise RuntimeError("a flat-green roll of the calibration left the green")
    swings = np.asarray(ROLL_SWINGS_RADPS)
    rolls_m = np.array([np.hypot(*(result.final_position_m[:2] - start)) for result in rests])
    k = float(rolls_m @ swings**2 / (swings**4).sum())
    ends = np.asarray(PRIOR_LENGTHS_M)
    swing_at_ends = np.sqrt((ends + aim_past_hole_m) / k)
    slope = float((swing_at_ends[1] - swing_at_ends[0]) / (ends[1] - ends[0]))
    return PutterCalibration(launches, k, (slope, float(swing_at_ends[0] - slope * ends[0])))
