"""Benchmark: an experiment's runs as lockstep putts (putter.lab.lockstep) beside the same runs one by one.

    python scripts/bench_lockstep.py [--experiment table5] [--seeds 0-7] [--threads 1 2] [--repeats 3]
        [--width N] [--probes] [--no-runs] [--schedule RUNS.csv]

Times the same seeds three ways: the sequential loop (`run_one` per seed, in this process), lockstep
with the serial backend, and lockstep with a thread pool of T threads; prints putts/s (every putt a
run plays, cache hits included, as the rows count them), the median of `--repeats`, and the lockstep
time split into playing batches, learning between them, and building the runs (scenes and agents).

`--probes` adds what the design note (docs/BATCHED.md) builds on, each the median of `--repeats`:

* phases: each phase's steps per putt and CPU microseconds per step (this thread's CPU time, which a
  busy machine disturbs less than the wall clock) in the putts of the seeds' first episodes (the stroke,
  the strike and the cup zone timed around their `mj_step` calls; the skid and the roll away from the
  cup around the C kernel's calls of the rolling sphere, its checks included);
* GIL: T threads each stepping its own green's model with bare `mj_step(model, data, n)`, and T threads
  each rolling a ball as the sphere in the C kernel (`PuttSimulator.release`), beside the same work in
  one thread;
* rollout: the stroke (open loop up to the strike zone) of a batch of greens with
  `mujoco.rollout.rollout` (one model per green, T threads) beside stepping each in Python;
* batch: the greens' balls rolling on MuJoCo's tangent planes (`plane_physics="mujoco"`), stepped by
  `mujoco.batch.Batch` (one model per green, T threads) beside `mj_step` per green, and the cost of
  placing a plane in Python.

`--schedule RUNS.csv` reads a finished experiment's rows (their `total_putts`) and prints what
lockstep does with them, counted in putts, not timed: the batches (the longest run's putts: each
batch holds one putt per run still going), how full they are, and the putt times on the critical
path with T threads (a batch of n putts takes ceil(n / T)), beside worker processes that each play
whole runs (at least the longest run, and the putts over the workers).
"""

from __future__ import annotations

import argparse
import bisect
import contextlib
import csv
import os
import shlex
import statistics
import sys
import threading
import time
from collections import defaultdict

import mujoco
import numpy as np
import mujoco.batch
from mujoco import rollout

from putter.lab.experiments import EXPERIMENTS
from putter.lab.experiments.runs import first_episode_commands, random_green_for, run_one
from putter.lab.lockstep import SerialBackend, ThreadBackend, run_lockstep
from putter.world import plane_roll
from putter.world.scene import SceneSettings
from putter.world.sim import PuttSimulator


def seed_range(text: str) -> list[int]:
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def time_sequential(experiment, seeds) -> tuple[float, float, int]:
    start, cpu = time.perf_counter(), time.process_time()
    putts = sum(run_one(experiment, seed)["total_putts"] for seed in seeds)
    return time.perf_counter() - start, time.process_time() - cpu, putts


def time_lockstep(experiment, seeds, backend, width) -> tuple[float, float, int, float, float, float, int]:
    start, cpu = time.perf_counter(), time.process_time()
    report = run_lockstep(experiment, seeds, backend, width=width)
    return (time.perf_counter() - start, time.process_time() - cpu, report.putts, report.physics_s,
            report.learning_s, report.building_s, len(report.batch_putts))


def bench_runs(args, experiment) -> None:
    ways = {"sequential": lambda: time_sequential(experiment, args.seeds)}
    for threads in args.threads:
        def lockstep(threads=threads):
            backend = SerialBackend() if threads == 1 else ThreadBackend(threads)
            try:
                return time_lockstep(experiment, args.seeds, backend, args.width)
            finally:
                backend.close()
        ways[f"lockstep, {threads} thread{'s' * (threads > 1)}"] = lockstep
    timings = defaultdict(list)
    for _ in range(args.repeats):
        for name, way in ways.items():
            timings[name].append(way())
    print(f"{experiment.name}, seeds {args.seeds[0]}-{args.seeds[-1]}, width {args.width or len(args.seeds)}, "
          f"median of {args.repeats}:")
    for name, runs in timings.items():
        seconds, cpu = statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)
        putts = runs[0][2]
        line = f"  {name:22s} {seconds:7.2f} s ({cpu:6.2f} s CPU)  {putts} putts  {putts / seconds:7.1f} putts/s"
        if len(runs[0]) > 3:
            physics, learning, building = (statistics.median(r[k] for r in runs) for k in (3, 4, 5))
            line += (f"  (batches {physics:.2f} s, learning {learning:.2f} s, building runs {building:.2f} s; "
                     f"{runs[0][6]} batches)")
        print(line)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} CPUs")


