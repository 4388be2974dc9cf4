"""Benchmark: putts per second on a fixed set of putts, with the cost of each phase of a putt.

    python scripts/bench_putts.py [--green single_hill] [--repeats 3] [--no-recording]
        [--table5-seeds K [--table5-putts N]] [--rerun-keep PATH.rrd] [--long N [--long-rate 40]]

The putts: 16 on the bundled green (swings x aims around the hole), and with --table5-seeds the first
N putts of the first episode of Table 5's K hilliest runs (seeds 0-499), as its agent plays them.

The phase breakdown replays every physics step of those putts as a bare `mujoco.mj_step`: the putts
are played once more in the Python loop (bit for bit the putts of the C kernel), each mj_step call's
state (mjSTATE_INTEGRATION, the plane's placement included) and the model's settings for it are kept,
and then each call is stepped again from its kept state with nothing else around it. So each phase's
bare cost is that of the same steps from the same states, contacts and all: the stroke (1 ms), the
strike (the strike timestep), the skid and the roll on the tangent plane, and the cup zone (the
heightfields at the cup timestep). With the rolling sphere (the default plane physics) the skid and
the roll away from the cup take no mj_step: their row is the time of the sphere's kernel calls in the
putt loop. What the putt loop spends beyond them (the samples, the stop checks, the Python between)
is the "loop" row; "putt loop / bare mj_step" is the putt loop's time over the bare steps' sum, and
"/ (bare mj_step + the sphere)" over that and the sphere's time. Reports medians over repeats; each repeat times the three one after another, and the ratios are the medians of the repeats' own.

Then the cost of recording (putter/views/recording/): the same putts, each logged with
`Recorder.log_putt` to an .rrd file, at full rate and with --rerun-every 10; the time includes
the final flush to disk. The slowdown is (putts + recording) / putts, beside the time spent
inside the recorder's calls alone (less noisy on a busy machine: the file is written by Rerun's
own threads, so on few cores the total can include some of their work); it also reports the
file size per recorded putt beyond the fixed cost of a file with no putts (the static green,
the blueprint, the footer). `--rerun-keep` keeps the full-rate
recording (a real recording of these putts, e.g. for scripts/screenshot_rerun.py).

`--long N` measures a long run's memory and disk: it logs N putts (the 16 simulated putts over
and over) with `log_putt` and a `log_learning` step each (placeholder learning values, 45 truth
values per part), paced at `--long-rate` putts/s of wall time, and prints the process's resident
memory growth and the file size every 1000 putts.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from putter.world.greens import load_green, resolve_green
from putter.world.scene import PHASES
from putter.world.sim import PuttSimulator

# 16 putts of 1 to 5 m: swing speeds x directions around the hole's bearing
SWINGS_RADPS = (0.9, 1.3, 1.7, 2.1)
DIRECTION_OFFSETS_DEG = (-6.0, -2.0, 2.0, 6.0)


def fixed_putts(sim: PuttSimulator) -> list[tuple[float, float]]:
    to_hole = np.subtract(sim.green.hole_m, sim.green.start_m)
    bearing = float(np.degrees(np.arctan2(to_hole[1], to_hole[0])))
    return [(w, bearing + off) for w in SWINGS_RADPS for off in DIRECTION_OFFSETS_DEG]


def time_putts(sim: PuttSimulator, putts) -> tuple[float, list[int]]:
    steps = []
    start = time.perf_counter()
    for swing, direction in putts:
        result = sim.putt(swing, direction)
        steps.append(result.step_counts)
    return time.perf_counter() - start, steps


def time_recorded(sim: PuttSimulator, putts, path: Path, every: int) -> tuple[float, float, int, int, float]:
    """(seconds for the putts + logging + flush, bytes of the same file with no putts, total bytes,
    putts recorded, seconds spent in the recorder's calls alone)."""
    from putter.views.recording import Recorder

    empty = path.with_name(f"empty_{path.name}")  # the fixed cost: green, blueprint, footer, no putts
    with Recorder.open(rrd=empty, every=every, application_id="putter_bench") as recorder:
        recorder.log_green(sim.green, sim.scene)
    static_bytes = empty.stat().st_size
    recorder = Recorder.open(rrd=path, every=every, application_id="putter_bench")
    recorder.log_green(sim.green, sim.scene)
    in_recorder = 0.0
    start = time.perf_counter()
    for index, (swing, direction) in enumerate(putts):
        result = sim.putt(swing, direction)
        before = time.perf_counter()
        recorder.log_putt(index, result)
        in_recorder += time.perf_counter() - before
    before = time.perf_counter()
    recorder.close()
    end = time.perf_counter()
    in_recorder += end - before
    return end - start, static_bytes, path.stat().st_size, recorder.putts_recorded, in_recorder


PHASE_NAMES = {"stroke": "stroke (1 ms)", "strike": "strike", "skid": "skid on the plane",
               "plane": "roll on the plane", "roll": "cup zone (heightfields)"}


class StepRecorder:
    """Keeps every mj_step call of the putts played while it is installed: its phase, the model's
    settings that the putt loop changes between phases (integrator, timestep, impratio, the
    disabled actuators and features, the ball's friction, the contact switches), its state and its step
    count."""

    SPEC = mujoco.mjtState.mjSTATE_INTEGRATION

    def __init__(self, sim: PuttSimulator):
        self.sim, self.calls, self.settings = sim, [], {}
        self._step = mujoco.mj_step

    def _settings(self) -> tuple:
        m = self.sim.model
        return (int(m.opt.integrator), float(m.opt.timestep), float(m.opt.impratio), int(m.opt.disableactuator),
                int(m.opt.disableflags), tuple(m.geom_friction[self.sim.scene.ball_geom].tolist()),
                tuple(m.geom_contype.tolist()), tuple(m.geom_conaffinity.tolist()))

    def step(self, model, data, nstep: int = 1) -> None:
        state = np.empty(mujoco.mj_stateSize(model, self.SPEC))
        mujoco.mj_getState(model, data, state, self.SPEC)
        key = self._settings()
        self.settings.setdefault(key, len(self.settings))
        self.calls.append((self.sim.scene.phase_of(model), self.settings[key], state, nstep))
        self._step(model, data, nstep)

    def play(self, putts) -> None:
        mujoco.mj_step = self.step  # putter.world.sim and .roll call mujoco.mj_step
        try:
            for swing, direction in putts:
                self.sim.putt(swing, direction)
        finally:
            mujoco.mj_step = self._step

    def replay(self) -> dict[str, list[float]]:
        """Each kept call stepped again from its state: {phase: [steps, seconds]}."""
        m, d, ball = self.sim.model, self.sim.data, self.sim.scene.ball_geom
        by_index = {index: key for key, index in self.settings.items()}
        costs = {phase: [0, 0.0] for phase in PHASES}
        current = None
        for phase, settings, state, nstep in self.calls:
            if settings != current:
                integrator, timestep, impratio, disabled, flags, friction, contype, conaffinity = by_index[settings]
                m.opt.integrator, m.opt.timestep, m.opt.impratio, m.opt.disableactuator, m.opt.disableflags = (
                    integrator, timestep, impratio, disabled, flags)
                m.geom_friction[ball], m.geom_contype[:], m.geom_conaffinity[:] = friction, contype, conaffinity
                current = settings
            mujoco.mj_setState(m, d, state, self.SPEC)
            start = time.perf_counter()
            mujoco.mj_step(m, d, nstep)
            costs[phase][1] += time.perf_counter() - start
            costs[phase][0] += nstep
        return costs


def phase_breakdown(label: str, sim: PuttSimulator, putts, repeats: int) -> None:
    """Print the cost of each phase of `putts` on `sim`, a simulator of the default scene settings
    (the module's docstring says how)."""
    python = PuttSimulator(sim.green, result_cache_size=0, compiled_roll=False)  # the same putts, bit for bit
    recorder = StepRecorder(python)
    recorder.play(putts)
    # each repeat times the putt loop, the bare steps and the sphere one after another, so that a change of
    # the machine's speed between repeats moves all three; the ratios are the medians of each repeat's
    loops, replays, spheres = [], [], []
    for _ in range(repeats):
        loops.append(time_putts(sim, putts)[0])
        replays.append(recorder.replay())
        spheres.append(sphere_seconds(sim, putts))
    loop_s, sphere_s = statistics.median(loops), statistics.median(spheres)
    bare_each = [sum(seconds for _, seconds in replay.values()) for replay in replays]
    n = len(putts)
    bare = {phase: (replays[0][phase][0], statistics.median(r[phase][1] for r in replays)) for phase in PHASES}
    bare_s = sum(seconds for _, seconds in bare.values())
    print(f"\n{label}: {n} putts, {loop_s / n * 1e3:.2f} ms a putt in the putt loop (median of {repeats})")
    print("| phase | steps a putt | µs a step (bare mj_step) | ms a putt | share of the putt |")
    print("|---|---|---|---|---|")
    for phase in ("stroke", "strike", "skid", "plane", "roll"):
        steps, seconds = bare[phase]
        if steps:
            print(f"| {PHASE_NAMES[phase]} | {steps / n:.0f} | {seconds / steps * 1e6:.1f} | {seconds / n * 1e3:.2f} "
                  f"| {seconds / loop_s:.1%} |")
    if sphere_s:
        print(f"| the rolling sphere's samples (skid, roll and flight away from the cup, in C) | | | "
              f"{sphere_s / n * 1e3:.2f} | {sphere_s / loop_s:.1%} |")
    loop_only = loop_s - bare_s - sphere_s
    print(f"| the loop beyond mj_step and the sphere (samples, stop checks, holding the ball, Python) | | | {loop_only / n * 1e3:.2f} "
          f"| {loop_only / loop_s:.1%} |")
    over_bare = statistics.median(loop / bare for loop, bare in zip(loops, bare_each))
    over_both = statistics.median(loop / (bare + sphere) for loop, bare, sphere in zip(loops, bare_each, spheres))
    print(f"putt loop / bare mj_step of the same steps: {over_bare:.3f}"
          + (f"; putt loop / (bare mj_step + the sphere): {over_both:.3f}" if sphere_s else "")
          + f" (medians of the {repeats} repeats' own ratios)")


def sphere_seconds(sim: PuttSimulator, putts) -> float:
    """The time `putts` spend in the rolling sphere's kernel calls (0 without the sphere or the kernel)."""
    kernel = sim.roll._kernel
    if kernel is None or sim.roll._sphere is None:
        return 0.0
    spent, run_sphere = [0.0], kernel.run_sphere

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return run_sphere(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - start

    kernel.run_sphere = timed
    try:
        for swing, direction in putts:
            sim.putt(swing, direction)
    finally:
        del kernel.run_sphere
    return spent[0]


def table5_putts(seeds: int, putts: int) -> list[tuple[PuttSimulator, list, str]]:
    """The first `putts` putts of the first episode of Table 5's `seeds` hilliest runs (seeds 0-499),
    the commands its agent gives, each with a simulator of its green that keeps no results."""
    from putter.lab.experiments.runs import first_episode_commands, hilliest_first
    from putter.lab.experiments.thesis import TABLE5

    runs = []
    for seed in hilliest_first(TABLE5, list(range(500)))[:seeds]:
        env, commands = first_episode_commands(TABLE5, seed, max_putts=putts)
        runs.append((PuttSimulator(env.green, result_cache_size=0), commands,
                     f"Table 5 seed {seed} (hill {float(env.states[2]):.3f} m)"))
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--green", default="single_hill")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-recording", action="store_true", help="skip the recording slowdown")
    parser.add_argument("--rerun-keep", metavar="PATH.rrd", default=None, help="keep the full-rate recording here")
    parser.add_argument("--table5-seeds", type=int, default=0, metavar="K",
                        help="also break down the putts of Table 5's K hilliest runs")
    parser.add_argument("--table5-putts", type=int, default=30, metavar="N", help="putts of each of those runs")
    parser.add_argument("--long", type=int, default=0, metavar="N", help="also measure a long run of N putts")
    parser.add_argument("--long-rate", type=float, default=40.0, help="putts per second of wall time in --long")
    args = parser.parse_args()
    sim = PuttSimulator(load_green(resolve_green(args.green)), result_cache_size=0)  # repeats are timed too
    putts = fixed_putts(sim)
    phase_breakdown(f"green {args.green}", sim, putts, args.repeats)
    if args.table5_seeds:
        for run_sim, commands, label in table5_putts(args.table5_seeds, args.table5_putts):
            phase_breakdown(label, run_sim, commands, args.repeats)
    if not args.no_recording:
        bench_recording(sim, putts, args)
    if args.long:
        bench_long_run(sim, putts, args.long, args.long_rate, every=1)
        bench_long_run(sim, putts, args.long, args.long_rate, every=10)


def bench_long_run(sim: PuttSimulator, putts, n_putts: int, rate: float, *, every: int) -> None:
    import psutil

    from putter.views.recording import Recorder

    results = [sim.putt(swing, direction) for swing, direction in putts]
    truth = {part: np.full(45, 1 / 45) for part in ("strength", "direction")}
    parts = dict.fromkeys(("strength", "direction"), 0.0)
    process = psutil.Process()
    with tempfile.TemporaryDirectory(prefix="bench_long_") as tmp:
        path = Path(tmp) / "long.rrd"
        with Recorder.open(rrd=path, every=every, application_id="putter_bench") as recorder:
            recorder.log_green(sim.green, sim.scene)
            base = process.memory_info().rss
            start = time.perf_counter()
            for index in range(n_putts):
                recorder.log_putt(index, results[index % len(results)])
                recorder.log_learning(index, episode=index // 20, putts_in_episode=None, rewards=parts,
                                      decisions=parts, global_q=parts, commands=parts, desired_commands=parts,
                                      truth_values=truth)
                if index % 20 == 19:
                    recorder.log_episode_end(index, episode=index // 20, putts=20)
                pause = (index + 1) / rate - (time.perf_counter() - start)
                if pause > 0:
                    time.sleep(pause)
                if (index + 1) % 1000 == 0:
                    print(f"long run, every {every}: {index + 1:6d} putts  resident memory "
                          f"+{(process.memory_info().rss - base) / 1e6:6.1f} MB  file {path.stat().st_size / 1e6:7.1f} MB")
        print(f"long run, every {every}: closed, file {path.stat().st_size / 1e6:.1f} MB "
              f"({path.stat().st_size / n_putts / 1e3:.1f} kB per putt played)")


def bench_recording(sim: PuttSimulator, putts, args) -> None:
    # alternate plain and recorded runs so that drift in the machine's speed hits both alike
    modes = (1, 10)
    plain, recorded, in_recorder = [], {every: [] for every in modes}, {every: [] for every in modes}
    sizes = {}
    with tempfile.TemporaryDirectory(prefix="bench_putts_") as tmp:
        for repeat in range(args.repeats):
            plain.append(time_putts(sim, putts)[0])
            for every in modes:
                path = Path(tmp) / f"every{every}_{repeat}.rrd"
                seconds, static_b, total_b, n_recorded, logging_s = time_recorded(sim, putts, path, every)
                recorded[every].append(seconds)
                in_recorder[every].append(logging_s)
                sizes[every] = (static_b, total_b, n_recorded)
                if every == 1 and args.rerun_keep and repeat == args.repeats - 1:
                    shutil.copyfile(path, args.rerun_keep)
    plain_s = statistics.median(plain)
    print(f"recording (median of {args.repeats}; time includes the flush to disk):")
    print(f"  off         : {plain_s / len(putts) * 1e3:6.2f} ms/putt")
    for every in modes:
        seconds = statistics.median(recorded[every])
        static_b, total_b, n_recorded = sizes[every]
        per_putt = (total_b - static_b) / max(n_recorded, 1)
        logging_ms = statistics.median(in_recorder[every]) / len(putts) * 1e3
        print(f"  every {every:<6d}: {seconds / len(putts) * 1e3:6.2f} ms/putt  slowdown {seconds / plain_s:5.3f}x  "
              f"(in the recorder {logging_ms:5.2f} ms/putt = {1 + logging_ms * len(putts) / 1e3 / plain_s:5.3f}x)  "
              f"{n_recorded:3d} of {len(putts)} putts recorded, {per_putt / 1e3:6.1f} kB per recorded putt, "
              f"file {total_b / 1e6:.2f} MB (with no putts {static_b / 1e6:.2f} MB)")
    if args.rerun_keep:
        print(f"  kept the full-rate recording: {args.rerun_keep}")


if __name__ == "__main__":
    main()
