"""Inputs past the documented limits are refused in one line before their memory is allocated, and
files that cannot be read (encoding, nesting, schema, a full disk) give one line and exit code 2."""

import errno
import io
import json
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageFile

from controllers import persistence, presets, roll_planner
from controllers.conventions import STATE_NAMES
from controllers.toml_file import MAX_TOML_BYTES
from putter.world import greens, scene
from putter.world.greens import GREENS_DIR, GreenError, load_green
from putter.views.recording import Recorder, parse_serve_address
from test_cli import assert_one_line_error, run, write_sidecar

TRAIN_ONE_PUTT = ["train", "--green", "flat", "--seed", "0", "--episodes", "1", "--max-putts", "1"]


def putt(capsys, green: Path):
    return run(capsys, "putt", "--green", green, "--velocity", "3", "--direction", "90")


def bundled_preset_text(name="thesis_2x2_3words") -> str:
    return (presets.PRESETS_DIR / f"{name}.toml").read_text(encoding="utf-8")


# ---- 8: limits checked before allocating ---------------------------------------------

def png_header_only(path: Path, width: int, height: int) -> None:
    """A 16-bit grayscale PNG's signature, IHDR and IEND, with no pixel data: as small as a bomb."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 16, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))


def test_a_png_past_the_pixel_limit_is_refused_from_its_header(capsys, tmp_path, monkeypatch, recwarn):
    png_header_only(tmp_path / "big.png", 12000, 12000)
    monkeypatch.setattr(ImageFile.ImageFile, "load", lambda self: pytest.fail("the pixels were decoded"))
    code, out, err = putt(capsys, write_sidecar(tmp_path, "big.png"))
    assert_one_line_error(code, out, err, "bad.toml", "heightfield", "12000 x 12000", str(greens.MAX_HEIGHTFIELD_PIXELS))
    assert not [w for w in recwarn if issubclass(w.category, Image.DecompressionBombWarning)]


def test_a_png_within_the_limit_still_loads(tmp_path):
    values = np.zeros((30, 20), np.uint16)
    values[10, 5] = 65535
    Image.fromarray(values).save(tmp_path / "ok.png")
    green = load_green(write_sidecar(tmp_path, "ok.png"))
    assert green.heights_m.shape == (30, 20) and green.heights_m.max() == 1.0


def npy_header_only(path: Path, shape, dtype="<f8") -> None:
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": dtype, "fortran_order": False, "shape": shape})
        f.write(b"\0" * 64)


def test_an_npy_whose_header_claims_a_huge_grid_is_refused_before_reading(capsys, tmp_path, monkeypatch):
    npy_header_only(tmp_path / "big.npy", (100_000, 100_000))
    monkeypatch.setattr(np.lib.format, "read_array", lambda *a, **k: pytest.fail("the array was read"))
    code, out, err = putt(capsys, write_sidecar(tmp_path, "big.npy"))
    assert_one_line_error(code, out, err, "bad.toml", "heightfield", "100000 x 100000", "74.5 GiB")


@pytest.mark.parametrize("shape, dtype, problem", [((10, 10), "|O", "dtype object"), ((10, 10), "<c16", "complex"),
                                                   ((4, 4, 4), "<f8", "need a 2-D grid")])
def test_an_npy_of_the_wrong_dtype_or_shape_is_refused_from_its_header(capsys, tmp_path, shape, dtype, problem):
    npy_header_only(tmp_path / "h.npy", shape, dtype)
    code, out, err = putt(capsys, write_sidecar(tmp_path, "h.npy"))
    assert_one_line_error(code, out, err, "bad.toml", "heightfield", problem)


def test_a_green_past_the_side_limit_is_refused(capsys, tmp_path):
    np.save(tmp_path / "h.npy", np.zeros((2, 2)))
    code, out, err = putt(capsys, write_sidecar(tmp_path, "h.npy", size_m="[100.0, 100.0]", hole_m="[50.0, 90.0]"))
    assert_one_line_error(code, out, err, "bad.toml", "size_m", f"at most {greens.MAX_SIDE_M:g} m")


def test_a_green_past_the_scene_cell_limit_is_refused_before_its_grid_is_built(capsys, tmp_path, monkeypatch):
    np.save(tmp_path / "h.npy", np.zeros((2, 2)))
    monkeypatch.setattr(scene, "resample_heights", lambda *a: pytest.fail("the grid was built"))
    code, out, err = putt(capsys, write_sidecar(tmp_path, "h.npy", size_m="[25.0, 25.0]", hole_m="[12.0, 20.0]"))
    assert_one_line_error(code, out, err, "bad.toml", "size_m", "scene cells", str(scene.MAX_SCENE_CELLS), "GiB")


@pytest.mark.parametrize("side_m, fits", [(20.0, True), (20.3, False)])
def test_the_cell_limit_holds_a_20_m_square_green(side_m, fits):
    green = greens.Green(name="big", heights_m=np.zeros((2, 2)), size_m=(side_m, side_m),
                         start_m=(side_m / 2, 0.5), hole_m=(side_m / 2, side_m - 0.5), stimp_ft=10.0)
    x_m, y_m = scene.hole_aligned_axes(green, 0.01)
    if fits:
        scene.check_scene_size(green, 0.01)
        assert len(x_m) * len(y_m) <= scene.MAX_SCENE_CELLS
    else:
        with pytest.raises(GreenError, match="<green 'big'>: size_m: .* scene cells"):
            scene.check_scene_size(green, 0.01)


def learned_file(tmp_path: Path, capsys) -> Path:
    """A learned file saved by `train --save` after one putt."""
    path = tmp_path / "learned.npz"
    code, _, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", "thesis_2x2_3words", "--out", tmp_path / "run",
                       "--save", path)
    assert code == 0, err
    return path


def zip_member(zf: zipfile.ZipFile, name: str, shape, dtype="|u1", data=b"") -> None:
    with zf.open(name, "w") as member:
        np.lib.format.write_array_header_1_0(member, {"descr": dtype, "fortran_order": False, "shape": shape})
        member.write(data)


def test_a_learned_file_with_an_unused_member_loads_without_reading_it(capsys, tmp_path, monkeypatch):
    path = learned_file(tmp_path, capsys)
    with zipfile.ZipFile(path, "a") as zf:
        zip_member(zf, "padding.npy", (3 * 2**30,))  # its header claims 3 GiB
    read = []
    real_read = persistence._read_member
    monkeypatch.setattr(persistence, "_read_member", lambda zf, info, limit: read.append(info.filename)
                        or real_read(zf, info, limit))
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", "thesis_2x2_3words", "--out", tmp_path / "again",
                         "--load", path)
    assert code == 0, err
    assert read and "padding.npy" not in read


def test_a_learned_member_past_the_size_limit_is_refused_from_its_header(tmp_path):
    """Each listed member is checked from its header before it is read."""
    path = tmp_path / "big.npz"
    meta = {"format_version": persistence.FORMAT_VERSION, "kind": "Thing", "values": {}, "arrays": ["huge"]}
    with zipfile.ZipFile(path, "w") as zf:
        zip_member(zf, "__meta__.npy", (len(json.dumps(meta)),), data=json.dumps(meta).encode())
        zip_member(zf, "huge.npy", (3 * 2**30,))
    with pytest.raises(persistence.LearnedFileError, match=r"big.npz: .*huge.npy holds 3221225472 bytes, more than"):
        persistence.load_state(path, kind="Thing")


def test_a_file_of_another_format_version_is_refused_before_its_arrays_are_read(tmp_path, monkeypatch):
    path = tmp_path / "old.npz"
    meta = {"format_version": persistence.FORMAT_VERSION - 1, "kind": "Thing", "values": {}}  # no array list
    with zipfile.ZipFile(path, "w") as zf:
        zip_member(zf, "__meta__.npy", (len(json.dumps(meta)),), data=json.dumps(meta).encode())
        zip_member(zf, "w.npy", (4,))
    read = []
    real_read = persistence._read_member
    monkeypatch.setattr(persistence, "_read_member", lambda zf, info, limit: read.append(info.filename)
                        or real_read(zf, info, limit))
    with pytest.raises(persistence.LearnedFileError) as error:
        persistence.load_state(path, kind="Thing")
    assert str(error.value) == (f"{path}: state format version {persistence.FORMAT_VERSION - 1}; "
                                f"this code reads version {persistence.FORMAT_VERSION}")
    assert read == ["__meta__.npy"]


def test_arrays_listed_but_missing_are_refused(tmp_path):
    path = tmp_path / "s.npz"
    persistence.save_state(path, {"w": np.zeros(3)}, kind="Thing")
    with zipfile.ZipFile(path) as zf, zipfile.ZipFile(tmp_path / "cut.npz", "w") as cut:
        cut.writestr("__meta__.npy", zf.read("__meta__.npy"))
    with pytest.raises(persistence.LearnedFileError, match=r"cut.npz: .*\['w'\] it lists are missing"):
        persistence.load_state(tmp_path / "cut.npz", kind="Thing")
    assert persistence.load_state(path, kind="Thing")["w"].shape == (3,)


def test_runs_past_the_limit_are_refused_by_the_parser(capsys, tmp_path):
    # the missing preset would be the first refusal of code that let the count through
    code, out, err = run(capsys, "experiment", "table5", "--runs", "1000000000000", "--out", tmp_path / "x",
                         "--preset", tmp_path / "missing.toml")
    assert_one_line_error(code, out, err, "--runs", "at most 100000")
    assert not (tmp_path / "x").exists()


def test_workers_past_the_limit_are_refused_by_the_parser(capsys, tmp_path):
    code, out, err = run(capsys, "experiment", "table5", "--runs", "1", "--workers", "100000", "--out",
                         tmp_path / "x", "--preset", tmp_path / "missing.toml")
    assert_one_line_error(code, out, err, "--workers", "at most")


def preset_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "p.toml"
    path.write_text(text, encoding="utf-8")
    return path


def with_context(text: str, part: str, context_words: int) -> str:
    """The preset with every context state on `part`'s ANFIS, split by `context_words` bells."""
    states = list(STATE_NAMES)
    extra = (f"context = {json.dumps(states)}\ncontext_ranges = {[[0.0, 1.0]] * len(states)}\n"
             f"context_words = {context_words}\n")
    header = next(line for line in text.splitlines() if line.startswith(f"[{part}.anfis]"))
    return text.replace(header, f"{header}\n{extra}")


