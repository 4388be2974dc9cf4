"""A dm_env.Environment with one putt per step, every putt played from the start.

Action space
  float64 array (2,): [swing_radps, direction_deg], the velocity motor's swing
  speed and the direction motor's yaw (0 deg = +x, 90 deg = straight up the green).

Observation space (dict)
  states (5,): s1..s5 (putter.observations); the same before every putt, since
  every putt starts from the start.
  final_position_m (3,), launch_speed_mps, launch_direction_deg,
  miss_distance_m, miss_bearing_deg: the last putt's outcome (zeros after reset).
  stop_reason: int32 index into STOP_REASONS (-1 after reset).

Rewards (dict)
  strength, direction: +1 holed, -1 off the green, else -mu(miss) per part (putter.rewards).

Episode end
  At the first hole-in-one (termination, discount 0), or after `max_putts`
  putts (truncation, discount 1).
"""

from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs

from putter.observations import observe
from putter.rewards import RewardShape, part_rewards
from putter.sim import PuttResult, PuttSimulator, StopReason

STOP_REASONS = tuple(r.value for r in StopReason)
OUTCOME_KEYS = ("launch_speed_mps", "launch_direction_deg", "miss_distance_m", "miss_bearing_deg")


class PuttingEnv(dm_env.Environment):
    """One putt per step on `green` (a putter.greens.Green)."""

    def __init__(self, green, *, reward_shape: RewardShape = RewardShape(), max_putts: int = 1000,
                 simulator: PuttSimulator | None = None):
        if max_putts < 1:
            raise ValueError(f"max_putts: must be >= 1, got {max_putts}")
        self.green = green
        self.simulator = simulator or PuttSimulator(green)
        self.reward_shape = reward_shape
        self.max_putts = max_putts
        self.states = observe(green)
        self.putt_length_m = green.putt_length_m
        self.last_result: PuttResult | None = None
        self._putts = 0
        self._needs_reset = True

    def _observation(self, result: PuttResult | None) -> dict:
        obs = {"states": self.states.copy(),
               "final_position_m": np.zeros(3) if result is None else result.final_position_m.copy(),
               "stop_reason": np.int32(-1 if result is None else STOP_REASONS.index(result.stop_reason.value))}
        for key in OUTCOME_KEYS:
            obs[key] = np.float64(0.0 if result is None else getattr(result, key))
        return obs

    def reset(self) -> dm_env.TimeStep:
        self._putts = 0
        self._needs_reset = False
        self.last_result = None
        return dm_env.restart(self._observation(None))

    def step(self, action) -> dm_env.TimeStep:
        if self._needs_reset:
            return self.reset()
        swing_radps, direction_deg = np.asarray(action, dtype=np.float64).reshape(2)
        result = self.simulator.putt(swing_radps, direction_deg)
        self.last_result = result
        self._putts += 1
        rewards = part_rewards(result.stop_reason.value, result.miss_distance_m, result.miss_bearing_deg,
                               self.putt_length_m, self.reward_shape)
        obs = self._observation(result)
        if result.holed:
            self._needs_reset = True
            return dm_env.termination(rewards, obs)
        if self._putts >= self.max_putts:
            self._needs_reset = True
            return dm_env.truncation(rewards, obs)
        return dm_env.transition(rewards, obs)

    def action_spec(self):
        (s_lo, s_hi), (d_lo, d_hi) = self.simulator.swing_limits_radps, self.simulator.direction_limits_deg
        return specs.BoundedArray((2,), np.float64, minimum=[s_lo, d_lo], maximum=[s_hi, d_hi],
                                  name="swing_radps_direction_deg")

    def observation_spec(self):
        spec = {"states": specs.Array((5,), np.float64, name="states"),
                "final_position_m": specs.Array((3,), np.float64, name="final_position_m"),
                "stop_reason": specs.BoundedArray((), np.int32, minimum=-1, maximum=len(STOP_REASONS) - 1,
                                                  name="stop_reason")}
        spec.update({key: specs.Array((), np.float64, name=key) for key in OUTCOME_KEYS})
        return spec

    def reward_spec(self):
        return {part: specs.BoundedArray((), np.float64, minimum=-1.0, maximum=1.0, name=part)
                for part in ("strength", "direction")}
