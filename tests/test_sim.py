"""The putt simulator: determinism, stop reasons, miss geometry, and clear errors."""

import numpy as np
import pytest

from putter.world.greens import load_green, resolve_green
from putter.world.rules import BALL_RADIUS_M
from putter.world.scene import SceneSettings
from putter.world.sim import CommandError, PuttSimulator, SimulationError, StopReason, miss_of, path_miss_of
from tests.conftest import flat_green

ARRAYS = ("final_position_m", "times_s", "ball_positions_m", "ball_quats_wxyz", "arm_positions_m", "arm_quats_wxyz")


def test_same_command_gives_bit_identical_results(bundled_sims):
    sim = PuttSimulator(bundled_sims["single_hill"].green, result_cache_size=0)  # every putt simulated
    first = sim.putt(1.7, 110.0)
    sim.putt(0.8, 60.0)  # an unrelated putt in between must leave no trace
    again = sim.putt(1.7, 110.0)
    assert again is not first
    fresh = PuttSimulator(sim.green).putt(1.7, 110.0)
    for other in (again, fresh):
        assert other.summary() == first.summary()
        for name in ARRAYS:
            assert np.array_equal(getattr(other, name), getattr(first, name)), name


def test_repeated_command_is_answered_from_the_result_cache(short_flat_sim):
    sim = PuttSimulator(short_flat_sim.green, result_cache_size=2)
    first = sim.putt(0.7, 90.0)
    assert sim.putt(0.7, 90.0) is first and sim.cache_hits == 1
    with pytest.raises(ValueError, match="read-only"):
        first.final_position_m[0] = 0.0  # a shared result cannot be edited by one of its callers
    sim.putt(0.71, 90.0)
    sim.putt(0.72, 90.0)  # the cache holds two: the oldest, 0.7, is dropped
    replayed = sim.putt(0.7, 90.0)
    assert replayed is not first and replayed.summary() == first.summary() and sim.cache_hits == 1


def test_short_putt_comes_to_rest_on_the_green(short_flat_sim):
    result = short_flat_sim.putt(0.5, 90.0)
    assert result.stop_reason is StopReason.AT_REST
    assert result.miss_distance_m < 0  # short of the hole, 1 m away
    assert np.linalg.norm(np.diff(result.ball_positions_m[-20:], axis=0), axis=1).max() < 1e-4
    assert result.final_position_m[2] == pytest.approx(BALL_RADIUS_M, abs=1e-3)


def test_holed_putt_is_detected(short_flat_sim):
    result = short_flat_sim.putt(1.1, 90.0)
    assert result.stop_reason is StopReason.HOLED
    assert result.holed and result.miss_distance_m == 0.0
    assert np.hypot(*(result.final_position_m[:2] - short_flat_sim.green.hole_m)) < 0.054


def test_ball_past_the_rectangle_is_off_green(short_flat_sim):
    result = short_flat_sim.putt(4.0, 88.0)
    assert result.stop_reason is StopReason.OFF_GREEN
    assert result.final_position_m[1] > short_flat_sim.green.size_m[1] - 0.1


def test_off_green_follows_a_curved_outline():
    green = load_green(resolve_green("two_hills_curved"))
    target = np.array([4.6, 3.5])
    assert not green.contains(target) and 0 < target[0] < green.size_m[0]  # inside the rectangle only
    sim = PuttSimulator(green)
    result = sim.release((2.5, 3.5), (2.5, 0.0))
    assert result.stop_reason is StopReason.OFF_GREEN
    assert result.final_position_m[0] < green.size_m[0]
    assert not green.contains(result.final_position_m[:2])


def test_time_limit_stops_a_rolling_ball():
    sim = PuttSimulator(flat_green(), time_limit_s=0.5)
    assert sim.putt(1.0, 90.0).stop_reason is StopReason.TIMEOUT


def test_trajectory_is_sampled_at_100_hz(short_flat_sim):
    result = short_flat_sim.putt(0.8, 90.0)
    assert np.diff(result.times_s).max() <= 0.0101
    assert result.ball_positions_m.shape == (len(result.times_s), 3)
    assert result.arm_quats_wxyz.shape == (len(result.times_s), 2, 4)