def test_a_preset_past_the_rule_limit_is_refused_before_building(capsys, tmp_path):
    text = with_context(bundled_preset_text(), "direction", presets.MAX_WORDS)
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset_file(tmp_path, text), "--out", tmp_path / "r")
    rules = 3 * presets.MAX_WORDS ** len(STATE_NAMES)
    assert_one_line_error(code, out, err, "p.toml", "direction.anfis.context_words", f"{rules} rules",
                          f"more than {presets.MAX_ANFIS_RULES}", "GiB")
    assert not (tmp_path / "r").exists()


def test_a_preset_within_the_rule_limit_loads(tmp_path):
    text = with_context(bundled_preset_text(), "strength", 2)  # 3 x 2**5 = 96 rules
    preset = presets.load_preset(preset_file(tmp_path, text))
    assert presets.anfis_rules(preset.strength.anfis) == 96 <= presets.MAX_ANFIS_RULES


@pytest.mark.parametrize("line, field", [("coarse_points = [1000, 1000]", "planner.coarse_points"),
                                         ("max_time_s = 1000.0", "planner.max_time_s")])
def test_a_planner_past_its_work_limits_is_refused(tmp_path, line, field):
    text = bundled_preset_text("tuned")
    key = line.split(" =")[0]
    text = "\n".join(line if row.startswith(f"{key} =") else row for row in text.splitlines())
    with pytest.raises(presets.PresetError, match=rf"p.toml: {field}: .*more than"):
        presets.load_preset(preset_file(tmp_path, text))


