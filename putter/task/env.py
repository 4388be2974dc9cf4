"""A dm_env.Environment with one putt per step, every putt played from the start.

Actions, observations, rewards and episode ends are putter.task.putting_task's (shared with putter.task.suite and
putter.task.gym): the action is [swing_radps, direction_deg]; the observation a dict of the states
s1..s5 and the last putt's outcome (and the green's elevation map, given a `survey`:
putter.task.perception); the reward a dict of the strength and direction parts. The
episode ends at the first hole-in-one (termination, discount 0) or after `max_putts` putts
(truncation, discount 1).

`putt(action)` plays the same putt as `step(action)` and returns the whole putter.task.putting_task.PuttStep
instead of a TimeStep: the simulator's result, and the feedback the agent learns from.
"""

from __future__ import annotations

import dm_env

from controllers.elevation_map import ElevationMap
from putter.task.putting_task import OUTCOME_KEYS, STOP_REASONS, PuttStep, PuttTask
from putter.task.rewards import RewardShape
from putter.world.sim import PuttSimulator

__all__ = ["OUTCOME_KEYS", "STOP_REASONS", "PuttingEnv"]


class PuttingEnv(dm_env.Environment):
    """One putt per step on `green` (a putter.world.greens.Green)."""

    def __init__(self, green, *, reward_shape: RewardShape = RewardShape(), max_putts: int = 1000,
                 simulator: PuttSimulator | None = None, survey: ElevationMap | None = None):
        self.task = PuttTask(green, reward_shape=reward_shape, max_putts=max_putts, survey=survey)
        self.green = green
        self.simulator = simulator or PuttSimulator(green)
        self.max_putts = self.task.max_putts
        self.states = self.task.states
        self.survey = survey
        self._needs_reset = True

    def reset(self) -> dm_env.TimeStep:
        self.task.reset()
        self._needs_reset = False
        return dm_env.restart(self.task.observation(None))

    def putt(self, action) -> PuttStep:
        """Play one putt of the episode begun by reset(): its result, its feedback and whether it ends
        the episode. After the episode's last putt, reset() comes first (RuntimeError otherwise)."""
        return self.after_putt(self.simulator.putt(*self.command(action)))

    def command(self, action) -> tuple[float, float]:
        """`putt` in two halves, for a caller that plays the putt itself: the simulator's command
        (swing_radps, direction_deg) of `action`, then `after_putt` of its result."""
        if self._needs_reset:
            raise RuntimeError("putt: the episode has ended or not begun; call reset() first")
        return self.task.command(action)

    def after_putt(self, result) -> PuttStep:
        """The PuttStep of `result`, the simulator's putt of `command`'s command."""
        putt = self.task.after_putt(result)
        self._needs_reset = putt.last
        return putt

    def step(self, action) -> dm_env.TimeStep:
        if self._needs_reset:
            return self.reset()
        putt = self.putt(action)
        obs = self.task.observation(putt.result)
        if putt.terminated:
            return dm_env.termination(putt.rewards, obs)
        if putt.truncated:
            return dm_env.truncation(putt.rewards, obs)
        return dm_env.transition(putt.rewards, obs)

    def action_spec(self):
        return self.task.action_spec(self.simulator)

    def observation_spec(self):
        return self.task.observation_spec()

    def reward_spec(self):
        return self.task.reward_spec()