def test_miss_geometry():
    # Hole 4 m straight up the green; ball stopped 0.5 m short and 0.3 m to the right.
    distance, bearing = miss_of((0.0, 0.0), (0.0, 4.0), (0.3, 3.5))
    assert distance == pytest.approx(-0.5)
    assert bearing == pytest.approx(-np.degrees(np.arctan2(0.3, 3.5)))
    distance, bearing = miss_of((0.0, 0.0), (0.0, 4.0), (-0.3, 4.5))
    assert distance == pytest.approx(0.5) and bearing > 0  # long and left


def test_path_miss_reads_the_apex_and_the_pass_by_the_hole():
    # Hole 4 m up. The ball went 3 m up, 0.3 m right, then rolled back down to 1 m.
    rolled_back = [(0.0, 0.0), (0.1, 1.5), (0.3, 3.0), (0.2, 2.0), (0.1, 1.0)]
    distance, bearing = path_miss_of((0.0, 0.0), (0.0, 4.0), rolled_back)
    assert distance == pytest.approx(-1.0)  # its reach, not where it ended (-3 m)
    assert bearing == pytest.approx(-np.degrees(np.arctan2(0.3, 3.0)))  # the apex is nearest the hole
    # Passed 0.2 m left of the hole and stopped 1 m past it, curling right.
    ran_past = [(0.0, 0.0), (-0.2, 4.0), (0.4, 5.0)]
    distance, bearing = path_miss_of((0.0, 0.0), (0.0, 4.0), ran_past)
    assert distance == pytest.approx(1.0)
    assert bearing == pytest.approx(np.degrees(np.arctan2(0.2, 4.0)))  # left where it passed the hole
    assert miss_of((0.0, 0.0), (0.0, 4.0), ran_past[-1])[1] < 0  # its resting point reads right
    # Sent straight away from the hole: read on its way out, not at the start (no bearing there).
    distance, bearing = path_miss_of((0.0, 0.0), (0.0, 4.0), [(0.0, 0.0), (0.0, -0.5), (0.0, -1.0)])
    assert distance == pytest.approx(-4.0) and abs(bearing) == pytest.approx(180.0)


def test_putt_result_carries_path_misses(short_flat_sim):
    result = short_flat_sim.putt(0.8, 90.0)
    assert result.stop_reason is StopReason.AT_REST
    # On flat ground a ball rolls straight and never back: its reach is where it stopped.
    assert result.path_miss_distance_m == pytest.approx(result.miss_distance_m, abs=2e-3)
    assert result.path_miss_bearing_deg == pytest.approx(result.miss_bearing_deg, abs=0.1)


@pytest.mark.parametrize("swing, direction, field", [
    (float("nan"), 90.0, "swing_radps"),
    (1.0, float("inf"), "direction_deg"),
    (9.0, 90.0, "swing_radps"),
    (0.05, 90.0, "swing_radps"),
    (1.0, 200.0, "direction_deg"),
])
def test_bad_commands_are_rejected(short_flat_sim, swing, direction, field):
    with pytest.raises(CommandError, match=field):
        short_flat_sim.putt(swing, direction)


def test_divergence_raises_instead_of_returning_nan():
    """MuJoCo diverging where it steps the ball (here in the cup zone, 5 cm from the hole)."""
    sim = PuttSimulator(flat_green())
    sim.model.opt.gravity[:] = [0.0, 0.0, -1e9]
    with pytest.raises(SimulationError, match="diverged|fell through"):
        sim.release((2.5, 1.95), (0.0, 0.5))


@pytest.mark.parametrize("roll_contact, start_m, message", [("hfield", (2.5, 1.5), "fell through"),
                                                             ("tangent_plane", (1.0, 1.0), "sank through")])
def test_ball_falling_through_the_green_raises(roll_contact, start_m, message):
    """Steps far too coarse: the ball sinks through the heightfield near the hole, or through the
    plane far from it (MuJoCo's plane physics)."""
    sim = PuttSimulator(flat_green(), settings=SceneSettings(roll_contact=roll_contact, plane_physics="mujoco"))
    sim.scene.timestep_s = sim.scene.roll_timestep_s = sim.scene.plane_timestep_s = 0.2
    with pytest.raises(SimulationError, match=message):
        sim.release(start_m, (0.0, 0.5))


@pytest.mark.parametrize("field", ["plane_timestep_s", "skid_timestep_s", "cup_timestep_s"])
def test_a_plane_step_that_does_not_divide_the_sample_is_refused(field):
    with pytest.raises(ValueError, match=field):
        PuttSimulator(flat_green(), settings=SceneSettings(**{field: 0.003}))


