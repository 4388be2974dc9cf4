"""The putting task every environment plays (putter.task.env, putter.task.suite, putter.task.gym): one putt per step.

Action
  [swing_radps, direction_deg]: the velocity motor's swing speed and the direction motor's
  yaw (0 deg = +x, 90 deg = straight up the green), inside the simulator's actuator limits.

Observation
  states (5,): s1..s5 (putter.task.observations); the same before every putt, since every
  putt starts from the start. The last putt's outcome: final_position_m (3,),
  launch_speed_mps, launch_direction_deg, miss_distance_m, miss_bearing_deg, and
  stop_reason, an int32 index into STOP_REASONS (zeros and -1 before the first putt).
  With a survey (putter.task.perception): elevation_map_m (rows, columns), its heights, and
  elevation_map_origin_m (2,), where its first cell lies from the start; the same before every putt.

Rewards (thesis §IV-D, putter.task.rewards)
  strength, direction: +1 holed, -1 off the green, else -mu(miss) per part. One number
  for an agent that wants a scalar: `total_reward`, their sum, in [-2, 2].

Episode end
  terminated at the first hole-in-one; truncated after `max_putts` putts without one.

Feedback
  After every putt the task makes one PuttStep: the simulator's result, the episode's end, and
  the learner's controllers.feedback.PuttFeedback (the next states, the rewards, the miss where
  the ball stopped and along its path, and the path), which the agent learns from in one call.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from dm_env import specs

from controllers.elevation_map import ElevationMap
from controllers.feedback import PuttFeedback
from controllers.roll_planner import PuttPath
from putter.task.observations import observe
from putter.task.rewards import RewardShape, part_rewards
from putter.world.rules import BALL_RADIUS_M
from putter.world.sim import PuttResult, StopReason

STOP_REASONS = tuple(r.value for r in StopReason)
OUTCOME_KEYS = ("launch_speed_mps", "launch_direction_deg", "miss_distance_m", "miss_bearing_deg")
REWARD_PARTS = ("strength", "direction")


def total_reward(rewards: dict[str, float]) -> float:
    """The strength and direction parts' sum, in [-2, 2]: +2 holed, -2 off the green."""
    return float(sum(rewards[part] for part in REWARD_PARTS))


def putt_path(result: PuttResult, green) -> PuttPath:
    """What the agent's planner reads of a putt on `green` (controllers.roll_planner.PuttPath)."""
    return PuttPath(result.times_s, result.ball_positions_m[:, :2], result.ball_quats_wxyz, green.hole_m,
                    green.stimp_ft, BALL_RADIUS_M)


@dataclasses.dataclass(frozen=True)
class PuttStep:
    """One putt: what the simulator played, what it tells the learner, and whether it ends the episode."""

    result: PuttResult
    feedback: PuttFeedback
    terminated: bool  # holed: the episode is won (discount 0)
    truncated: bool  # max_putts putts without a hole-in-one (discount 1)

    @property
    def rewards(self) -> dict[str, float]:
        return self.feedback.rewards

    @property
    def last(self) -> bool:
        return self.terminated or self.truncated


class PuttTask:
    """Observations, rewards and stop rules on `green` (a putter.world.greens.Green), counting the
    putts of the current episode."""

    def __init__(self, green, *, reward_shape: RewardShape = RewardShape(), max_putts: int = 1000,
                 survey: ElevationMap | None = None):
        if isinstance(max_putts, bool) or not isinstance(max_putts, (int, np.integer)) or max_putts < 1:
            raise ValueError(f"max_putts: must be an integer >= 1, got {max_putts!r}")
        self.green = green
        self.reward_shape = reward_shape
        self.max_putts = int(max_putts)
        self.states = observe(green)
        self.states.setflags(write=False)  # shared by every putt's feedback
        self.putt_length_m = green.putt_length_m
        self.survey = survey  # the depth camera's map of the green, if the robot has one
        self.putts = 0  # in this episode

    def reset(self) -> None:
        self.putts = 0

    @staticmethod
    def command(action) -> tuple[float, float]:
        """(swing_radps, direction_deg) of an action: any array-like of two numbers."""
        swing_radps, direction_deg = np.asarray(action, dtype=np.float64).reshape(2).tolist()
        return swing_radps, direction_deg

    def after_putt(self, result: PuttResult) -> PuttStep:
        """Count the putt; its feedback and whether it ends the episode."""
        self.putts += 1
        return PuttStep(result, self.feedback(result), terminated=result.holed,
                        truncated=not result.holed and self.putts >= self.max_putts)

    def feedback(self, result: PuttResult) -> PuttFeedback:
        """What `result` tells the learner: the rewards, and the miss in reaches along the start->hole line."""
        length_m = self.putt_length_m
        rewards = part_rewards(result.stop_reason.value, result.miss_distance_m, result.miss_bearing_deg,
                               length_m, self.reward_shape)
        path = putt_path(result, self.green)
        return PuttFeedback(states=self.states, rewards=rewards, stop_reason=result.stop_reason.value,
                            putt_length_m=length_m, rest_along_m=length_m + result.miss_distance_m,
                            rest_bearing_miss_deg=result.miss_bearing_deg,
                            path_along_m=length_m + result.path_miss_distance_m,
                            path_bearing_miss_deg=result.path_miss_bearing_deg, path=path)

    def observation(self, result: PuttResult | None) -> dict:
        """The states and the outcome of `result` (None: before the first putt), as fresh arrays."""
        obs = {"states": self.states.copy(),
               "final_position_m": np.zeros(3) if result is None else np.array(result.final_position_m, float),
               "stop_reason": np.int32(-1 if result is None else STOP_REASONS.index(result.stop_reason.value))}
        for key in OUTCOME_KEYS:
            obs[key] = np.float64(0.0 if result is None else getattr(result, key))
        if self.survey is not None:
            obs["elevation_map_m"] = self.survey.heights_m.copy()
            obs["elevation_map_origin_m"] = np.array(self.survey.origin_m, float)
        return obs

    @staticmethod
    def action_spec(simulator) -> specs.BoundedArray:
        (s_lo, s_hi), (d_lo, d_hi) = simulator.swing_limits_radps, simulator.direction_limits_deg
        return specs.BoundedArray((2,), np.float64, minimum=[s_lo, d_lo], maximum=[s_hi, d_hi],
                                  name="swing_radps_direction_deg")

    def observation_spec(self) -> dict:
        spec = {"states": specs.Array((5,), np.float64, name="states"),
                "final_position_m": specs.Array((3,), np.float64, name="final_position_m"),
                "stop_reason": specs.BoundedArray((), np.int32, minimum=-1, maximum=len(STOP_REASONS) - 1,
                                                  name="stop_reason")}
        spec.update({key: specs.Array((), np.float64, name=key) for key in OUTCOME_KEYS})
        if self.survey is not None:
            spec["elevation_map_m"] = specs.Array(self.survey.heights_m.shape, np.float64, name="elevation_map_m")
            spec["elevation_map_origin_m"] = specs.Array((2,), np.float64, name="elevation_map_origin_m")
        return spec

    @staticmethod
    def reward_spec() -> dict:
        return {part: specs.BoundedArray((), np.float64, minimum=-1.0, maximum=1.0, name=part)
                for part in REWARD_PARTS}
