"""The peers on the baselines' protocol (putter.lab.peers) and the oracle's search (putter.lab.experiments.oracle)."""

import dataclasses
import json

import numpy as np
import pytest

from controllers.presets import PresetError, load_preset, load_table
from putter.cli.main import main
from putter.lab.peers import PEERS, load_peer_config, peer_module, play_peer
from putter.lab.peers.budget import PuttBudget
from putter.lab.peers.golfer import CarefulGolfer
from putter.world.sim import PuttSimulator
from tests.conftest import flat_green

EASY = {"hole_m": (2.3, 2.5)}  # a 1.5 m putt on a flat green, a little left of straight up
# putts within which each method holes EASY (measured: 2, 2, 2-6 and 9 on seeds 0-2)
EASY_BUDGET = {"golfer": 10, "nelder_mead": 30, "cma_es": 40, "bayes_opt": 40}


def _needs(name):
    if name == "bayes_opt":
        pytest.importorskip("optuna")
        pytest.importorskip("torch")
    else:
        pytest.importorskip("cma")


@pytest.mark.parametrize("name", PEERS)
def test_every_peer_holes_an_easy_flat_green_within_its_budget(name):
    _needs(name)
    putts, holed = play_peer(name, PuttSimulator(flat_green(**EASY)), load_preset("tuned"),
                             max_putts=EASY_BUDGET[name], rng=np.random.default_rng(0))
    assert holed and 1 <= putts <= EASY_BUDGET[name]


@pytest.mark.parametrize("name", ["cma_es", "bayes_opt"])
def test_a_random_peer_repeats_itself_and_draws_only_from_its_generator(name):
    _needs(name)
    green = flat_green(**EASY)
    np.random.seed(12345)
    before = np.random.get_state()[1].copy()
    played = []
    for _ in range(2):
        budget = PuttBudget(PuttSimulator(green), load_preset("tuned"), max_putts=4)
        commands = []
        budget.simulator.putt = (lambda putt: lambda s, y: commands.append((s, y)) or putt(s, y))(
            budget.simulator.putt)
        try:
            peer_module(name).play(budget, load_peer_config(name), np.random.default_rng(7))
        except Exception as stop:  # Finished: holed, or the 4 putts spent
            assert type(stop).__name__ == "Finished"
        played.append(commands)
    assert played[0] == played[1] and len(played[0]) >= 1
    assert np.array_equal(np.random.get_state()[1], before)  # numpy's global generator untouched


def test_every_peer_starts_from_the_prior_command_or_around_it():
    budget = PuttBudget(PuttSimulator(flat_green(**EASY)), load_preset("tuned"), max_putts=1)
    length = np.hypot(2.3 - 2.5, 2.5 - 1.0)
    assert budget.putt_length_m == pytest.approx(length)
    assert budget.prior == pytest.approx((0.2455 * length + 1.2336, np.degrees(np.arctan2(1.5, -0.2))))  # tuned.toml


@pytest.mark.parametrize("name", PEERS)
def test_each_peers_bundled_hyper_parameters_load(name):
    config = load_peer_config(name)
    assert dataclasses.is_dataclass(config) and isinstance(config, peer_module(name).Config)


def test_a_bad_peer_file_names_the_file_and_the_field(tmp_path):
    from putter.lab.peers.cma_es import Config

    path = tmp_path / "cma_es.toml"
    path.write_text("log_swing_scale = 0.2\nyaw_scale_deg = 4.0\nsigma0 = -1.0\npopsize = 0\nincpopsize = 2.0\n")
    with pytest.raises(PresetError, match=r"cma_es.toml: sigma0: must lie in \(0, inf\]"):
        load_table(path, Config)
    path.write_text("log_swing_scale = 0.2\n")
    with pytest.raises(PresetError, match="cma_es.toml: yaw_scale_deg: missing"):
        load_table(path, Config)


