"""putter in Gymnasium (public as putter.gym): `putter/Putt-v0` (one green) and `putter/PuttRandomGreen-v0` (a new thesis
green at every reset), registered when this module is imported, as ale_py and gymnasium_robotics do:

    import gymnasium
    import putter.gym                     # or: gymnasium.register_envs(putter.gym)
    env = gymnasium.make("putter/Putt-v0", green="single_hill")
    # with no import first, Gymnasium's module form: gymnasium.make("putter.gym:putter/Putt-v0")

`import putter` does not import this module (nor Gymnasium). Both environments play putter.task.putting_task's
task, as putter.task.env and putter.task.suite do: one putt per step, every putt from the start.

Observation: Box(5,) float64, the states s1..s5 of putter.task.observations, the same before every putt:
  s1 distance, decimetres, [0, 10 x the green's diagonal];  s2 grass, [0, 1] (0 = fast, 13 ft
  stimp; 1 = slow, 7 ft);  s3 hill height, metres / 1 m, [0, 1];  s4 direction, degrees,
  [0, 180] (0 = to the right, +x; 90 = straight up the green);  s5 hill location, [-1, 1]
  (-1 = left of the start->hole line, +1 = right).
  With `survey_cell_m` (the `perceived` preset's depth camera, putter.task.perception), a Dict of
  those "states" and "elevation_map_m": the green's heights every survey_cell_m (rows along y), with
  Gaussian noise of `survey_noise_m` drawn from np_random at every reset; info["elevation_map_origin_m"]
  after a reset is where its first cell lies from the start.
Action: Box(2,) float64, [swing_radps, direction_deg] in the motors' units: the velocity motor's
  swing speed (rad/s) and the direction motor's yaw (deg, 0 = +x), within the simulator's
  swing_limits_radps and direction_limits_deg; an action outside them raises
  putter.world.sim.CommandError (gymnasium.wrappers.ClipAction clips, RescaleAction maps [-1, 1] onto them).
Reward: the thesis's (thesis §IV-D, putter.task.rewards) has two parts, strength and direction, each
  +1 holed, -1 off the green, else -mu(miss) in [-1, 0]; the reward is their sum
  (putter.task.putting_task.total_reward, in [-2, 2]) and info["rewards"] keeps both parts.
Episode: terminated at the first hole-in-one; truncated after `max_putts` putts (default 1000,
  counted by the environment itself, so it is registered without a TimeLimit).
info after a step: the putt's outcome: stop_reason ("at_rest", "holed", "off_green", "timeout"),
  final_position_m (3,), launch_speed_mps, launch_direction_deg, miss_distance_m (+ long),
  miss_bearing_deg (+ left), path_miss_distance_m, path_miss_bearing_deg, sim_time_s, rewards,
  putts (in this episode). After reset: the green's name, putt_length_m, start_m and hole_m.
Render modes: "rgb_array", an image of the scene after the last putt (ball where it stopped) from
  behind the start, where an OpenGL backend exists (MUJOCO_GL=egl or osmesa when headless);
  "rerun", every putt logged as it is played to a Rerun recording (putter.views.recording: an .rrd file
  `rerun_path` and/or a viewer at `rerun_connect`; one putt in `rerun_every` and every holed one),
  render() then returns None.
"""

from __future__ import annotations

import gymnasium
import mujoco
import numpy as np
from gymnasium import spaces

from controllers.conventions import bearing_deg
from controllers.presets import PerceptionConfig
from putter.world.green_maker import make_random_green
from putter.world.greens import MAX_ABS_HEIGHT_M, as_green
from putter.task.observations import state_bounds
from putter.task.perception import survey, survey_cells
from putter.task.rewards import RewardShape
from putter.world.sim import PuttSimulator
from putter.task.putting_task import PuttTask, total_reward

RENDER_MODES = ("rgb_array", "rerun")
OUTCOME_INFO_KEYS = ("launch_speed_mps", "launch_direction_deg", "miss_distance_m", "miss_bearing_deg",
                     "path_miss_distance_m", "path_miss_bearing_deg", "sim_time_s")
RANDOM_GREEN_SIZE_M = (5.0, 7.0)  # putter.world.green_maker's thesis green


