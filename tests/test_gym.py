"""putter.gym: Gymnasium's checker on both ids, the same task as putter.task.env, seeding, registration
without importing Gymnasium from `import putter`, and both render modes.

The step tests play on conftest's short flat green: a 1 m putt straight up the green, where swing
1.1 rad/s at 90 deg holes and 0.5 rad/s stops short.
"""

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import putter.gym
from putter.task.env import PuttingEnv
from putter.task.observations import observe
from putter.views.recording import read_component
from putter.world.sim import PuttSimulator
from putter.task.putting_task import OUTCOME_KEYS, STOP_REASONS
from tests.conftest import HOLED, OFF_GREEN, SHORT, flat_green, run_rendering

ACTION_SPACE_ADVICE = "symmetric and normalized"  # the checker's advice for actions not in [-1, 1]; ours are motor units


def checked(env_id: str, **kwargs) -> list[str]:
    """Run check_env on a made environment; the warnings it gave, less the action-range advice."""
    env = gymnasium.make(env_id, **kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()
    return [str(w.message) for w in caught if ACTION_SPACE_ADVICE not in str(w.message)]


@pytest.mark.parametrize("env_id, kwargs", [("putter/Putt-v0", {"green": "single_hill"}),
                                            ("putter/PuttRandomGreen-v0", {}),
                                            ("putter/Putt-v0", {"green": "single_hill", "survey_cell_m": 0.1}),
                                            ("putter/PuttRandomGreen-v0", {"survey_cell_m": 0.2})])
def test_check_env_passes_without_warnings(env_id, kwargs):
    assert checked(env_id, **kwargs) == []


def test_spaces_are_the_states_and_the_motor_limits():
    env = gymnasium.make("putter/Putt-v0", green="single_hill")
    sim = env.unwrapped.simulator
    np.testing.assert_array_equal(env.action_space.low, [sim.swing_limits_radps[0], sim.direction_limits_deg[0]])
    np.testing.assert_array_equal(env.action_space.high, [sim.swing_limits_radps[1], sim.direction_limits_deg[1]])
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs, observe(env.unwrapped.green))
    assert obs in env.observation_space
    assert env.observation_space.high[0] == pytest.approx(10 * np.hypot(5.0, 7.0))  # the 5 x 7 m diagonal, dm
    assert info["green"] == "single_hill" and info["putt_length_m"] == pytest.approx(np.hypot(2.8, 4.3))


def test_the_same_putts_as_putter_env():
    """Each step's reward is the sum of putter.task.env's two parts, its info the same outcome, and the
    episode ends where putter.task.env's does."""
    green = flat_green()
    env = putter.gym.PuttEnv(green, max_putts=3)
    reference = PuttingEnv(green, max_putts=3, simulator=PuttSimulator(green))
    env.reset(seed=0)
    reference.reset()
    for action in (SHORT, OFF_GREEN, (0.8, 90.0), "reset", (1.1, 80.0), HOLED):
        if action == "reset":
            env.reset()
            reference.reset()
            continue
        obs, reward, terminated, truncated, info = env.step(np.array(action))
        expected = reference.step(action)
        np.testing.assert_array_equal(obs, expected.observation["states"])
        assert info["rewards"] == expected.reward
        assert reward == expected.reward["strength"] + expected.reward["direction"]
        assert terminated == (expected.last() and expected.discount == 0.0)
        assert truncated == (expected.last() and expected.discount == 1.0)
        assert info["stop_reason"] == STOP_REASONS[expected.observation["stop_reason"]]
        np.testing.assert_array_equal(info["final_position_m"], expected.observation["final_position_m"])
        for key in OUTCOME_KEYS:
            assert info[key] == expected.observation[key]
    assert truncated is False and terminated is True  # the last putt holed
    assert reward == 2.0