@pytest.mark.parametrize("launches, problem", [
    ("[[2.0, 0.4, 0.0, 1.8]]", "expected 5 numbers"),
    ("[[2.0, 0.4, 0.0, -1.8, 0.0]]", "speed_mps > 0"),
    ("[" + "[2.0, 0.4, 0.0, 1.8, 0.0], " * (presets.MAX_PUTTER_LAUNCHES + 1) + "]", "at most"),
])
def test_a_bad_putter_calibration_is_refused_with_its_field(capsys, tmp_path, launches, problem):
    text, rows = bundled_preset_text("tuned").splitlines(), []
    skipping = False
    for row in text:
        if row.startswith("putter_launches = ["):
            rows.append(f"putter_launches = {launches}")
            skipping = True
        elif skipping:
            skipping = row != "]"
        else:
            rows.append(row)
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset_file(tmp_path, "\n".join(rows)),
                         "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", "planner.putter_launches", problem)


def test_a_planner_slope_model_past_its_limit_is_refused_before_allocating(capsys, tmp_path):
    text = bundled_preset_text("tuned").replace("spacing_m = 0.4 ", "spacing_m = 0.01 ")
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset_file(tmp_path, text), "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", "planner.spacing_m", "bumps", f"{roll_planner.MAX_SLOPE_BUMPS}")