# -- probes -----------------------------------------------------------------------------------------

class PhaseClock:
    """Seconds and steps per phase of the putts that `simulators` play while installed: `mujoco.mj_step`
    as the stroke, strike and cup zone call it, and the C kernel's skid and roll on the plane: with
    MuJoCo's plane (its calls of mj_step, the plane's placement and the checks), or the rolling sphere's
    ("sphere", its samples away from the cup; no mj_step, so its steps are not counted)."""

    def __init__(self, simulators):
        self.seconds, self.steps = defaultdict(float), defaultdict(int)
        self._scenes = {s.model._address: s.scene for s in simulators}  # the model's address -> its scene

    def phase(self, model) -> str:
        return self._scenes[model._address].phase_of(model)

    @contextlib.contextmanager
    def installed(self):
        step, run, sphere = mujoco.mj_step, plane_roll.CompiledPlaneRoll.run, plane_roll.CompiledPlaneRoll.run_sphere
        clock = self

        def timed_step(model, data, nstep=1):
            phase, start = clock.phase(model), time.thread_time()
            step(model, data, nstep)
            clock.seconds[phase] += time.thread_time() - start
            clock.steps[phase] += nstep

        def timed_run(kernel, samples, *, phase, **options):  # the kernel rolls ("plane") or skids ("skid")
            before, start = samples.steps[phase], time.thread_time()
            outcome = run(kernel, samples, phase=phase, **options)
            clock.seconds[phase] += time.thread_time() - start
            clock.steps[phase] += samples.steps[phase] - before
            return outcome

        def timed_sphere(kernel, *args, **options):
            start = time.thread_time()
            outcome = sphere(kernel, *args, **options)
            clock.seconds["sphere"] += time.thread_time() - start
            return outcome

        mujoco.mj_step, plane_roll.CompiledPlaneRoll.run = timed_step, timed_run
        plane_roll.CompiledPlaneRoll.run_sphere = timed_sphere
        try:
            yield self
        finally:
            mujoco.mj_step, plane_roll.CompiledPlaneRoll.run = step, run
            plane_roll.CompiledPlaneRoll.run_sphere = sphere


def probe_phases(args, experiment) -> None:
    played = [(env.simulator, commands) for env, commands in
              (first_episode_commands(experiment, seed) for seed in args.seeds)]
    clocks = []
    for _ in range(args.repeats):
        fresh = [(PuttSimulator(simulator.green, result_cache_size=0), commands) for simulator, commands in played]
        clock = PhaseClock([simulator for simulator, _ in fresh])
        counted = defaultdict(int)  # the results' own step_counts
        with clock.installed():
            for simulator, commands in fresh:
                for command in commands:
                    for phase, steps in simulator.putt(*command).step_counts.items():
                        counted[phase] += steps
        clocks.append(clock)
    putts = sum(len(c) for _, c in played)
    agree = all(clocks[0].steps[phase] == counted[phase] for phase in counted)
    sphere_ms = statistics.median(c.seconds["sphere"] for c in clocks) / putts * 1e3
    print(f"phases of the {putts} putts of seeds {args.seeds[0]}-{args.seeds[-1]}'s first episodes "
          f"(median of {args.repeats}; the steps timed are the results' step_counts: {agree}):")
    print(f"  {'phase':8s}{'steps/putt':>11s}{'us/step':>9s}{'ms/putt':>9s}")
    for phase in ("stroke", "strike", "skid", "plane", "roll"):
        steps = clocks[0].steps[phase]
        seconds = statistics.median(c.seconds[phase] for c in clocks)
        print(f"  {phase:8s}{steps / putts:11.1f}{seconds / max(steps, 1) * 1e6:9.2f}{seconds / putts * 1e3:9.3f}")
    print(f"  {'sphere':8s}{'-':>11s}{'-':>9s}{sphere_ms:9.3f}  (the rolling sphere's samples, in the C kernel)")


def in_threads(work, threads: int) -> float:
    """Wall seconds of `work(i)` for i in range(threads), each in its own thread."""
    pool = [threading.Thread(target=work, args=(i,)) for i in range(threads)]
    start = time.perf_counter()
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    return time.perf_counter() - start


def longest_pause_ms(call) -> tuple[float, float]:
    """(how long `call()` takes, the longest a spinning Python thread went without running meanwhile),
    in ms: the whole call where the call holds the GIL, the switch interval where it lets go."""
    stamps, spinning = [], threading.Event()
    spinning.set()

    def spin():
        while spinning.is_set():
            stamps.append(time.perf_counter())

    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.0005)
    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        time.sleep(0.01)
        start = time.perf_counter()
        call()
        end = time.perf_counter()
    finally:
        spinning.clear()
        spinner.join()
        sys.setswitchinterval(interval)
    inside = [t for t in stamps if start <= t <= end]
    return (end - start) * 1e3, float(np.diff([start, *inside, end]).max()) * 1e3