def test_the_golfers_secant_step_on_a_linear_response():
    """The bearing miss e = 0.8 (yaw - 93) deg: the first step assumes the nominal slope 1, from yaw 90:
    e = -2.4, yaw 92.4; the second measures the slope (-0.48 + 2.4) / 2.4 = 0.8 and lands on 93. The
    strength miss log(reach / 2 m) with reach = 2 m (swing / 1.2)^2.5: from swing 1.0 the nominal slope
    2 gives swing exp(-2.5 log(1/1.2) / 2) = 1.2^1.25; the secant then lands on 1.2 exactly."""
    config = dataclasses.replace(load_peer_config("golfer"), correction="secant", miss_from="rest",
                                 aim_past_hole_m=0.0)
    golfer = CarefulGolfer(config, (1.0, 90.0), putt_length_m=2.0)
    commands = [golfer.command]
    for _ in range(2):
        swing, yaw = golfer.command
        commands.append(golfer.observe(stop_reason="at_rest", rest_along_m=2.0 * (swing / 1.2) ** 2.5,
                                       rest_bearing_deg=0.8 * (yaw - 93.0), furthest_along_m=0.0,
                                       nearest_bearing_deg=0.0))
    assert commands[1] == pytest.approx((1.2 ** 1.25, 92.4))
    assert commands[2] == pytest.approx((1.2, 93.0))


def test_a_bad_methods_name_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["experiment", "baselines", "--runs", "1", "--methods", "golfer,simplex", "--out",
                 str(tmp_path / "b")]) == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and "'simplex' is not one of integrated, golfer" in error
    assert main(["experiment", "table5", "--runs", "1", "--methods", "golfer", "--out", str(tmp_path / "t")]) == 2
    assert not (tmp_path / "b").exists() and not (tmp_path / "t").exists()


def test_baselines_runs_the_chosen_methods_and_writes_their_hyper_parameters(tmp_path, capsys):
    out = tmp_path / "baselines"
    command = ["experiment", "baselines", "--runs", "1", "--methods", "golfer", "--max-putts", "20", "--out", str(out)]
    assert main(command) == 0
    assert sorted(p.name for p in out.iterdir()) == [".putter.lock", "config.json", "golfer"]
    recorded = json.loads((out / "golfer" / "config.json").read_text())
    assert (recorded["kind"], recorded["method"]) == ("peer golfer", "golfer")
    assert recorded["config"] == dataclasses.asdict(load_peer_config("golfer"))
    table = capsys.readouterr().out.splitlines()
    header = next(line for line in table if line.startswith("method"))
    assert header.split() == ["method", "runs", "holed", "min", "median", "mean", "max", "seconds"]
    rows = (out / "golfer" / "runs.csv").read_text()
    assert main(command) == 0  # resumed: the same row, nothing redone
    assert (out / "golfer" / "runs.csv").read_text() == rows


def test_the_oracle_finds_the_straight_putts_window_on_a_flat_green():
    from putter.lab.experiments.oracle import Grid, search

    simulator = PuttSimulator(flat_green())  # 1 m straight up the green, bearing 90 deg
    budget = PuttBudget(simulator, load_preset("tuned"), max_putts=0)
    found = search(simulator, budget, Grid(swing_points=3, yaw_points=3, edge_tolerance=(0.02, 0.05)))
    assert found["holeable"]
    assert found["swing_window_radps"] > 0.1 and found["yaw_window_deg"] > 0.5
    assert abs(found["yaw_deg"] - 90.0) < found["yaw_window_deg"] / 2  # the straight putt is inside
    assert simulator.putt(found["swing_radps"], found["yaw_deg"]).holed


def test_the_oracles_grid_flag(tmp_path, capsys):
    from putter.lab.experiments.oracle import Grid, parse_grid

    assert parse_grid("5x7") == Grid(swing_points=5, yaw_points=7)
    for bad in ("5", "5x1", "axb"):
        assert main(["experiment", "oracle", "--runs", "1", "--grid", bad, "--out", str(tmp_path)]) == 2
    assert main(["experiment", "table5", "--runs", "1", "--grid", "5x5", "--out", str(tmp_path)]) == 2
    assert main(["experiment", "oracle", "--runs", "1", "--episodes", "2", "--out", str(tmp_path)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 5


def test_a_peer_without_its_library_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    from putter.lab.peers import bayes_opt

    monkeypatch.setattr(bayes_opt, "REQUIRES", ("a_library_that_is_not_installed",))
    out = tmp_path / "b"
    assert main(["experiment", "baselines", "--runs", "1", "--methods", "bayes_opt", "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip() == ("putter: error: --methods: bayes_opt needs "
                                               "a_library_that_is_not_installed: pip install -e '.[peers]'")
    assert not out.exists()