def test_the_tuned_planner_fits_the_largest_putt_box():
    planner = roll_planner.RollPlanner(presets.load_preset("tuned").planner, swing_limits=(0.1, 10.0),
                                       yaw_limits=(-180.0, 180.0), aim_past_hole_m=0.0)
    margin_m = 2 * planner.config.margin_m
    planner._check_model_size(np.array([greens.MAX_SIDE_M + margin_m, 10.0 + margin_m]))


# ---- 9: one line and exit 2, never a traceback -----------------------------------------

def test_a_non_utf8_preset_is_one_line(capsys, tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(bundled_preset_text().encode("utf-8").replace(b'description = "', b'description = "\xff\xfe'))
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", path, "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", "not UTF-8")


def test_a_non_utf8_sidecar_is_one_line(capsys, tmp_path):
    np.save(tmp_path / "h.npy", np.zeros((2, 2)))
    path = write_sidecar(tmp_path, "h.npy", notes='"\xe9t\xe9"')
    path.write_bytes(path.read_text(encoding="utf-8").encode("latin-1"))
    code, out, err = putt(capsys, path)
    assert_one_line_error(code, out, err, "bad.toml", "not UTF-8")


def test_deeply_nested_toml_is_one_line(capsys, tmp_path):
    nested = "a = " + "[" * 100_000 + "]" * 100_000 + "\n"
    preset = preset_file(tmp_path, nested)
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset, "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", "toml", "nested too deeply")
    green = tmp_path / "bad.toml"
    green.write_text(nested, encoding="utf-8")
    assert_one_line_error(*putt(capsys, green), "bad.toml", "toml", "nested too deeply")


@pytest.mark.parametrize("key", ["a\nb", "a\rb", "a\u2028b", "a\x1eb"])
def test_an_unknown_key_with_a_line_break_is_one_line(capsys, tmp_path, key):
    preset = preset_file(tmp_path, f"{json.dumps(key)} = 1\n")
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset, "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", repr(key)[1:-1], "unknown key")


def test_a_toml_file_past_the_size_limit_is_refused(capsys, tmp_path):
    preset = preset_file(tmp_path, bundled_preset_text() + "#" * MAX_TOML_BYTES + "\n")
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", preset, "--out", tmp_path / "r")
    assert_one_line_error(code, out, err, "p.toml", f"larger than {MAX_TOML_BYTES} bytes")


def rewrite_values(path: Path, **changes) -> None:
    """Change JSON values in a learned file's metadata, keeping its arrays."""
    with zipfile.ZipFile(path) as zf:
        members = {name: zf.read(name) for name in zf.namelist()}
    meta = json.loads(np.lib.format.read_array(io.BytesIO(members["__meta__.npy"])).tobytes())
    meta["values"].update(changes)
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.frombuffer(json.dumps(meta).encode(), np.uint8))
    members["__meta__.npy"] = buffer.getvalue()
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)


@pytest.mark.parametrize("changes, field", [
    ({"correctors": "[]"}, "correctors"),
    ({"correctors": json.dumps({"strength": {"previous": "x", "bracket": None}, "direction": None})},
     "correctors.previous"),
    ({"correctors": json.dumps({"strength": {"previous": None, "bracket": None},
                                     "direction": {"previous": [[0.5], "x", 1.0], "bracket": None}})},
     "correctors.previous[1]"),
    ({"rng_state": "[1, 2]"}, "rng_state"),
    ({"correctors": 7}, "learned.npz"),
    ({"strength.fql.learning_rate": [0.1]}, "strength.fql.learning_rate must be a finite number"),
    ({"direction.fql.rule_base": {"variables": [], "tnorm": "product"}}, "direction.fql.rule_base.variables"),
])
def test_learned_metadata_of_the_wrong_type_is_one_line(capsys, tmp_path, changes, field):
    path = learned_file(tmp_path, capsys)
    rewrite_values(path, **changes)
    code, out, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", "thesis_2x2_3words", "--out", tmp_path / "again",
                         "--load", path)
    assert_one_line_error(code, out, err, "learned.npz", field)


