"""putter in dm_control: `putter.task.suite.load(green="single_hill")`, a `dm_control.rl.control.Environment`.

Built as the Control Suite's domains are: a `Physics` subclass with named accessors (the ball, the
hole, the arm), a `dm_control.suite.base.Task`, and the environment that joins them. Its actions,
observations, rewards and episode ends are putter.task.putting_task's, as in putter.task.env.

One putt per step. A putt is thousands of MuJoCo steps (the stroke at 1 ms, the strike at 0.1 ms,
the roll, partly on a tangent plane), each phase with its own timestep and integrator, so
`control.Environment`'s fixed `physics.step(n_sub_steps)` cannot play it. Here `Physics.step()`
plays the commanded putt whole through putter.world.sim.PuttSimulator, on the simulator's own MjModel
and MjData, which this Physics wraps: after a step, `physics.data` holds the putt's final state
(the ball where it stopped) and `physics.time()` the putt's simulated duration; `physics.render()`
draws it. The task's `before_step` sets the command (swing rad/s, direction deg). The
environment's `control_timestep()` is MuJoCo's 1 ms timestep, not a putt's length; `physics.time()`
after a step is.

    env = putter.task.suite.load(green="single_hill", max_putts=100)
    timestep = env.reset()
    timestep = env.step([1.5, 95.0])
    env.physics.ball_position(), timestep.reward["strength"]
"""

from __future__ import annotations

import math

import numpy as np
from dm_control import mujoco
from dm_control.mujoco import wrapper
from dm_control.rl import control
from dm_control.suite import base
from mujoco import mj_forward

from controllers.conventions import bearing_deg
from controllers.elevation_map import ElevationMap
from putter.world.greens import as_green
from putter.task.rewards import RewardShape
from putter.world.sim import PuttResult, PuttSimulator
from putter.task.putting_task import PuttStep, PuttTask


class Physics(mujoco.Physics):
    """The putting scene of a PuttSimulator (built with `result_cache_size=0`, so that every step
    plays its putt and leaves its final state in the data)."""

    def __init__(self, simulator: PuttSimulator):
        if simulator.result_cache_size != 0:
            raise ValueError("simulator: needs result_cache_size=0 (a cached putt would leave the data unchanged)")
        self.simulator = simulator
        self.last_result: PuttResult | None = None
        self._command: tuple[float, float] | None = None
        super().__init__(wrapper.MjData(simulator.data))

    def copy(self, share_model=False):
        raise NotImplementedError("Physics.copy: a putt is played by its simulator, which is not copied; "
                                  "load another environment instead")

    def reset(self, keyframe_id=None):
        super().reset(keyframe_id)
        self.last_result, self._command = None, None

    def address(self, direction_deg: float) -> None:
        """The pose before a putt: the ball at the start, the arm aimed at `direction_deg`."""
        self.simulator.address(direction_deg)

    def set_command(self, swing_radps: float, direction_deg: float) -> None:
        """The next step's putt; raises putter.world.sim.CommandError outside the actuator limits. The
        actuators' controls show it in their units (rad/s, rad)."""
        self.simulator.check_command(swing_radps, direction_deg)
        self._command = (float(swing_radps), float(direction_deg))
        self.named.data.ctrl["swing"] = swing_radps
        self.named.data.ctrl["direction"] = math.radians(direction_deg)

    def step(self, nstep: int = 1) -> None:
        """Play the commanded putt from the start to its end (`nstep` must be 1: one putt), then
        bring the data's derived quantities (body poses, contacts) up to that end state."""
        if nstep != 1:
            raise ValueError(f"nstep: a step is one whole putt, got {nstep}")
        if self._command is None:
            raise RuntimeError("Physics.step: no putt commanded (call set_command first)")
        command, self._command = self._command, None
        with self.check_invalid_state():
            self.last_result = self.simulator.putt(*command)
            mj_forward(self.model.ptr, self.data.ptr)

    # -- named accessors (green coordinates: x across, y along the green, z up; metres) --
    def ball_position(self) -> np.ndarray:
        return self.named.data.xpos["ball"].copy()

    def ball_velocity(self) -> np.ndarray:
        """The ball centre's linear velocity (m/s)."""
        return self.named.data.qvel["ball"][:3].copy()

    def hole_position(self) -> np.ndarray:
        """The cup's centre at the rim's height."""
        return np.array([*self.simulator.green.hole_m, self.simulator.scene.rim_height_m])

    def ball_to_hole_m(self) -> float:
        """The horizontal distance from the ball's centre to the cup's centre."""
        return float(np.hypot(*(self.hole_position() - self.ball_position())[:2]))

    def start_position(self) -> np.ndarray:
        """The ball's centre at the start."""
        return self.simulator.scene.ball_start_m.copy()

    def arm_yaw_deg(self) -> float:
        """The direction joint's angle (0 deg = aimed at +x)."""
        return math.degrees(float(self.named.data.qpos["yaw"][0]))

    def arm_swing_rad(self) -> float:
        """The swing joint's angle (0 = the head at the ball, negative = back)."""
        return float(self.named.data.qpos["swing"][0])

    def head_position(self) -> np.ndarray:
        return self.named.data.geom_xpos["head"].copy()


class Putt(base.Task):
    """putter.task.putting_task's putting task as a Control Suite task. The suite's reward-coloured materials
    are not in this scene, so `visualize_reward` has nothing to colour and base.Task's colouring
    hooks are not called."""

    def __init__(self, task: PuttTask, random=None):
        super().__init__(random=random)
        self.putt_task = task
        self._step: PuttStep | None = None

    def initialize_episode(self, physics: Physics) -> None:
        self.putt_task.reset()
        self._step = None
        green = self.putt_task.green
        physics.address(bearing_deg(np.subtract(green.hole_m, green.start_m)))

    def before_step(self, action, physics: Physics) -> None:
        physics.set_command(*self.putt_task.command(action))

    def after_step(self, physics: Physics) -> None:
        self._step = self.putt_task.after_putt(physics.last_result)

    def action_spec(self, physics: Physics):
        return self.putt_task.action_spec(physics.simulator)

    def observation_spec(self, physics: Physics):
        return self.putt_task.observation_spec()

    def get_reward_spec(self):
        return self.putt_task.reward_spec()

    def get_observation(self, physics: Physics) -> dict:
        return self.putt_task.observation(physics.last_result)

    def get_reward(self, physics: Physics) -> dict:
        return self._step.rewards

    def get_termination(self, physics: Physics) -> float | None:
        """The discount at an episode's end: 0 at a hole-in-one, 1 at max_putts; None before."""
        if self._step is None or not self._step.last:
            return None
        return 0.0 if self._step.terminated else 1.0


class Environment(control.Environment):
    """control.Environment with the task's reward spec (the two parts), as composer.Environment has."""

    def reward_spec(self):
        return self.task.get_reward_spec()


def load(green="single_hill", *, reward_shape: RewardShape = RewardShape(), max_putts: int = 1000,
         random=None, flat_observation: bool = False, survey: ElevationMap | None = None) -> Environment:
    """The putting environment on `green`: a bundled green's name, a sidecar path or a
    putter.world.greens.Green. `random` seeds the task's RandomState (the task itself draws nothing).
    `survey` (putter.task.perception.survey of the same green: the `perceived` preset's depth camera)
    puts its elevation map in every observation, as putter.task.env's does."""
    green = as_green(green)
    task = Putt(PuttTask(green, reward_shape=reward_shape, max_putts=max_putts, survey=survey), random=random)
    physics = Physics(PuttSimulator(green, result_cache_size=0))
    return Environment(physics, task, flat_observation=flat_observation)
