"""putter.suite: the dm_control environment (dm_env's contract, the same task as putter.task.env, the
physics' named accessors, rendering).

Most tests play on conftest's short flat green: a 1 m putt straight up the green, where swing
1.1 rad/s at 90 deg holes and 0.5 rad/s stops short.
"""

import math

import dm_env
import numpy as np
import pytest
from absl.testing import absltest
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base
from dm_env import test_utils

import putter.suite
from putter.task.perception import survey as putter_survey
from putter.task.env import PuttingEnv
from putter.world.rules import BALL_DIAMETER_M, BALL_RADIUS_M, CUP_RADIUS_M
from putter.world.scene import BACKSWING_RAD
from putter.world.sim import CommandError, PuttSimulator
from tests.conftest import CONTRACT_ACTIONS, HOLED, MISSES, OFF_GREEN, SHORT, flat_green, run_rendering


def make_env(**kwargs) -> putter.suite.Environment:
    return putter.suite.load(green=flat_green(), **kwargs)


class SuiteContractTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """dm_env's own interface checks (as putter.task.env's). Its default action is the action spec's minimum."""

    def make_object_under_test(self):
        return make_env(max_putts=4)

    def make_action_sequence(self):
        return map(np.array, CONTRACT_ACTIONS)


@pytest.fixture
def env():
    return make_env(max_putts=1000)


def test_the_pieces_are_dm_controls():
    env = putter.suite.load(green="single_hill")
    assert isinstance(env, control.Environment)
    assert isinstance(env.physics, dm_mujoco.Physics) and isinstance(env.task, base.Task)
    # the physics wraps the simulator's own model and data
    assert env.physics.model.ptr is env.physics.simulator.model
    assert env.physics.data.ptr is env.physics.simulator.data


@pytest.mark.parametrize("surveyed", [False, True], ids=["states", "with a survey"])
def test_the_same_timesteps_as_putter_env(surveyed):
    """Holes, misses, off the green and truncation: step for step what putter.task.env gives, and with
    a survey the same elevation map in every observation."""
    green = flat_green()
    survey = putter_survey(green, cell_m=0.1, noise_m=0.002, rng=np.random.default_rng(3)) if surveyed else None
    suite_env = putter.suite.load(green=green, max_putts=3, survey=survey)
    dm_env_ = PuttingEnv(green, max_putts=3, simulator=PuttSimulator(green), survey=survey)
    assert ("elevation_map_m" in suite_env.observation_spec()) == surveyed
    actions = [SHORT, HOLED, None, OFF_GREEN, *MISSES[1:3], None, MISSES[3]]
    for action in actions:
        if action is None:
            got, expected = suite_env.reset(), dm_env_.reset()
        else:
            got, expected = suite_env.step(action), dm_env_.step(action)
        assert got.step_type == expected.step_type
        assert got.reward == expected.reward and got.discount == expected.discount
        assert got.observation.keys() == expected.observation.keys()
        for key, value in expected.observation.items():
            np.testing.assert_array_equal(got.observation[key], value, err_msg=key)
    assert suite_env.observation_spec() == dm_env_.observation_spec()
    assert suite_env.reward_spec() == dm_env_.reward_spec()
    assert suite_env.action_spec() == dm_env_.action_spec()


def test_the_ball_and_arm_address_the_start_after_reset(env):
    env.step(SHORT)  # ignored: the first step resets
    physics = env.physics
    np.testing.assert_array_equal(physics.ball_position(), physics.start_position())
    assert physics.ball_position()[2] == pytest.approx(BALL_RADIUS_M, abs=1e-4)  # resting on the flat green
    assert np.linalg.norm(physics.ball_velocity()) == 0.0
    assert physics.arm_swing_rad() == pytest.approx(-BACKSWING_RAD)
    assert physics.arm_yaw_deg() == pytest.approx(90.0)  # aimed straight up at the hole
    assert physics.ball_to_hole_m() == pytest.approx(1.0, abs=1e-9)
    # the head hangs behind the ball, below the pivot
    assert physics.head_position()[1] < physics.ball_position()[1]


@pytest.mark.parametrize("action", MISSES)
def test_a_step_leaves_the_ball_where_the_putt_stopped(env, action):
    env.reset()
    timestep = env.step(action)
    physics, result = env.physics, env.physics.last_result
    assert result.stop_reason.value in ("at_rest", "timeout")
    np.testing.assert_array_equal(physics.ball_position(), timestep.observation["final_position_m"])
    assert np.linalg.norm(physics.ball_velocity()) < physics.simulator.rest_speed_mps
    assert physics.time() == result.sim_time_s
    assert physics.ball_to_hole_m() == pytest.approx(
        float(np.hypot(*(result.final_position_m[:2] - np.array(physics.simulator.green.hole_m)))))
    assert physics.arm_yaw_deg() == pytest.approx(action[1], abs=0.5)  # the direction servo held its aim


def test_a_hole_in_one_ends_with_the_ball_in_the_cup(env):
    env.reset()
    timestep = env.step(HOLED)
    assert timestep.step_type is dm_env.StepType.LAST and timestep.discount == 0.0
    physics = env.physics
    assert physics.ball_to_hole_m() < CUP_RADIUS_M
    assert physics.ball_position()[2] < physics.hole_position()[2] - BALL_DIAMETER_M


def test_the_actuators_show_the_command_in_their_units(env):
    env.reset()
    env.physics.set_command(1.25, 60.0)
    np.testing.assert_allclose(env.physics.named.data.ctrl[["swing", "direction"]], [1.25, math.radians(60.0)])


def test_one_step_is_one_whole_putt(env):
    env.reset()
    with pytest.raises(RuntimeError, match="set_command"):
        env.physics.step()
    env.physics.set_command(*SHORT)
    with pytest.raises(ValueError, match="nstep"):
        env.physics.step(2)
    with pytest.raises(CommandError, match="direction_deg"):
        env.step((1.0, 270.0))


def test_the_physics_refuses_a_caching_simulator():
    with pytest.raises(ValueError, match="result_cache_size"):
        putter.suite.Physics(PuttSimulator(flat_green()))


RENDER = """
import numpy as np
import putter.suite
from tests.conftest import flat_green
env = putter.suite.load(green=flat_green(size_m=(2.0, 3.0), start_m=(1.0, 1.0), hole_m=(1.0, 2.0)))
env.reset()
before = env.physics.render(height=120, width=160)
env.step([1.0, 100.0])
after = env.physics.render(height=120, width=160)
assert before.shape == (120, 160, 3) and before.dtype == np.uint8, (before.shape, before.dtype)
assert before.std() > 5, before.std()  # the green on black, not a blank frame
assert (before != after).any()  # the ball and the arm moved
print("rendered", env.physics.last_result.stop_reason.value)
"""


def test_physics_render_gives_a_camera_image(gl_backend):
    assert "rendered" in run_rendering(gl_backend, RENDER)
