"""The `perceived` preset's depth camera (putter.task.perception) and the slope guess made from its map
(controllers.elevation_map): hand-worked maps, the survey's noise, the preset, the env and the agent."""

import dataclasses
import json
import re

import dm_env
import numpy as np
import pytest

from controllers.elevation_map import ROLLING_SLOPE_MPS2, ElevationMap, MappedGreen, bump_fitted
from controllers.persistence import PresetMismatchError, check_preset
from controllers.presets import PRESETS_DIR, PresetError, load_preset
from putter.lab.experiments.runs import random_green_for, train_on, trainee
from putter.lab.training import make_agent, make_env
from putter.task.perception import survey, survey_cells
from putter.world.sim import PuttSimulator
from tests.conftest import flat_green


def plane(cells=(41, 31), cell_m=0.1, slope=(0.02, -0.01), origin=(-1.0, -0.5)) -> ElevationMap:
    """A tilted plane's map: h = 0.02 x - 0.01 y (x, y in the planning frame)."""
    rows, columns = cells
    x = origin[0] + cell_m * np.arange(columns)[None, :]
    y = origin[1] + cell_m * np.arange(rows)[:, None]
    return ElevationMap(slope[0] * x + slope[1] * y, origin, cell_m)


def test_the_bump_fit_keeps_a_plane_and_averages_out_the_noise():
    """Bumps 5 cells apart: a plane's interior (a bump's reach from the edges) within 0.2 mm of its 6 cm
    of relief, and white noise cut to under a quarter (each bump averages about 5 x 5 cells: 1/5)."""
    ramp = plane().heights_m
    np.testing.assert_array_equal(bump_fitted(ramp, 0.0), ramp)
    assert np.abs(bump_fitted(ramp, 5.0) - ramp)[6:-6, 6:-6].max() < 2e-4
    noise = np.random.default_rng(0).normal(0.0, 0.002, (71, 51))
    assert bump_fitted(noise, 5.0).std() < 0.25 * noise.std()


def test_a_mapped_plane_s_slope_is_five_sevenths_g_times_its_gradient_and_zero_off_the_map():
    mapped = MappedGreen(plane(), fit_spacing_m=0.5, decel_mps2=0.5)
    inside = np.array([[0.0, 0.5], [0.33, 1.27], [0.9, 2.0]])  # 0.6 m (a bump and more) inside its edges
    np.testing.assert_allclose(mapped.gradient(inside), ROLLING_SLOPE_MPS2 * np.array([[0.02, -0.01]] * 3), rtol=0.03)
    np.testing.assert_array_equal(mapped.gradient(np.array([[-1.5, 0.0], [0.0, 3.6]])), 0.0)
    np.testing.assert_allclose(mapped.lower, [-1.0, -0.5])
    np.testing.assert_allclose(mapped.upper, [2.0, 3.5])
    np.testing.assert_allclose(MappedGreen(plane(), start_m=(2.0, 1.0), fit_spacing_m=0.5, decel_mps2=0.5).lower,
                               [1.0, 0.5])  # the map's origin is from the start


def test_a_map_that_is_not_a_grid_of_heights_is_refused():
    with pytest.raises(ValueError, match="heights_m must be a finite 2-D grid"):
        ElevationMap(np.zeros((2, 5)), (0.0, 0.0), 0.1)
    with pytest.raises(ValueError, match="heights_m must be a finite 2-D grid"):
        ElevationMap(np.full((4, 4), np.nan), (0.0, 0.0), 0.1)
    with pytest.raises(ValueError, match="cell_m must be > 0"):
        ElevationMap(np.zeros((4, 4)), (0.0, 0.0), 0.0)


