"""Training with the thesis's protocol, learned files, and resumable experiments."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from controllers.presets import load_preset
from putter.cli.main import main
from putter.lab.experiments import EXPERIMENTS
from putter.lab.experiments.runs import RUN_COLUMNS, random_green_for, read_runs, run_experiment
from putter.world.greens import load_green, resolve_green
from putter.lab.training import make_agent, make_env, run_training, train_to_directory
from tests.conftest import flat_green

THESIS_PUTT_BUDGET = 1000


def test_agent_holes_out_on_single_hill_within_the_thesis_budget(tmp_path):
    green = load_green(resolve_green("single_hill"))
    result = train_to_directory(green, load_preset("thesis_2x2_3words"), seed=0, episodes=2,
                                max_putts=THESIS_PUTT_BUDGET, out=tmp_path)
    assert result.holed_per_episode[0]
    assert result.first_episode_putts < THESIS_PUTT_BUDGET
    records = [json.loads(line) for line in (tmp_path / "putts.jsonl").read_text().splitlines()]
    assert len(records) == result.total_putts
    assert records[result.first_episode_putts - 1]["outcome"]["stop_reason"] == "holed"
    assert json.loads((tmp_path / "summary.json").read_text())["putts_per_episode"] == result.putts_per_episode
    config = json.loads((tmp_path / "config.json").read_text())
    assert config["preset"]["name"] == "thesis_2x2_3words" and config["seed"] == 0


@pytest.mark.parametrize("name, green, max_putts", [
    ("thesis_2x2_3words", flat_green(start_m=(2.5, 1.0), hole_m=(2.0, 3.5)), 60),
    # tuned's planner mid-search: its slope model and launch map carry over (3 putts do not hole here: 7 do)
    ("tuned", random_green_for(196), 3),
])
def test_save_load_continue_gives_the_same_decisions_as_uninterrupted_training(tmp_path, name, green, max_putts):
    preset = load_preset(name)
    train_to_directory(green, preset, seed=5, episodes=2, max_putts=max_putts, out=tmp_path / "straight")
    train_to_directory(green, preset, seed=5, episodes=1, max_putts=max_putts, out=tmp_path / "first",
                       save=tmp_path / "learned.npz")
    train_to_directory(green, preset, seed=123, episodes=1, max_putts=max_putts, out=tmp_path / "second",
                       load=tmp_path / "learned.npz")

    def decisions(run, episode):
        lines = (tmp_path / run / "putts.jsonl").read_text().splitlines()
        return [(r["decisions"], r["outcome"]) for r in map(json.loads, lines) if r["episode"] == episode]

    straight = decisions("straight", 2)
    assert straight and decisions("second", 1) == straight


def test_experiment_appends_each_run_and_resumes_without_redoing(tmp_path, monkeypatch):
    experiment = EXPERIMENTS["table5"]
    options = {"preset_name": "tuned", "episodes": 1, "max_putts": 40}
    rows = run_experiment(experiment, runs=2, workers=1, out=tmp_path, **options)
    assert [int(r["seed"]) for r in rows] == [0, 1]

    from putter.lab.experiments import Experiment

    done = []
    real_run_seed = Experiment.run_seed
    monkeypatch.setattr(Experiment, "run_seed", lambda exp, seed, **kw: done.append(seed) or real_run_seed(exp, seed, **kw))
    rows = run_experiment(experiment, runs=3, workers=1, out=tmp_path, **options)
    assert done == [2]
    assert [int(r["seed"]) for r in rows] == [0, 1, 2]
    with open(tmp_path / "runs.csv", newline="") as f:
        assert tuple(csv.DictReader(f).fieldnames) == RUN_COLUMNS


def test_runs_start_hilliest_first_on_random_greens_and_in_seed_order_on_a_fixed_one():
    from putter.lab.experiments.runs import hilliest_first

    order = hilliest_first(EXPERIMENTS["table5"], list(range(20)))
    heights = [float(random_green_for(seed).notes.split("height ")[1].split(" m")[0]) for seed in order]
    assert sorted(order) == list(range(20)) and heights == sorted(heights, reverse=True)
    assert hilliest_first(EXPERIMENTS["transfer"], [3, 1, 2]) == [3, 1, 2]


def test_killed_experiment_resumes_and_loses_no_run(tmp_path):
    out = tmp_path / "exp"
    command = [sys.executable, "-m", "putter.cli", "experiment", "table5", "--preset", "tuned", "--runs", "4",
               "--workers", "1", "--episodes", "1", "--max-putts", "40", "--out", str(out)]
    # A shell's background job starts with SIGINT ignored, and Python then keeps ignoring it: restore
    # the default in the child so that Ctrl-C reaches the experiment wherever the tests are run.
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    csv_path = out / "runs.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not csv_path.exists() or len(csv_path.read_text().splitlines()) < 3):
        time.sleep(0.1)
    process.send_signal(signal.SIGINT)
    process.wait(timeout=60)
    finished = len(csv_path.read_text().splitlines()) - 1
    assert 2 <= finished < 4, "the kill should land mid-experiment"
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, env={**os.environ})
    with open(csv_path, newline="") as f:
        seeds = [int(row["seed"]) for row in csv.DictReader(f)]
    assert sorted(seeds) == [0, 1, 2, 3]


@pytest.mark.parametrize("argv, field", [
    (["train", "--green", "flat", "--preset", "missing_preset", "--seed", "0"], "missing_preset: preset"),
    (["train", "--green", "flat", "--preset", "tuned", "--seed", "0", "--load", "nope.npz"], "--load: nope.npz"),
    (["train", "--green", "flat", "--preset", "tuned", "--seed", "0", "--save", "x.pkl"], "--save: x.pkl"),
    (["experiment", "table99", "--runs", "1", "--out", "runs/x"], "experiment: 'table99'"),
])
def test_bad_training_input_is_one_line_and_exit_2(argv, field, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert field in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_line_cut_short_by_a_kill_is_redone(tmp_path):
    experiment = EXPERIMENTS["table5"]
    options = {"preset_name": "tuned", "episodes": 1, "max_putts": 40}
    run_experiment(experiment, runs=1, workers=1, out=tmp_path, **options)
    with open(tmp_path / "runs.csv", "a") as f:
        f.write("1,3,3,1")  # the start of seed 1's row, then the process died
    rows = run_experiment(experiment, runs=2, workers=1, out=tmp_path, **options)
    assert [int(r["seed"]) for r in rows] == [0, 1]


def test_experiment_records_one_rrd_per_run(tmp_path):
    out = tmp_path / "exp"
    assert main(["experiment", "table5", "--preset", "tuned", "--runs", "2", "--episodes", "1", "--max-putts", "30",
                 "--out", str(out), "--rerun", str(out / "putts.rrd"), "--rerun-every", "5"]) == 0
    assert sorted(p.name for p in out.glob("*.rrd")) == ["putts.seed0.rrd", "putts.seed1.rrd"]
    from rerun.chunk import RrdReader

    from putter.views.recording import read_component

    for row in read_runs(out / "runs.csv"):  # each file holds its own run: its green, and its episode's putts
        path = out / f"putts.seed{row['seed']}.rrd"
        assert f"/world/random_{row['seed']}_0/green" in {chunk.entity_path for chunk in RrdReader(str(path)).stream()}
        _, episode_putts = read_component(path, "learning/episode/putts", "Scalars:scalars")
        assert [v[0] for v in episode_putts if v is not None] == [int(row["first_episode_putts"])]
        putts, _ = read_component(path, f"world/random_{row['seed']}_0/putts/final", "Points3D:class_ids")
        recorded = [p for p in putts if p is not None]
        assert recorded and all(p % 5 == 0 or p == int(row["first_episode_putts"]) - 1 for p in recorded)


def test_nelder_mead_baseline_holes_a_straight_putt_on_slow_grass():
    """The prior (the flat practice green's rule, stimp 10) leaves a 3.5 m putt on stimp 7 short; Nelder-Mead
    from it holes within the budget, and a budget of one putt is that prior's miss."""
    from putter.lab.peers import play_peer
    from putter.world.sim import PuttSimulator

    def play(max_putts):
        return play_peer("nelder_mead", PuttSimulator(flat_green(hole_m=(2.3, 4.5), stimp_ft=7.0)), load_preset("tuned"),
                         max_putts=max_putts, rng=np.random.default_rng(0))

    putts, holed = play(60)
    assert holed and putts <= 60
    assert play(1) == (1, False)


def test_generalize_measures_held_out_greens_by_putt_length(tmp_path):
    from putter.lab.experiments.generalize import BINS_M, run_generalize

    table = run_generalize(preset_name="tuned", heldout=2, workers=1, out=tmp_path, train_greens=1, max_putts=15)
    assert [row["bin_m"] for row in table] == [f"{low:g}-{high:g}" for low, high in BINS_M]
    assert [row["greens"] for row in table] == [1, 1, 0, 0]  # held-out green j is drawn in bin j % 4
    assert (tmp_path / "trained.npz").exists()
    assert len((tmp_path / "heldout.csv").read_text().splitlines()) == 3
    again = run_generalize(preset_name="tuned", heldout=2, workers=1, out=tmp_path, train_greens=1, max_putts=15)
    assert again == table  # resumed: nothing redone, same numbers


def test_tour_make_rates_are_broadies_and_each_bin_gets_its_own_putt_lengths():
    from putter.lab.experiments.generalize import PGA_MAKE_RATE, format_bins, summarise_bins, tour_make_rate
    from putter.world.rules import FOOT_M

    assert PGA_MAKE_RATE == pytest.approx((0.96, 0.40, 0.15, 0.07))  # the anchors: 3, 10, 20, 30 ft
    assert tour_make_rate(4.5 * FOOT_M) == pytest.approx(0.825)  # halfway from 88 % at 4 ft to 77 % at 5 ft
    assert tour_make_rate(7.5 * FOOT_M) == pytest.approx(0.585)  # halfway from 77 % at 5 ft to 40 % at 10 ft
    assert tour_make_rate(100 * FOOT_M) == pytest.approx(0.02)
    rows = [{"seed": "0", "putt_length_m": str(3 * FOOT_M), "first_putt_holed": "1", "putts_to_hole": "1",
             "holed": "1"},
            {"seed": "4", "putt_length_m": str(4 * FOOT_M), "first_putt_holed": "0", "putts_to_hole": "3",
             "holed": "1"}]
    short, second, *_ = summarise_bins(rows)
    assert short["greens"] == 2 and short["first_putt_rate"] == 0.5 and short["mean_putts_to_hole"] == 2.0
    assert short["pga_make_rate"] == 0.96
    assert short["pga_rate_at_these_lengths"] == pytest.approx((0.96 + 0.88) / 2)
    assert second["greens"] == 0 and second["pga_rate_at_these_lengths"] is None
    assert format_bins(summarise_bins(rows)).splitlines()[1].split() == ["0-1.5", "m", "2", "50.0", "%", "96", "%",
                                                                        "92.0", "%", "2.00"]


@pytest.mark.parametrize("seed", [21, 145, 198])
def test_tuned_planner_holes_crested_hills_that_the_per_part_correction_circles(seed):
    """Three greens with a crested 0.2-0.27 m hill, where the bracketed per-part correction alone
    (tuned without its planner) takes 42, 32 and more than 200 putts: a swing that stops short of the
    crest and one a few percent faster that runs past. Tuned's planner holes them in 4, 5 and 4 (this
    machine; on seed 198's ridge the pass moves by decimetres for a tiny change of swing, and the
    planner holds the swing of a close pass while it re-aims). The count is one chaotic draw, so
    the test asks only for the hole within 30 putts."""
    green = random_green_for(seed)
    env = make_env(green, load_preset("tuned"), max_putts=30)
    agent = make_agent(load_preset("tuned"), env.simulator, seed)
    result = run_training(env, agent, episodes=1)
    assert result.holed_per_episode[0]


def test_tuned_plans_its_first_putt_on_a_new_green_with_the_launches_of_the_last():
    """The launch map learned on one flat green carries over: on another (longer, another bearing
    and grass speed) the first putt of tuned without its putter calibration is planned on the guess
    made from the observed states (here: flat, stimp 8 from s2) and holes."""
    import dataclasses

    preset = load_preset("tuned")
    preset = dataclasses.replace(preset, planner=dataclasses.replace(preset.planner, putter_launches=()))
    first = flat_green(start_m=(2.5, 1.0), hole_m=(2.5, 4.0), stimp_ft=7.0)  # the prior's putt falls short
    second = flat_green(start_m=(1.5, 1.0), hole_m=(3.0, 4.0), stimp_ft=8.0, name="test_flat_2")
    env = make_env(first, preset, max_putts=15)
    agent = make_agent(preset, env.simulator, 0)
    first_result = run_training(env, agent, episodes=1)
    assert first_result.holed_per_episode[0] and first_result.first_episode_putts > 1
    result = run_training(make_env(second, preset, max_putts=15), agent, episodes=1)
    assert result.first_episode_putts == 1


class ScriptedAgent:
    """Putts short, short, then holes (conftest's flat green), and keeps every feedback it learns from."""

    SCRIPT = ((0.5, 90.0), (0.5, 90.0), (1.1, 90.0))  # conftest's SHORT, SHORT, HOLED

    def __init__(self):
        self.feedbacks, self.states_seen, self.episodes_ended = [], [], 0

    def act(self, states):
        self.states_seen.append(np.array(states))
        swing, yaw = self.SCRIPT[len(self.feedbacks) % len(self.SCRIPT)]
        return {"strength": _Command(swing), "direction": _Command(yaw)}

    def learn(self, feedback):
        self.feedbacks.append(feedback)
        return {}

    def end_episode(self):
        self.episodes_ended += 1


class _Command:
    def __init__(self, command):
        self.command = command


@pytest.mark.parametrize("max_putts, putts, holed", [(5, [3, 3], [True, True]), (2, [2, 1], [False, True])])
def test_training_feeds_the_agent_one_feedback_per_putt(max_putts, putts, holed):
    """One learn(feedback) a putt: a holed putt's feedback is terminal and ends the episode; an
    episode of max_putts misses ends without one; the next act sees the feedback's states."""
    green = flat_green()
    env = make_env(green, load_preset("thesis_1x1"), max_putts=max_putts)
    agent = ScriptedAgent()
    result = run_training(env, agent, episodes=2)
    assert (result.putts_per_episode, result.holed_per_episode) == (putts, holed)
    assert len(agent.feedbacks) == len(agent.states_seen) == sum(putts) and agent.episodes_ended == 2
    assert [f.holed for f in agent.feedbacks] == [i % 3 == 2 for i in range(len(agent.feedbacks))]
    for feedback in agent.feedbacks:
        if feedback.holed:
            assert feedback.rewards == {"strength": 1.0, "direction": 1.0}
        else:  # short: the strength part pays, and the ball rested before the hole
            assert feedback.rewards["strength"] < 0 and feedback.rest_along_m < feedback.putt_length_m
    for seen, feedback in zip(agent.states_seen[1:], agent.feedbacks):
        np.testing.assert_array_equal(seen, feedback.states)


def test_tuned_fits_each_green_around_the_hill_its_states_give():
    """The first path on a green starts a slope model whose base is the hill guessed from that
    green's s3 and s5 (in metres), and this green's launch then replaces the putter's calibration."""
    from controllers.putting_agent import hill_guess
    from controllers.roll_planner import HillGuess

    preset = load_preset("tuned")
    env = make_env(random_green_for(196), preset, max_putts=1)
    agent = make_agent(preset, env.simulator, 0)
    states = env.reset().observation["states"]
    assert hill_guess(states) == HillGuess(rise_m=float(states[2]), right_m=float(states[4]))
    assert states[2] > 0.05 and agent.planner.launches_here == 0
    run_training(env, agent, episodes=1)
    assert agent.planner.guess == hill_guess(states) and agent.planner.field.base is not None
    assert agent.planner.launches_here == 1 and len(agent.planner.launches.launches) == 5