class PuttEnv(gymnasium.Env):
    """One putt per step on `green`: a bundled green's name, a sidecar path or a putter.world.greens.Green."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 2}

    def __init__(self, green="single_hill", *, max_putts: int = 1000, reward_shape: RewardShape = RewardShape(),
                 render_mode: str | None = None, rerun_path=None, rerun_connect: str | None = None,
                 rerun_every: int = 1, width: int = 480, height: int = 360, survey_cell_m: float | None = None,
                 survey_noise_m: float = 0.002):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode: {render_mode!r} is not one of {', '.join(RENDER_MODES)}")
        self._survey_options = None
        if survey_cell_m is not None:
            try:  # the preset's ranges (controllers.presets.PerceptionConfig)
                PerceptionConfig(cell_m=survey_cell_m, noise_m=survey_noise_m, fit_spacing_m=0.0)
            except ValueError as error:
                raise ValueError(f"survey_{error}") from None
            self._survey_options = {"cell_m": survey_cell_m, "noise_m": survey_noise_m}
        self._survey = None  # the last reset's elevation map
        self.render_mode = render_mode
        self.max_putts, self.reward_shape = max_putts, reward_shape
        self._width, self._height = width, height
        self._renderer = None
        self._recorder = None
        self._putt_index, self._episode = 0, -1  # over the recording
        self._use_green(as_green(green))
        self.observation_space = self._observation_space(self.green.size_m)
        self.action_space = self._action_space()
        if render_mode == "rerun":
            from putter.views.recording import Recorder, RecordingError

            try:
                self._recorder = Recorder.open(rrd=rerun_path, connect=rerun_connect, every=rerun_every,
                                               application_id="putter_gym", recording_name=type(self).__name__)
            except RecordingError as error:
                raise error.renamed({"rrd": "rerun_path", "connect": "rerun_connect",
                                     "every": "rerun_every"}) from None

    def _use_green(self, green) -> None:
        # a putt answered from the result cache would leave the data, and the image, at an older putt's end
        options = {"result_cache_size": 0} if self.render_mode == "rgb_array" else {}
        self.green = green
        self.simulator = PuttSimulator(green, **options)
        self.task = PuttTask(green, reward_shape=self.reward_shape, max_putts=self.max_putts)
        self._green_logged = False
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _observation_space(self, size_m) -> spaces.Space:
        states = spaces.Box(*state_bounds(size_m), dtype=np.float64)
        if self._survey_options is None:
            return states
        bound = MAX_ABS_HEIGHT_M + 10 * self._survey_options["noise_m"]  # ten standard deviations of the noise
        cells = survey_cells(size_m, self._survey_options["cell_m"])
        return spaces.Dict({"states": states, "elevation_map_m": spaces.Box(-bound, bound, cells, dtype=np.float64)})

    def _observation(self):
        if self._survey is None:
            return self.task.states.copy()
        bound = self.observation_space["elevation_map_m"].high[0, 0]
        return {"states": self.task.states.copy(), "elevation_map_m": np.clip(self._survey.heights_m, -bound, bound)}

    def _action_space(self) -> spaces.Box:
        spec = self.task.action_spec(self.simulator)
        return spaces.Box(spec.minimum, spec.maximum, dtype=np.float64)

    # -- the episode -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._new_episode()
        self.task.reset()
        self._episode += 1
        green = self.green
        self.simulator.address(bearing_deg(np.subtract(green.hole_m, green.start_m)))
        info = {"green": green.name, "putt_length_m": float(green.putt_length_m),
                "start_m": np.array(green.start_m, float), "hole_m": np.array(green.hole_m, float)}
        if self._survey_options is not None:
            self._survey = survey(green, rng=self.np_random, **self._survey_options)
            info["elevation_map_origin_m"] = np.array(self._survey.origin_m, float)
        if self._recorder is not None and not self._green_logged:  # with the green's first survey
            self._recorder.log_green(green, self.simulator.scene, survey=self._survey)
            self._green_logged = True
        return self._observation(), info

    def _new_episode(self) -> None:
        """Hook run at each reset, after seeding."""

    def step(self, action):
        result = self.simulator.putt(*self.task.command(action))
        putt = self.task.after_putt(result)
        info = {"stop_reason": result.stop_reason.value, "final_position_m": np.array(result.final_position_m, float),
                **{key: float(getattr(result, key)) for key in OUTCOME_INFO_KEYS},
                "rewards": dict(putt.rewards), "putts": self.task.putts}
        if self._recorder is not None:
            self._recorder.log_putt(self._putt_index, result, rewards=putt.rewards, episode=self._episode)
            if putt.last:
                self._recorder.log_episode_end(self._putt_index, episode=self._episode, putts=self.task.putts)
        self._putt_index += 1
        return self._observation(), total_reward(putt.rewards), putt.terminated, putt.truncated, info

    # -- rendering -------------------------------------------------------------------
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.simulator.model, self._height, self._width)
        self._renderer.update_scene(self.simulator.data, camera=self._camera())
        return self._renderer.render()

    def _camera(self) -> mujoco.MjvCamera:
        """A free camera behind the start, looking along the start->hole line at its middle."""
        start, hole = np.asarray(self.green.start_m, float), np.asarray(self.green.hole_m, float)
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = [*(start + hole) / 2, float(self.green.height_at((start + hole) / 2))]
        camera.azimuth = bearing_deg(hole - start)
        camera.elevation = -35.0
        camera.distance = 0.9 * self.green.putt_length_m + 1.5
        return camera

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._recorder is not None:
            self._recorder.close(linger=False)
            self._recorder = None


class PuttRandomGreenEnv(PuttEnv):
    """A new thesis green (putter.world.green_maker, one Eq. 4.1 hill) at every reset, drawn from the
    environment's np_random, for agents that learn across greens. `max_hill_height_m` and
    `putt_length_range_m` go to make_random_green."""

    def __init__(self, *, max_hill_height_m: float = 0.3, putt_length_range_m: tuple[float, float] | None = None,
                 **kwargs):
        if "green" in kwargs:
            raise TypeError("PuttRandomGreenEnv draws its greens; it takes no green")
        self._maker_options = {"max_hill_height_m": max_hill_height_m, "putt_length_range_m": putt_length_range_m}
        # a first green, only for the spaces until the first reset (the motors are the same on every green)
        super().__init__(self._draw(np.random.default_rng(0)), **kwargs)
        self.observation_space = self._observation_space(RANDOM_GREEN_SIZE_M)

    def _draw(self, rng: np.random.Generator):
        return make_random_green(rng, name="random", size_m=RANDOM_GREEN_SIZE_M, **self._maker_options)

    def _new_episode(self) -> None:
        self._use_green(self._draw(self.np_random))


ENVIRONMENTS = {"putter/Putt-v0": "putter.gym:PuttEnv", "putter/PuttRandomGreen-v0": "putter.gym:PuttRandomGreenEnv"}


def register_envs() -> None:
    """Register both ids with Gymnasium (run on import; again does nothing)."""
    for env_id, entry_point in ENVIRONMENTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


register_envs()