def probe_gil(args) -> None:
    threads = max(args.threads)
    sims = [PuttSimulator(random_green_for(args.seeds[i % len(args.seeds)]), result_cache_size=0)
            for i in range(threads)]  # one simulator a thread

    def bare(i, n=3000):
        s = sims[i]
        s.reset(1.0, 90.0)
        mujoco.mj_step(s.model, s.data, n)

    def kernel(i, n=40):
        s = sims[i]  # a ball rolling away from the hole at 1.5 m/s: the sphere in the kernel until it stops
        away = np.subtract(s.green.start_m, s.green.hole_m)
        for _ in range(n):
            s.release(s.green.start_m, 1.5 * away / np.hypot(*away))

    checks = (("sum(range(3e6)), which holds the GIL", lambda: sum(range(3_000_000))),
              ("bare mj_step(model, data, 3000)", lambda: bare(0)), ("C kernel roll of the sphere", lambda: kernel(0)))
    for name, call in checks:
        pauses = [longest_pause_ms(call) for _ in range(args.repeats)]
        print(f"GIL, {name}: the call {statistics.median(c for c, _ in pauses):.1f} ms, a Python thread's "
              f"longest pause in it {statistics.median(p for _, p in pauses):.1f} ms")
    for name, work in (("bare mj_step", bare), ("C kernel roll", kernel)):
        serial = statistics.median(in_threads(lambda _: [work(i) for i in range(threads)], 1)
                                   for _ in range(args.repeats))
        parallel = statistics.median(in_threads(work, threads) for _ in range(args.repeats))
        print(f"threads, {name}: {threads} greens in one thread {serial * 1e3:.1f} ms, in {threads} threads "
              f"{parallel * 1e3:.1f} ms: {serial / parallel:.2f}x")


def probe_rollout(args) -> None:
    sims = [PuttSimulator(random_green_for(seed), result_cache_size=0) for seed in args.seeds]
    spec, swing_radps = mujoco.mjtState.mjSTATE_FULLPHYSICS, 2.0
    nstep = sims[0].stroke(swing_radps, 90.0).steps["stroke"]  # the open-loop stroke's steps to the strike zone
    initial, control = [], []
    for s in sims:
        s.reset(swing_radps, 90.0)
        initial.append(_state(s, spec))
        control.append(s.data.ctrl.copy())

    def python_loop():
        start = time.perf_counter()
        for s in sims:
            s.reset(swing_radps, 90.0)
            mujoco.mj_step(s.model, s.data, nstep)
        return time.perf_counter() - start

    seconds = statistics.median(python_loop() for _ in range(args.repeats))
    expected = np.stack([_state(s, spec) for s in sims])
    print(f"rollout: the stroke of {len(sims)} greens ({nstep} steps at 1 ms, open loop), median of {args.repeats}:")
    print(f"  Python, reset and mj_step per green {seconds * 1e3:7.2f} ms")
    models, initial, control = [s.model for s in sims], np.stack(initial), np.stack(control)[:, None, :]
    for s in sims:
        s.reset(swing_radps, 90.0)  # each model stepping as the stroke does
    for threads in args.threads:
        with rollout.Rollout(nthread=threads if threads > 1 else 0) as pool:
            datas = [mujoco.MjData(models[0]) for _ in range(threads)]

            def rolled():
                start = time.perf_counter()
                state, _ = pool.rollout(models, datas, initial, control, nstep=nstep)
                return time.perf_counter() - start, state

            timings = [rolled() for _ in range(args.repeats)]
            same = np.array_equal(timings[0][1][:, -1], expected)
            print(f"  mujoco.rollout, {threads} thread{'s' * (threads > 1)}         "
                  f"{statistics.median(t for t, _ in timings) * 1e3:7.2f} ms  (final states bit-identical: {same})")


