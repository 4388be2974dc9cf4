"""Baselines beside the integrated agent: a black-box optimiser on (velocity, direction).

Nelder-Mead (scipy) treats one putt as one function evaluation, under the thesis's protocol:
every putt from the start, stopping at the first hole-in-one. It minimises the distance from
where the ball stopped to the hole (plus a 1 m penalty off the green), starting from the same
prior command the agent starts from: the preset's strength prior and the bearing to the hole.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from controllers.presets import Preset
from putter.sim import PuttSimulator, StopReason

OFF_GREEN_PENALTY_M = 1.0
INITIAL_STEP = (0.3, 5.0)  # rad/s, deg: the simplex's first spread


class _Stop(Exception):
    """Holed, or out of putts: ends the optimisation."""


def nelder_mead_putts(simulator: PuttSimulator, preset: Preset, *, max_putts: int) -> tuple[int, bool]:
    """(putts played, holed) for Nelder-Mead on (swing_radps, direction_deg)."""
    green = simulator.green
    to_hole = np.subtract(green.hole_m, green.start_m)
    prior = preset.strength.anfis
    start = np.array([prior.prior_slope * float(np.hypot(*to_hole)) + prior.prior_intercept,
                      np.degrees(np.arctan2(to_hole[1], to_hole[0]))])
    (s_lo, s_hi), (d_lo, d_hi) = simulator.swing_limits_radps, simulator.direction_limits_deg
    played = {"putts": 0, "holed": False}

    def miss_m(command):
        if played["putts"] >= max_putts:
            raise _Stop
        played["putts"] += 1
        result = simulator.putt(float(np.clip(command[0], s_lo, s_hi)), float(np.clip(command[1], d_lo, d_hi)))
        if result.holed:
            played["holed"] = True
            raise _Stop
        distance = float(np.hypot(*(result.final_position_m[:2] - green.hole_m)))
        return distance + (OFF_GREEN_PENALTY_M if result.stop_reason is StopReason.OFF_GREEN else 0.0)

    step = np.array(INITIAL_STEP)
    best = start
    try:
        while True:  # restart around the best point, with a smaller simplex, when one collapses
            simplex = np.array([best, best + [step[0], 0.0], best + [0.0, step[1]]])
            best = minimize(miss_m, best, method="Nelder-Mead",
                            options={"initial_simplex": simplex, "xatol": 1e-4, "fatol": 1e-4}).x
            step = step / 3
    except _Stop:
        return played["putts"], played["holed"]