def test_learned_metadata_that_is_not_an_object_is_one_line(tmp_path):
    path = tmp_path / "s.npz"
    np.savez(path, __meta__=np.frombuffer(b"[1, 2]", np.uint8))
    with pytest.raises(persistence.LearnedFileError, match="s.npz: damaged learned file .metadata must be an object"):
        persistence.load_state(path, kind="Thing")


def test_absurd_heights_are_refused_at_validation(capsys, tmp_path):
    heights = np.full((3, 3), 2**62 - 1, dtype=np.int64)
    heights[0, 0] = 0
    np.save(tmp_path / "h.npy", heights)
    code, out, err = putt(capsys, write_sidecar(tmp_path, "h.npy"))
    assert_one_line_error(code, out, err, "bad.toml", "heightfield", "heights reach", f"{greens.MAX_ABS_HEIGHT_M:g} m")


def test_a_heightfield_whose_scale_overflows_is_refused_without_warnings(capsys, tmp_path, recwarn):
    np.save(tmp_path / "h.npy", np.full((2, 2), 1e300))
    code, out, err = putt(capsys, write_sidecar(tmp_path, "h.npy", height_scale_m="1e300"))
    assert_one_line_error(code, out, err, "bad.toml", "heightfield", "non-finite")
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_a_simulation_error_is_one_line(capsys, monkeypatch):
    from putter.world import sim

    def diverge(self, *args, **kwargs):
        raise sim.SimulationError("MuJoCo diverged at t=0.100 s (the ball's state is not finite)")

    monkeypatch.setattr(sim.PuttSimulator, "putt", diverge)
    code, out, err = run(capsys, "putt", "--green", "flat", "--velocity", "3", "--direction", "90")
    assert_one_line_error(code, out, err, "MuJoCo diverged")


def test_an_out_name_too_long_is_one_line(capsys, tmp_path):
    out = tmp_path / ("x" * 300)
    code, _, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", "thesis_2x2_3words", "--out", out)
    assert_one_line_error(code, "", err, "x" * 300)


def test_a_full_disk_is_one_line_and_leaves_no_partial_checkpoint(capsys, tmp_path, monkeypatch):
    def full_disk(file, *args, **kwargs):
        file.write(b"PK\x03\x04 half an archive")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez", full_disk)
    out = tmp_path / "run"
    code, _, err = run(capsys, *TRAIN_ONE_PUTT, "--preset", "thesis_2x2_3words", "--out", out)
    assert_one_line_error(code, "", err, "No space left on device", "checkpoint")
    assert out.is_dir() and not list(out.glob("*.partial*"))


def test_a_write_error_naming_no_file_names_the_results_directory(capsys, tmp_path, monkeypatch):
    from putter.lab.experiments import Experiment

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Experiment, "run_seed", full_disk)
    code, _, err = run(capsys, "experiment", "table5", "--runs", "1", "--episodes", "1", "--out", tmp_path / "x")
    assert_one_line_error(code, "", err, "--out", str(tmp_path / "x"), "No space left on device")


def test_serve_accepts_a_host_name(tmp_path):
    assert parse_serve_address("localhost:9879") == ("127.0.0.1", 9879)
    with socket_port() as port:
        pass
    recorder = Recorder.open(serve=f"localhost:{port}", keep_serving=False)
    with recorder:
        assert recorder.serve_uri is not None


def test_serve_refuses_an_unknown_host_in_one_line(capsys):
    code, out, err = run(capsys, "putt", "--green", "flat", "--velocity", "3", "--direction", "90",
                         "--rerun-serve", "no-such-host.invalid:9879")
    assert_one_line_error(code, out, err, "--rerun-serve", "no-such-host.invalid", "cannot resolve")


def socket_port():
    """A context giving a port that was free a moment ago."""
    import contextlib
    import socket

    @contextlib.contextmanager
    def free():
        with socket.socket() as sock:
            sock.bind(("127.0.0.1", 0))
            yield sock.getsockname()[1]

    return free()


def test_bundled_inputs_stay_within_the_limits():
    for path in GREENS_DIR.glob("*.toml"):
        green = load_green(path)
        scene.check_scene_size(green, scene.SceneSettings().cell_m)
    for path in presets.PRESETS_DIR.glob("*.toml"):
        preset = presets.load_preset(path)
        for name in presets.PARTS:
            anfis = getattr(preset, name).anfis
            assert anfis is None or presets.anfis_rules(anfis) <= presets.MAX_ANFIS_RULES