def test_truncated_after_max_putts_and_terminated_at_a_hole_in_one():
    env = putter.gym.PuttEnv(flat_green(), max_putts=2)
    env.reset(seed=0)
    assert env.step(SHORT)[2:4] == (False, False)
    assert env.step(SHORT)[2:4] == (False, True)
    env.reset()
    _, reward, terminated, truncated, info = env.step(HOLED)
    assert (terminated, truncated, reward, info["stop_reason"], info["putts"]) == (True, False, 2.0, "holed", 1)
    _, reward, _, _, info = env.step(OFF_GREEN)
    assert (reward, info["stop_reason"]) == (-2.0, "off_green")


@pytest.mark.parametrize("max_putts", [0, -3, 2.5])
def test_max_putts_must_be_a_positive_integer(max_putts):
    with pytest.raises(ValueError, match="max_putts"):
        gymnasium.make("putter/Putt-v0", green="flat", max_putts=max_putts)


def test_a_random_green_per_reset_drawn_from_the_seed():
    def episode(seed):
        env = gymnasium.make("putter/PuttRandomGreen-v0", max_putts=5)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        steps = [env.step(env.action_space.sample()) for _ in range(2)]
        return env, obs, steps

    env_a, obs_a, steps_a = episode(11)
    env_b, obs_b, steps_b = episode(11)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(env_a.unwrapped.green.heights_m, env_b.unwrapped.green.heights_m)
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(steps_a, steps_b):
        assert (r1, te1, tr1, i1["stop_reason"]) == (r2, te2, tr2, i2["stop_reason"])
        np.testing.assert_array_equal(i1["final_position_m"], i2["final_position_m"])
    # another seed, and the next reset, draw other greens
    _, obs_c, _ = episode(12)
    assert not np.array_equal(obs_a, obs_c)
    next_obs, _ = env_a.reset()
    assert not np.array_equal(next_obs, obs_a)
    assert next_obs in env_a.observation_space
    with pytest.raises(TypeError, match="green"):
        putter.gym.PuttRandomGreenEnv(green="flat")


