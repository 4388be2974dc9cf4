"""Results directories are owned by one command, hold one kind of run, and remember their inputs;
learned files remember their preset; every output path is checked before anything is written."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from controllers.presets import PRESETS_DIR
from putter.lab.run_dirs import CONFIG_FILE, LOCK_FILE
from tests.test_run_dirs import cli, one_line_error

FAST_TRAIN = ["train", "--green", "flat", "--preset", "thesis_2x2_3words", "--seed", "0", "--max-putts", "3"]
FAST_EXPERIMENT = ["experiment", "table5", "--preset", "tuned", "--runs", "1", "--episodes", "1", "--max-putts", "10"]
HOLD_LOCK = """import sys, time
from pathlib import Path
from putter.lab.run_dirs import run_directory_lock
with run_directory_lock(Path(sys.argv[1])):
    print("held", flush=True)
    time.sleep(600)
"""


def putter_process(argv, **options):
    return subprocess.Popen([sys.executable, "-m", "putter.cli", *map(str, argv)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, **options)


# ---- 1: one command at a time --------------------------------------------------------------

def test_a_directory_in_use_refuses_a_second_command_and_is_free_once_its_owner_dies(tmp_path, capsys):
    out = tmp_path / "run"
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "held\n"
        one_line_error(capsys, [*FAST_TRAIN, "--episodes", "1", "--out", out], str(out), "in use by another putter "
                       f"command (pid {holder.pid})")
        one_line_error(capsys, [*FAST_EXPERIMENT, "--out", out], "in use")
        assert os.listdir(out) == [LOCK_FILE]  # nothing written
    finally:
        holder.kill()  # no clean exit: the OS releases the lock
        holder.wait()
    assert cli([*FAST_TRAIN, "--episodes", "1", "--out", out]) == 0


@pytest.mark.parametrize("argv", [
    ["experiment", "table5", "--preset", "tuned", "--runs", "6", "--episodes", "1", "--max-putts", "40"],
    ["train", "--green", "single_hill", "--preset", "thesis_fql30", "--seed", "0", "--episodes", "2",
     "--max-putts", "60"],  # FQL alone: seconds of putts, so that both commands meet
], ids=["experiment", "train"])
def test_two_identical_commands_at_once_one_runs_and_the_other_is_refused(tmp_path, argv):
    out = tmp_path / "run"
    processes = [putter_process([*argv, "--out", out]) for _ in range(2)]
    results = sorted((p.wait(timeout=600), p.stderr.read()) for p in processes)
    assert [rc for rc, _ in results] == [0, 2], results
    refusal = results[1][1]
    assert refusal.count("\n") == 1 and "in use by another putter command" in refusal, refusal
    if argv[0] == "experiment":
        seeds = [line.split(",")[0] for line in (out / "runs.csv").read_text().splitlines()[1:]]
        assert sorted(seeds) == ["0", "1", "2", "3", "4", "5"]  # each once
        assert json.loads((out / "summary.json").read_text())["ours"]["runs"] == 6
    else:
        putts = json.loads((out / "summary.json").read_text())["putts_per_episode"]
        assert len(putts) == 2 and len((out / "putts.jsonl").read_text().splitlines()) == sum(putts)


# ---- 2: a directory holds one kind of run, every setting compared ------------------------------

def test_train_and_experiment_refuse_each_others_directories(tmp_path, capsys):
    experiment_dir, train_dir = tmp_path / "experiment", tmp_path / "train"
    assert cli([*FAST_EXPERIMENT, "--out", experiment_dir]) == 0
    assert cli([*FAST_TRAIN, "--episodes", "1", "--out", train_dir]) == 0
    before = {d: {f: (d / f).read_bytes() for f in (CONFIG_FILE, "summary.json")} for d in (experiment_dir, train_dir)}
    capsys.readouterr()
    one_line_error(capsys, [*FAST_TRAIN, "--episodes", "1", "--out", experiment_dir],
                   'kind = "experiment table5", not "train"')
    one_line_error(capsys, [*FAST_EXPERIMENT, "--out", train_dir], 'kind = "train", not "experiment table5"')
    one_line_error(capsys, [*FAST_EXPERIMENT[:1], "generalize", *FAST_EXPERIMENT[2:6], "--max-putts", "10",
                            "--out", experiment_dir], 'kind = "experiment table5", not "experiment generalize"')
    assert {d: {f: (d / f).read_bytes() for f in files} for d, files in before.items()} == before


def test_every_recorded_key_is_compared_and_an_older_format_is_refused(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli([*FAST_TRAIN, "--episodes", "1", "--out", out]) == 0
    capsys.readouterr()
    config = json.loads((out / CONFIG_FILE).read_text())
    (out / CONFIG_FILE).write_text(json.dumps({**config, "noted_later": 1}))  # a key this command does not have
    one_line_error(capsys, [*FAST_TRAIN, "--episodes", "2", "--out", out], "noted_later = 1, not (none)")
    (out / CONFIG_FILE).write_text(json.dumps({k: v for k, v in config.items() if k != "states"}))
    one_line_error(capsys, [*FAST_TRAIN, "--episodes", "2", "--out", out], "states = (none), not [")
    preset = {k: v for k, v in config["preset"].items() if k != "fql"}
    (out / CONFIG_FILE).write_text(json.dumps({**config, "preset": preset}))  # a nested key too
    one_line_error(capsys, [*FAST_TRAIN, "--episodes", "2", "--out", out], "preset.fql = (none), not {")
    older = {k: v for k, v in config.items() if k not in ("format", "kind", "inputs")}  # as the older code wrote
    (out / CONFIG_FILE).write_text(json.dumps(older))
    one_line_error(capsys, [*FAST_TRAIN, "--episodes", "2", "--out", out], "holds a run of format 1",
                   "reads format 2 only")
    preset = {k: v for k, v in config["preset"].items() if k not in ("planner", "perception")}
    (out / CONFIG_FILE).write_text(json.dumps({**config, "preset": preset}))  # written before these optional tables
    assert cli([*FAST_TRAIN, "--episodes", "2", "--out", out]) == 0  # null where they are absent: the same settings
    (out / CONFIG_FILE).write_text(json.dumps(config))
    assert cli([*FAST_TRAIN, "--episodes", "3", "--out", out]) == 0  # its own settings resume


# ---- 3: a directory that is not ours -------------------------------------------------------------

@pytest.mark.parametrize("argv, name", [([*FAST_TRAIN, "--episodes", "1"], "putts.jsonl"),
                                        (FAST_EXPERIMENT, "runs.csv")], ids=["train", "experiment"])
def test_a_directory_with_files_but_no_run_of_ours_is_refused_and_left_alone(tmp_path, capsys, argv, name):
    out = tmp_path / "theirs"
    out.mkdir()
    (out / name).write_text("mine\n")
    one_line_error(capsys, [*argv, "--out", out], str(out), "holds files but no putter run", name)
    assert os.listdir(out) == [name] and (out / name).read_text() == "mine\n"


# ---- 4: inputs changed between a run and its resume -----------------------------------------------

def test_a_resume_whose_green_preset_or_learned_file_changed_is_refused(tmp_path, capsys):
    assert cli(["greens", "make", "--seed", "3", "--format", "npy", "--out", tmp_path / "g.toml"]) == 0
    sidecar = tmp_path / "g.toml"
    sidecar.write_text(re.sub(r"stimp_ft = .*", "stimp_ft = 13.0", sidecar.read_text()))  # where the states saturate
    preset = Path(shutil.copy(PRESETS_DIR / "thesis_2x2_3words.toml", tmp_path / "p.toml"))
    learned = tmp_path / "learned.npz"
    assert cli([*FAST_TRAIN, "--episodes", "1", "--out", tmp_path / "source", "--save", learned]) == 0
    argv = ["train", "--green", tmp_path / "g.toml", "--preset", preset, "--seed", "0", "--max-putts", "3",
            "--load", learned, "--out", tmp_path / "run"]
    assert cli([*argv, "--episodes", "1"]) == 0
    capsys.readouterr()
    originals = {path: path.read_bytes() for path in (tmp_path / "g.toml", tmp_path / "g.npy", preset, learned)}

    def changed(path, write, role):
        write(path)
        one_line_error(capsys, [*argv, "--episodes", "2"], f"the {role} file changed since this run began")
        path.write_bytes(originals[path])

    changed(sidecar, lambda p: p.write_text(p.read_text().replace("stimp_ft = 13.0", "stimp_ft = 16.0")), "green")
    changed(tmp_path / "g.npy", lambda p: np.save(p, np.load(p) + 0.001), "heightfield")
    changed(preset, lambda p: p.write_text(p.read_text() + "# a comment changes the file\n"), "preset")
    changed(learned, lambda p: cli([*FAST_TRAIN[:5], "--seed", "1", *FAST_TRAIN[7:], "--episodes", "1",
                                    "--out", tmp_path / "other", "--save", p]), "load")
    assert cli([*argv, "--episodes", "2"]) == 0  # the same files again: resumed


def test_an_experiment_on_a_fixed_green_records_its_files(tmp_path):
    from controllers.presets import load_preset
    from putter.lab.experiments import EXPERIMENTS

    inputs = EXPERIMENTS["transfer"].inputs(load_preset("thesis_2x2_3words"))
    assert set(inputs) == {"preset", "green", "heightfield"}
    assert set(EXPERIMENTS["baselines"].inputs(load_preset("tuned"))) == {"preset", "preset_fql"}


# ---- 5: a learned file of another preset ----------------------------------------------------------

def test_a_learned_file_of_another_preset_with_the_same_shapes_is_refused_unless_asked(tmp_path, capsys):
    learned = tmp_path / "learned.npz"
    assert cli([*FAST_TRAIN, "--episodes", "1", "--out", tmp_path / "source", "--save", learned]) == 0
    text = (PRESETS_DIR / "thesis_2x2_3words.toml").read_text()
    assert "learning_rate = 0.1 " in text
    twin = tmp_path / "twin.toml"
    twin.write_text(text.replace('name = "thesis_2x2_3words"', 'name = "twin"')
                    .replace("learning_rate = 0.1 ", "learning_rate = 0.3 "))
    argv = [*FAST_TRAIN[:3], "--preset", twin, *FAST_TRAIN[5:], "--episodes", "1", "--load", learned]
    capsys.readouterr()
    one_line_error(capsys, [*argv, "--out", tmp_path / "refused"], f"{learned}: learned with preset "
                   "'thesis_2x2_3words', not 'twin'", "--load-any-preset")
    assert not (tmp_path / "refused" / CONFIG_FILE).exists()
    assert cli([*argv, "--out", tmp_path / "allowed", "--load-any-preset"]) == 0
    renamed = tmp_path / "renamed.toml"  # the same content under another name is another preset too
    renamed.write_text(text.replace('name = "thesis_2x2_3words"', 'name = "renamed"'))
    one_line_error(capsys, [*argv[:3], "--preset", renamed, *argv[5:], "--out", tmp_path / "renamed_run"],
                   'name = "thesis_2x2_3words", not "renamed"')
    copy = Path(shutil.copy(PRESETS_DIR / "thesis_2x2_3words.toml", tmp_path / "copy.toml"))
    assert cli([*argv[:3], "--preset", copy, *argv[5:], "--out", tmp_path / "copy_run"]) == 0  # read elsewhere


# ---- 10: every output path checked before anything is written ------------------------------------

@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc, where no file can be made")
def test_an_unwritable_save_path_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    import putter.lab.training

    monkeypatch.setattr(putter.lab.training, "run_training", lambda *a, **k: pytest.fail("the run started"))
    (tmp_path / "taken.npz").mkdir()
    for save, problem in ((tmp_path / "taken.npz", "is a directory"), ("/proc/putter/x.npz", "cannot write there")):
        one_line_error(capsys, [*FAST_TRAIN, "--episodes", "1", "--out", tmp_path / "run", "--save", save],
                       f"--save: {save}", problem)
        assert not (tmp_path / "run").exists()


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc, where no file can be made")
def test_an_unwritable_recording_is_refused_before_config_json_is_written(tmp_path, capsys):
    out = tmp_path / "run"
    one_line_error(capsys, [*FAST_EXPERIMENT, "--out", out, "--rerun", "/proc/x.rrd"], "--rerun", "/proc/x")
    assert not (out / CONFIG_FILE).exists()


def test_greens_make_onto_a_directory_writes_nothing(tmp_path, capsys):
    (tmp_path / "taken.toml").mkdir()
    one_line_error(capsys, ["greens", "make", "--seed", "1", "--out", tmp_path / "taken.toml"], "is a directory")
    assert os.listdir(tmp_path) == ["taken.toml"]
    (tmp_path / "second.png").mkdir()  # the heightfield's path is checked before the sidecar is written
    one_line_error(capsys, ["greens", "make", "--seed", "1", "--out", tmp_path / "second.toml"], "second.png")
    assert sorted(os.listdir(tmp_path)) == ["second.png", "taken.toml"]