def test_the_survey_reads_the_green_s_heights_from_the_start_with_its_noise():
    green = random_green_for(3)
    exact = survey(green, cell_m=0.1, noise_m=0.0, rng=np.random.default_rng(0))
    assert exact.heights_m.shape == survey_cells(green.size_m, 0.1) == (71, 51)
    assert exact.origin_m == pytest.approx((-green.start_m[0], -green.start_m[1]))
    row, column = 37, 12  # the cell at (1.2, 3.7) m on the green
    assert exact.heights_m[row, column] == pytest.approx(green.height_at((1.2, 3.7)), abs=1e-12)
    noisy = survey(green, cell_m=0.1, noise_m=0.002, rng=np.random.default_rng(5))
    noise = noisy.heights_m - exact.heights_m
    assert abs(noise.mean()) < 3 * 0.002 / np.sqrt(noise.size) and noise.std() == pytest.approx(0.002, rel=0.05)
    again = survey(green, cell_m=0.1, noise_m=0.002, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(again.heights_m, noisy.heights_m)


def test_a_mapped_random_green_is_its_true_slope():
    """Along the putt's line the map's slope is the green's own 5/7 g ∇h (putter.world.greens.Green.gradient_at):
    noise-free and not fitted, within 2 % of the hill's steepest slope there (the 10 cm cells' error on a
    hill at least 0.6 m wide); with 2 mm of noise, the raw map is off by over 30 %, the fit within 10 %."""
    green = random_green_for(11)
    start, hole = np.array(green.start_m), np.array(green.hole_m)
    along = start + np.linspace(0.0, 1.0, 41)[:, None] * (hole - start)
    truth = ROLLING_SLOPE_MPS2 * np.array([green.gradient_at(p) for p in along])
    steepest = np.hypot(*truth.T).max()
    assert steepest > 0.05  # a real hill (rise over run 0.7 %+)

    def error(noise_m, fit_spacing_m):
        mapped = MappedGreen(survey(green, cell_m=0.1, noise_m=noise_m, rng=np.random.default_rng(0)),
                             fit_spacing_m=fit_spacing_m, decel_mps2=0.5)
        return np.abs(mapped.gradient(along - start) - truth).max() / steepest

    assert error(0.0, 0.0) < 0.02
    assert error(0.002, 0.0) > 0.3 and error(0.002, 0.5) < 0.1


def test_the_perceived_preset_is_tuned_with_a_camera():
    """A twin on purpose: the same agent, with a [perception]. A change to tuned.toml goes here too."""
    tuned, perceived = load_preset("tuned"), load_preset("perceived")
    assert perceived.perception is not None and tuned.perception is None
    same = ("name", "description", "perception", "source")
    assert dataclasses.replace(perceived, **{f: getattr(tuned, f) for f in same}) == tuned


@pytest.mark.parametrize("table, problem", [
    ("cell_m = 0.001\nnoise_m = 0.002\nfit_spacing_m = 0.5", "perception.cell_m: must lie in [0.01, 1]"),
    ("cell_m = 0.1\nnoise_m = 0.002", "perception.fit_spacing_m: missing"),
    ("cell_m = 0.1\nnoise_m = -1.0\nfit_spacing_m = 0.5", "perception.noise_m: must lie in [0, 0.05]"),
    ("cell_m = 0.1\nnoise_m = 0.002\nfit_spacing_m = 0.05",
     "perception.fit_spacing_m: must be 0 (no fit) or at least cell_m"),
])
def test_a_bad_perception_table_names_its_field(tmp_path, table, problem):
    text = (PRESETS_DIR / "perceived.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(text[:text.index("[perception]")] + "[perception]\n" + table + "\n")
    with pytest.raises(PresetError, match=re.escape(f"{path}: {problem}")):
        load_preset(path)


def test_perception_without_a_planner_is_refused(tmp_path):
    text = (PRESETS_DIR / "thesis_1x1.toml").read_text()
    path = tmp_path / "camera_only.toml"
    path.write_text(text + "\n[perception]\ncell_m = 0.1\nnoise_m = 0.0\nfit_spacing_m = 0.0\n")
    with pytest.raises(PresetError, match=f"{path}: perception: needs a \\[planner\\]"):
        load_preset(path)


def test_a_preset_recorded_before_perception_existed_is_the_same_preset():
    """Learned files and run directories written before the [perception] table record no such key."""
    tuned = load_preset("tuned").to_dict()
    older = {key: value for key, value in json.loads(json.dumps(tuned)).items() if key != "perception"}
    check_preset("old.npz", older, tuned)
    with pytest.raises(PresetMismatchError, match="perception = \\(none\\), not"):
        check_preset("old.npz", older, load_preset("perceived").to_dict(), ignore=("source", "name", "description"))


def test_the_env_observes_the_map_and_says_so_in_its_spec():
    green = flat_green(start_m=(2.5, 1.0), hole_m=(2.5, 4.0), stimp_ft=10.0)
    preset = load_preset("perceived")
    env = make_env(green, preset, max_putts=1, survey_seed=(4,))
    observation = env.reset().observation
    spec = env.observation_spec()
    for key in ("elevation_map_m", "elevation_map_origin_m"):
        spec[key].validate(observation[key])
    np.testing.assert_array_equal(observation["elevation_map_m"], env.survey.heights_m)
    assert observation["elevation_map_origin_m"].tolist() == [-2.5, -1.0]
    assert "elevation_map_m" not in make_env(green, load_preset("tuned"), max_putts=1).reset().observation
    with pytest.raises(ValueError, match="'perceived' has a \\[perception\\]: its survey needs a survey_seed"):
        make_env(green, preset, max_putts=1)
    assert isinstance(env.step([2.0, 90.0]), dm_env.TimeStep)


def test_a_perceived_agent_plans_its_first_putt_on_the_map_not_the_states():
    green = random_green_for(11)
    env, agent = trainee(green, load_preset("perceived"), 0, max_putts=1)
    with pytest.raises(RuntimeError, match="perceive\\(survey\\) comes before the first putt"):
        agent.act(env.states)
    agent.perceive(env.survey)
    on_map = agent.act(env.states)
    tuned = make_agent(load_preset("tuned"), env.simulator, 0).act(env.states)
    assert on_map["direction"].command != tuned["direction"].command


def test_a_perceived_agent_saved_on_a_green_plans_the_same_after_loading(tmp_path):
    green = random_green_for(10)  # whose first putt misses by about 0.4 m and 7 deg
    preset = load_preset("perceived")
    env, agent = trainee(green, preset, 0, max_putts=2)
    agent.perceive(env.survey)
    env.reset()
    decisions = agent.act(env.states)
    putt = env.putt([decisions["strength"].command, decisions["direction"].command])
    assert not putt.result.holed
    agent.learn(putt.feedback)
    agent.save(tmp_path / "agent.npz")
    loaded = make_agent(preset, PuttSimulator(green), 0)
    loaded.load(tmp_path / "agent.npz")
    np.testing.assert_array_equal(loaded.planner.guess.heights_m, env.survey.heights_m)
    commands = (np.log([1.8, 2.2, 2.6]), np.array([80.0, 90.0, 100.0]))
    for before, after in zip(agent.planner.modelled_misses(*commands), loaded.planner.modelled_misses(*commands)):
        np.testing.assert_array_equal(before, after)


def test_after_a_putt_the_slope_model_stands_on_the_map_where_the_green_is():
    """The first putt is planned with the start at the origin, the next ones in the green's own frame
    (the ball's path): either way the model's base is the green's true slope (a noise-free survey)
    at the green's points, within 2 % of the steepest slope on the line."""
    green = random_green_for(10)
    preset = load_preset("perceived")
    env, agent = trainee(green, dataclasses.replace(
        preset, perception=dataclasses.replace(preset.perception, noise_m=0.0, fit_spacing_m=0.0)), 0, max_putts=2)
    agent.perceive(env.survey)
    env.reset()
    decisions = agent.act(env.states)
    agent.learn(env.putt([decisions["strength"].command, decisions["direction"].command]).feedback)
    start, hole = np.array(green.start_m), np.array(green.hole_m)
    along = start + np.linspace(0.0, 1.0, 41)[:, None] * (hole - start)
    truth = ROLLING_SLOPE_MPS2 * np.array([green.gradient_at(p) for p in along])
    assert agent.planner.frame[0] == pytest.approx(list(start), abs=1e-3)  # the path's frame: the green's
    error = agent.planner.field.base.gradient(along) - truth
    assert np.abs(error).max() < 0.02 * np.hypot(*truth.T).max()


def test_a_recording_shows_the_survey_on_the_green_with_its_noise(tmp_path):
    """Recorded training logs the map at world/<green>/survey: a point per cell, standing on the green's
    surface (plus the lift that keeps it visible) within the survey's 2 mm of noise."""
    from putter.views.recording import Recorder, read_component
    from putter.views.recording.geometry import SURVEY_LIFT_M

    green = random_green_for(10)
    with Recorder.open(rrd=tmp_path / "perceived.rrd") as recorder:
        train_on(green, load_preset("perceived"), 0, episodes=1, max_putts=1, recorder=recorder)
    _, rows = read_component(tmp_path / "perceived.rrd", f"world/{green.name}/survey", "Points3D:positions",
                             index=None)
    positions = np.array(rows[0])
    assert positions.shape == (71 * 51, 3)
    assert positions[:, :2].min(axis=0) == pytest.approx([0.0, 0.0]) and positions[:, :2].max(axis=0) == pytest.approx(
        green.size_m)
    error = positions[:, 2] - SURVEY_LIFT_M - green.height_at(positions[:, :2].astype(float))
    assert np.abs(error.mean()) < 2e-4 and error.std() == pytest.approx(0.002, rel=0.05)