def test_each_phase_steps_the_model_as_the_scene_says():
    """Scene.enter: the stroke and strike on the template's integrator and the heightfields, the
    strike at its finer timestep, the roll with its integrator at the cup's finer timestep, the plane's steps on the plane, the
    skid's on the plane at their finer timestep (MuJoCo's plane physics)."""
    sim = PuttSimulator(flat_green(), result_cache_size=0, settings=SceneSettings(plane_physics="mujoco"))
    s, m = sim.scene, sim.model
    expected = {"stroke": (s.stroke_integrator, s.timestep_s, False),
                "strike": (s.stroke_integrator, s.strike_timestep_s, False),
                "roll": (s.roll_integrator, s.roll_timestep_s, False),
                "plane": (s.plane_integrator, s.plane_timestep_s, True),
                "skid": (s.plane_integrator, s.skid_timestep_s, True)}
    assert s.timestep_s != s.strike_timestep_s and s.timestep_s != s.plane_timestep_s != s.skid_timestep_s
    for phase in ("plane", "stroke", "skid", "plane", "strike", "roll"):
        s.enter(m, phase)
        integrator, timestep_s, on_plane = expected[phase]
        assert (m.opt.integrator, m.opt.timestep) == (integrator, timestep_s), phase
        assert m.geom_contype[s.plane_geom] == on_plane, phase
        assert all(m.geom_contype[g] == (not on_plane) for g in s.surface_geoms), phase
    before = sim.putt(1.1, 90.0)
    assert before.step_counts["skid"] > 0 and before.step_counts["plane"] > 0
    s.enter(m, "plane")  # a putt starts from its own phase whatever the model was left in
    after = sim.putt(1.1, 90.0)
    assert before.final_position_m.tobytes() == after.final_position_m.tobytes()


def test_the_ball_rests_still_while_the_head_swings_down():
    """Far from the ball the stroke skips the contacts and holds the ball where it settled on the green:
    until the strike it moves by less than a micrometre, and sits as deep in the green as a ball at rest."""
    sim = PuttSimulator(flat_green(), result_cache_size=0)
    samples = sim.stroke(1.5, 90.0)
    before_strike = samples.arrays()["ball_positions_m"][1:-2]  # the first row is the reset's, before it settled
    assert len(before_strike) > 5
    assert np.ptp(before_strike, axis=0).max() < 1e-6
    settled_depth_m = sim.scene.ball_rest_height(before_strike[0][:2]) - before_strike[0][2]
    assert 0.0 < settled_depth_m < 2e-5  # the soft contact carries the ball's weight a few micrometres in


@pytest.mark.parametrize("batched", ["_held_strike_steps", "_held_stroke_steps"])
def test_the_held_approach_in_one_call_steps_as_one_at_a_time(monkeypatch, batched):
    """The held approach, the stroke's last single steps and the strike's, is stepped in as few calls as
    the trajectory samples allow; stepped one step a call instead, every putt comes out the same, bit
    for bit."""
    green = flat_green()
    results = []
    for one_at_a_time in (False, True):
        sim = PuttSimulator(green, result_cache_size=0)
        if one_at_a_time:
            monkeypatch.setattr(sim, batched, lambda *args: 1)
        results.append([sim.putt(swing, 91.0) for swing in (0.1, 0.4, 1.1, 2.3, 4.0, 5.0)])
    for batched, single in zip(*results):
        for field in ("final_position_m", "ball_positions_m", "times_s", "arm_quats_wxyz"):
            assert getattr(batched, field).tobytes() == getattr(single, field).tobytes(), field
        assert batched.step_counts == single.step_counts and batched.launch_speed_mps == single.launch_speed_mps


def test_a_release_rolls_along_the_slope():
    """A ball set down rolling down a slope moves along it and stays on it: its centre keeps the ball's
    radius from the green at every sample (set down level, it would leave the slope and fly)."""
    from putter.world.probes import sloped_green
    from putter.world.rules import BALL_RADIUS_M

    sim = PuttSimulator(sloped_green(0.03))
    result = sim.release((1.5, 2.0), (0.0, -1.0))  # downhill, onto the flat below the slope
    rolled = result.ball_positions_m[1:]  # the first row is where it was set down, its centre r above the green
    on_slope = rolled[rolled[:, 1] > 0.2]
    assert len(on_slope) > 20
    heights = sim.green.height_at(on_slope[:, :2])
    nz = 1.0 / np.sqrt(1.0 + 0.03**2)
    assert np.abs(on_slope[:, 2] - heights - BALL_RADIUS_M / nz).max() < 1e-9