def probe_batch(args) -> None:
    """`mujoco.batch.Batch` stepping the seeds' greens' balls rolling on their tangent planes (the plane
    left where it was placed at the start: the step's cost, not the putt's), beside `mj_step` per green."""
    sims = [PuttSimulator(random_green_for(seed), result_cache_size=0, settings=SceneSettings(plane_physics="mujoco"))
            for seed in args.seeds]  # MuJoCo's contact with the plane: what Batch would step
    spec, nstep = mujoco.mjtState.mjSTATE_INTEGRATION, 100
    starts = []
    for s in sims:
        s.reset(1.0, 90.0)
        away = np.subtract(s.green.start_m, s.green.hole_m)
        vx, vy = 1.5 * away / np.hypot(*away)
        radius = s.model.geom_size[s.scene.ball_geom][0]
        s.data.qvel[s.scene.ball_qvel] = [vx, vy, 0.0, -vy / radius, vx / radius, 0.0]  # rolling
        s.scene.enter(s.model, "plane")
        s.scene.plane.place(s.roll.plane_pos, s.roll.plane_quat, *s.green.start_m)
        mujoco.mj_forward(s.model, s.data)
        starts.append(_state(s, spec))
    starts = np.stack(starts)

    def per_green(one_call: bool) -> tuple[float, np.ndarray]:
        for s, start in zip(sims, starts):
            mujoco.mj_setState(s.model, s.data, start, spec)
        began = time.perf_counter()
        for s in sims:
            if one_call:
                mujoco.mj_step(s.model, s.data, nstep)
            else:
                for _ in range(nstep):
                    mujoco.mj_step(s.model, s.data)
        return time.perf_counter() - began, np.stack([_state(s, spec) for s in sims])

    n = len(sims)
    print(f"batch: {n} greens' balls rolling on the plane, {nstep} steps of RK4 at 10 ms, median of {args.repeats}:")
    for name, one_call in (("mj_step per green per step", False), ("mj_step(model, data, n) per green", True)):
        seconds = statistics.median(per_green(one_call)[0] for _ in range(args.repeats))
        print(f"  {name:38s} {seconds / (n * nstep) * 1e6:7.2f} us a green-step")
    expected = per_green(True)[1]
    for threads in args.threads:
        batch = mujoco.batch.Batch(sims[0].model, nsim=n, nthread=threads)
        batch.set_models([s.model for s in sims])

        def stepped():
            batch.state[:] = starts
            began = time.perf_counter()
            for _ in range(nstep):
                batch.step()
            return time.perf_counter() - began

        seconds = statistics.median(stepped() for _ in range(args.repeats))
        name = f"Batch.step() of all, {threads} thread{'s' * (threads > 1)}"
        print(f"  {name:38s} {seconds / (n * nstep) * 1e6:7.2f} us a green-step "
              f"(final states bit-identical: {np.array_equal(batch.state, expected)})")
    place, plane = sims[0].scene.plane.place, sims[0].roll
    x, y = sims[0].green.start_m
    began = time.perf_counter()
    for _ in range(10_000):
        place(plane.plane_pos, plane.plane_quat, x, y)
    print(f"  {'placing a plane (TangentPlane.place)':38s} {(time.perf_counter() - began) / 10_000 * 1e6:7.2f} us a call")


def _state(s, spec) -> np.ndarray:
    out = np.empty(mujoco.mj_stateSize(s.model, spec))
    mujoco.mj_getState(s.model, s.data, out, spec)
    return out


def schedule(args) -> None:
    with open(args.schedule, newline="") as f:
        putts = sorted((int(row["total_putts"]) for row in csv.DictReader(f)), reverse=True)
    total, longest = sum(putts), putts[0]
    descending = [-n for n in putts]
    running = [bisect.bisect_right(descending, -k) for k in range(1, longest + 1)]  # runs with >= k putts
    print(f"schedule of {args.schedule}: {len(putts)} runs, {total} putts, the longest {longest} "
          f"(then {', '.join(map(str, putts[1:4]))})")
    print(f"  lockstep: {longest} batches, {total / longest:.1f} putts a batch on average; batches of one putt: "
          f"{sum(n == 1 for n in running)}, of at most 16: {sum(n <= 16 for n in running)}")
    for threads in args.threads:
        path = sum(-(-n // threads) for n in running)
        print(f"  {threads} thread{'s' * (threads > 1)}: lockstep {path} putt times on the critical path; "
              f"{threads} worker processes at least {max(longest, -(-total // threads))}; one by one {total}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="table5", choices=sorted(EXPERIMENTS))
    parser.add_argument("--seeds", type=seed_range, default=seed_range("0-7"), help="FIRST-LAST")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--width", type=int, default=None, help="runs held at once (default: all the seeds)")
    parser.add_argument("--probes", action="store_true", help="also the phase, GIL and rollout probes")
    parser.add_argument("--no-runs", action="store_true", help="only the probes")
    parser.add_argument("--schedule", metavar="RUNS.csv", help="only the lockstep schedule of these rows")
    args = parser.parse_args()
    print("$ python " + " ".join(shlex.quote(a) for a in sys.argv))
    if args.schedule:
        return schedule(args)
    experiment = EXPERIMENTS[args.experiment]
    if not args.no_runs:
        bench_runs(args, experiment)
    if args.probes or args.no_runs:
        probe_phases(args, experiment)
        probe_gil(args)
        probe_rollout(args)
        probe_batch(args)


if __name__ == "__main__":
    main()