def test_import_putter_leaves_gymnasium_and_dm_control_out_and_the_module_form_registers():
    code = ("import sys\n"
            "import putter, putter.cli.main, putter.task.env, putter.lab.training\n"
            "assert not {'gymnasium', 'dm_control'} & set(sys.modules), 'gymnasium or dm_control imported'\n"
            "import putter.task.suite\n"
            "assert 'gymnasium' not in sys.modules, 'gymnasium imported by putter.task.suite'\n"
            "import gymnasium\n"
            "assert 'putter/Putt-v0' not in gymnasium.registry\n"
            "env = gymnasium.make('putter.gym:putter/Putt-v0', green='flat', max_putts=3)\n"
            "obs, _ = env.reset(seed=0)\n"
            "assert 'putter/PuttRandomGreen-v0' in gymnasium.registry\n"
            "print('OK', obs.shape)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "OK (5,)" in done.stdout


def test_register_envs_is_idempotent():
    spec = gymnasium.spec("putter/Putt-v0")
    gymnasium.register_envs(putter.gym)
    putter.gym.register_envs()
    assert gymnasium.spec("putter/Putt-v0") is spec
    assert spec.entry_point == "putter.gym:PuttEnv" and spec.max_episode_steps is None


def test_a_bad_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode"):
        putter.gym.PuttEnv("flat", render_mode="human")


def test_a_bad_recording_argument_is_named_as_the_env_names_it(tmp_path):
    from putter.views.recording import RecordingError

    with pytest.raises(RecordingError, match=r"^rerun_path: .*must end in \.rrd$"):
        putter.gym.PuttEnv("flat", render_mode="rerun", rerun_path=tmp_path / "gym.txt")
    with pytest.raises(RecordingError, match=r"^rerun_every: 0: must be a positive integer$"):
        putter.gym.PuttEnv("flat", render_mode="rerun", rerun_path=tmp_path / "gym.rrd", rerun_every=0)


def test_rerun_render_mode_records_every_putt(tmp_path):
    path = tmp_path / "gym.rrd"
    env = gymnasium.make("putter/Putt-v0", green=flat_green(), max_putts=3, render_mode="rerun", rerun_path=path)
    env.reset(seed=0)
    infos = [env.step(action)[4] for action in (SHORT, (0.8, 91.0), HOLED)]
    assert env.render() is None
    env.close()
    root = "world/test_flat"
    putts, finals = read_component(path, f"{root}/putts/final", "Points3D:positions")
    assert putts == [0, 1, 2]
    for final, info in zip(finals, infos):
        np.testing.assert_array_equal(np.array(final[0], np.float32), info["final_position_m"].astype(np.float32))
    _, classes = read_component(path, f"{root}/putts/final", "Points3D:class_ids")
    assert classes[-1] == [1]  # holed
    episode_putts, counts = read_component(path, "learning/episode/putts", "Scalars:scalars")
    assert episode_putts == [2] and counts == [[3.0]]


RENDER = """
import sys
import warnings
import numpy as np
import gymnasium
from gymnasium.utils.env_checker import check_env
import putter.gym
from tests.conftest import flat_green

rrd = sys.argv[1]
green = flat_green(size_m=(2.0, 3.0), start_m=(1.0, 1.0), hole_m=(1.0, 2.0))  # small: quick to draw in software
env = gymnasium.make("putter/Putt-v0", green=green, render_mode="rgb_array", rerun_path=rrd, width=160, height=120)
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    check_env(env.unwrapped)  # with the render checks: both render modes, through the spec
    env.reset(seed=0)
    first = env.render()
    env.step(np.array([1.0, 100.0]))
    after = env.render()
other = [str(w.message) for w in caught if "symmetric and normalized" not in str(w.message)]
assert not other, other
assert first.shape == (120, 160, 3) and first.dtype == np.uint8, (first.shape, first.dtype)
assert first.std() > 5, first.std()
assert (first != after).any()
env.close()
print("rendered")
"""


def test_rgb_array_render_and_check_env_with_render_checks(gl_backend, tmp_path):
    assert "rendered" in run_rendering(gl_backend, RENDER, str(tmp_path / "check.rrd"))


def test_with_a_survey_the_observation_holds_the_green_s_elevation_map_drawn_from_the_seed():
    env = gymnasium.make("putter/Putt-v0", green=flat_green(), survey_cell_m=0.1, survey_noise_m=0.0)
    obs, info = env.reset(seed=0)
    green = env.unwrapped.green
    assert set(obs) == {"states", "elevation_map_m"} and obs in env.observation_space
    assert obs["elevation_map_m"].shape == (round(green.size_m[1] / 0.1) + 1, round(green.size_m[0] / 0.1) + 1)
    np.testing.assert_array_equal(obs["elevation_map_m"], 0.0)  # the flat green, without noise
    np.testing.assert_allclose(info["elevation_map_origin_m"], -np.array(green.start_m))
    obs, *_ = env.step(HOLED)
    np.testing.assert_array_equal(obs["states"], observe(green))
    noisy = [gymnasium.make("putter/PuttRandomGreen-v0", survey_cell_m=0.1) for _ in range(2)]
    first, again = (e.reset(seed=7)[0]["elevation_map_m"] for e in noisy)
    np.testing.assert_array_equal(first, again)
    other = noisy[0].reset(seed=8)[0]["elevation_map_m"]
    assert first.shape == other.shape and not np.array_equal(first, other)


@pytest.mark.parametrize("kwargs, problem", [({"survey_cell_m": 0.001}, "survey_cell_m: must lie in \\[0.01, 1\\]"),
                                             ({"survey_cell_m": 0.1, "survey_noise_m": -0.1},
                                              "survey_noise_m: must lie in \\[0, 0.05\\]")])
def test_a_bad_survey_argument_is_named(kwargs, problem):
    with pytest.raises(ValueError, match=problem):
        gymnasium.make("putter/Putt-v0", green="single_hill", **kwargs)
