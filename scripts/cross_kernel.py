"""The suite and the headline figures under other numpy SIMD and OpenBLAS kernel settings, on one machine.

    python scripts/cross_kernel.py settings
    python scripts/cross_kernel.py suite [--settings NAME ...] [-- PYTEST ARGS]
    python scripts/cross_kernel.py figures --out DIR [--settings NAME ...] [--runs 500] [--workers 2]
                                           [--experiments table5 table6]
    python scripts/cross_kernel.py diverge --seed 46 [--experiment table5] [--green NAME] [--settings A B]

Each setting is a set of environment variables given to a subprocess only (this process and CI
keep theirs): `NPY_DISABLE_CPU_FEATURES` turns off numpy's dispatched SIMD groups (check which this
CPU has with `python -c "import numpy; numpy.show_runtime()"`), `OPENBLAS_CORETYPE` picks the kernels
of another core for OpenBLAS (numpy's and scipy's BLAS and LAPACK). "default" clears both, so the
kernels are the ones detected for this CPU. MuJoCo and the compiled roll are not affected by either.

`figures` runs `putter experiment NAME --runs R --workers W --episodes 1 --out DIR/SETTING/NAME`
for each setting (resuming where a run stopped) and prints each one's first-episode mean, min,
max and holed count, and how many runs' rows (the wall time aside) differ from the first setting's.

`diverge` runs one experiment run under two settings with every function and method of the
controllers and of putter's green maker, observations, rewards and simulator traced: it hashes
each call's arguments on entry and its result and arguments on exit. It prints the first call
whose exit differs: where its arguments were still equal, that call is where the two settings'
numbers first part, and it names the first array inside that differs and by how much.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import importlib
import inspect
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = {
    "default": {},
    "npy_no_x86_v3": {"NPY_DISABLE_CPU_FEATURES": "X86_V3"},
    "blas_haswell": {"OPENBLAS_CORETYPE": "Haswell"},
    "blas_zen": {"OPENBLAS_CORETYPE": "Zen"},
    "blas_sandybridge": {"OPENBLAS_CORETYPE": "SandyBridge"},
    "blas_nehalem": {"OPENBLAS_CORETYPE": "Nehalem"},
    "blas_prescott": {"OPENBLAS_CORETYPE": "Prescott"},
    "npy_no_x86_v3_blas_prescott": {"NPY_DISABLE_CPU_FEATURES": "X86_V3", "OPENBLAS_CORETYPE": "Prescott"},
}
KERNEL_VARIABLES = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")
TRACED_MODULES = ("controllers.fuzzy", "controllers.fql", "controllers.anfis", "controllers.putting_agent",
                  "controllers.roll_model", "controllers.roll_planner", "putter.world.green_maker", "putter.task.observations",
                  "putter.task.rewards", "putter.task.env")
TRACED_SIM_METHODS = ("__init__", "putt", "release")  # the simulator's per-sample methods would drown the trace
FINGERPRINT_DEPTH = 3


def environment(setting: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in KERNEL_VARIABLES}
    env.update(SETTINGS[setting])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


def describe(setting: str) -> str:
    return " ".join(f"{k}={v}" for k, v in SETTINGS[setting].items()) or "(neither variable set)"


# ---- suite -----------------------------------------------------------------------------------------

def run_suite(settings, pytest_args) -> int:
    failed = []
    for setting in settings:
        print(f"== {setting}: {describe(setting)} python -m pytest -q {' '.join(pytest_args)}", flush=True)
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *pytest_args],
                              cwd=ROOT, env=environment(setting), capture_output=True, text=True)
        lines = done.stdout.strip().splitlines()
        failures = [line for line in lines if line.startswith(("FAILED", "ERROR"))]
        print("\n".join(failures + lines[-1:]))
        if done.returncode:
            failed.append(setting)
    print(f"settings with failures: {failed or 'none'}")
    return 1 if failed else 0


# ---- figures ---------------------------------------------------------------------------------------

def read_rows(csv_path: Path) -> dict:
    """runs.csv by seed, without the wall time."""
    return {row["seed"]: {k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(csv_path.open())}


def first_episode_figures(rows: dict) -> dict:
    putts = [int(row["first_episode_putts"]) for row in rows.values()]
    holed = sum(row["holed_in_episode"] == "1" for row in rows.values())
    return {"runs": len(putts), "mean": statistics.fmean(putts), "min": min(putts), "max": max(putts),
            "holed": holed}


def run_figures(settings, experiments, runs, workers, out: Path) -> int:
    """Each experiment under each setting; the table, and how many runs differ from the first setting's."""
    putter = str(Path(sys.executable).with_name("putter"))
    out = out.resolve()  # the commands run in the checkout's root
    print("| experiment | setting | runs | mean | min | max | holed in episode 1 | runs unlike the first setting's |")
    print("|---|---|---|---|---|---|---|---|")
    for experiment in experiments:
        reference = None
        for setting in settings:
            directory = out / setting / experiment
            command = [putter, "experiment", experiment, "--runs", str(runs), "--workers", str(workers),
                       "--episodes", "1", "--out", str(directory)]
            done = subprocess.run(command, cwd=ROOT, env=environment(setting), capture_output=True, text=True)
            if done.returncode:
                print(f"{describe(setting)} {' '.join(command)} failed:\n{done.stderr}", file=sys.stderr)
                return 1
            rows = read_rows(directory / "runs.csv")
            reference = reference or rows
            unlike = sum(rows.get(seed) != row for seed, row in reference.items())
            f = first_episode_figures(rows)
            print(f"| {experiment} | {describe(setting)} | {f['runs']} | {f['mean']:.2f} | {f['min']} | {f['max']} "
                  f"| {f['holed']} | {unlike} |", flush=True)
    return 0


# ---- diverge ---------------------------------------------------------------------------------------

def leaves(value, path="", depth=FINGERPRINT_DEPTH):
    """(path, ndarray) for every number reachable from value, in a fixed order."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fciub":
            yield path, value
        elif value.dtype == object:
            for i, item in enumerate(value.ravel()):
                yield from leaves(item, f"{path}[{i}]", depth - 1)
    elif isinstance(value, (bool, int, float, complex, np.generic)):
        yield path, np.asarray(value)
    elif isinstance(value, str):
        yield path, np.frombuffer(value.encode(), np.uint8)
    elif depth <= 0 or value is None or callable(value) and not hasattr(value, "__dict__"):
        return
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from leaves(item, f"{path}[{key!r}]", depth - 1)
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            yield from leaves(item, f"{path}[{i}]", depth - 1)
    elif isinstance(value, np.random.Generator):
        yield from leaves(value.bit_generator.state, f"{path}.rng", depth)
    elif type(value).__module__.split(".")[0] in ("putter", "controllers"):
        fields = getattr(value, "__dict__", None)
        names = list(fields) if fields is not None else []
        names += [n for cls in type(value).__mro__ for n in getattr(cls, "__slots__", ()) if hasattr(value, n)]
        for name in names:
            yield from leaves(getattr(value, name), f"{path}.{name}", depth - 1)


def fingerprint(value) -> str:
    digest = hashlib.blake2b(digest_size=12)
    for path, array in leaves(value):
        digest.update(path.encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()


class Tracer:
    """Wraps functions and methods; records (name, entry hash, exit hash) of every call."""

    def __init__(self, dump_call: int | None = None):
        self.calls, self.entries, self.putts, self.dump_call, self.dumped = [], 0, 0, dump_call, None

    def wrap(self, name, function):
        tracer = self

        def traced(*args, **kwargs):
            index, tracer.entries = tracer.entries, tracer.entries + 1
            entry = fingerprint((args, kwargs))
            before = ({path: a.copy() for path, a in leaves((args, kwargs), "args")} if tracer.dump_call == index
                      else None)
            result = function(*args, **kwargs)
            tracer.calls.append((name, index, tracer.putts, entry, fingerprint((result, args, kwargs))))
            if tracer.dump_call == index:
                tracer.dumped = {"before": before, "after": dict(leaves((result, args, kwargs), "result,args"))}
            if name.endswith("PuttSimulator.putt"):
                tracer.putts += 1
            return result
        traced.__wrapped__ = function
        return traced

    def install(self):
        originals = {}
        for module_name in TRACED_MODULES:
            module = importlib.import_module(module_name)
            for attr, value in list(vars(module).items()):
                if inspect.isfunction(value) and value.__module__ == module_name:
                    originals[value] = self.wrap(f"{module_name}.{attr}", value)
                elif inspect.isclass(value) and value.__module__ == module_name:
                    self._wrap_methods(value, f"{module_name}.{attr}")
        from putter.world.sim import PuttSimulator

        for method in TRACED_SIM_METHODS:
            original = vars(PuttSimulator)[method]
            setattr(PuttSimulator, method, self.wrap(f"putter.world.sim.PuttSimulator.{method}", original))
        for module in list(sys.modules.values()):  # `from x import f` copies: point them at the wrapper too
            if getattr(module, "__name__", "").startswith(("putter", "controllers")):
                for attr, value in list(vars(module).items()):
                    if inspect.isfunction(value) and value in originals:
                        setattr(module, attr, originals[value])

    def _wrap_methods(self, cls, qualname):
        for attr, value in list(vars(cls).items()):
            if inspect.isfunction(value) and (not attr.startswith("__") or attr in ("__init__", "__call__")):
                setattr(cls, attr, self.wrap(f"{qualname}.{attr}", value))


def trace_child(experiment: str, seed: int, green: str | None, out: Path, dump_call: int | None) -> None:
    """In the subprocess: one run of the experiment (on its random green, or on a bundled one), traced;
    writes the trace (and a dumped call) as JSON."""
    tracer = Tracer(dump_call)
    tracer.install()
    from controllers.presets import load_preset
    from putter.lab.experiments import EXPERIMENTS
    from putter.lab.experiments.runs import run_one, train_on
    from putter.world.greens import load_green, resolve_green

    if green is None:
        row = run_one(EXPERIMENTS[experiment], seed, episodes=1)
    else:
        result, _, _ = train_on(load_green(resolve_green(green)), load_preset(EXPERIMENTS[experiment].preset), seed,
                                episodes=1, max_putts=EXPERIMENTS[experiment].max_putts)
        row = result.summary()
    dumped = None if tracer.dumped is None else {
        side: {path: np.asarray(a, float).ravel().tolist() if a.dtype.kind in "fiub" else str(a)
               for path, a in arrays.items()} for side, arrays in tracer.dumped.items()}
    out.write_text(json.dumps({"row": {k: str(v) for k, v in row.items() if k != "seconds"},
                               "calls": tracer.calls, "dumped": dumped}))


def traced_run(setting, experiment, seed, green, dump_call=None) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "trace.json"
        command = [sys.executable, str(Path(__file__).resolve()), "_trace", "--experiment", experiment,
                   "--seed", str(seed), "--out", str(out)]
        command += ["--green", green] if green is not None else []
        command += ["--dump", str(dump_call)] if dump_call is not None else []
        subprocess.run(command, cwd=ROOT, env=environment(setting), check=True)
        return json.loads(out.read_text())


def first_difference(before: dict, after: dict) -> str:
    for path in after:
        if path in before and before[path] != after[path] and not isinstance(after[path], str):
            a, b = np.asarray(before[path]), np.asarray(after[path])
            if a.shape != b.shape:
                return f"{path}: shapes {a.shape} and {b.shape}"
            i = int(np.argmax(a != b))
            relative = np.abs(a - b) / np.maximum(np.maximum(np.abs(a), np.abs(b)), np.finfo(float).tiny)
            return (f"{path} (of {a.size} values, {int(np.sum(a != b))} differ): first at [{i}]: {a[i]!r} vs "
                    f"{b[i]!r} (relative {relative[i]:.2g}); largest relative difference {relative.max():.2g}")
    return "no numeric difference among the dumped values"


def run_diverge(settings, experiment, seed, green) -> int:
    first, second = (traced_run(s, experiment, seed, green) for s in settings)
    for setting, trace in zip(settings, (first, second)):
        print(f"{setting} ({describe(setting)}): {len(trace['calls'])} traced calls; run: {trace['row']}")
    for index, (a, b) in enumerate(zip(first["calls"], second["calls"])):
        if a != b:
            break
    else:
        same_length = len(first["calls"]) == len(second["calls"])
        print("the two traces are identical" if same_length else "one trace is longer")
        return 0
    name, entry_index, putt, entry_a, _ = a
    where = "equal: the difference arises in this call" if entry_a == b[3] else "already differ: untraced code"
    print(f"first differing call (in the order calls return): {name}, during putt {putt + 1} (arguments {where})")
    if a[0] != b[0] or entry_index != b[1]:
        print(f"the call sequences part: {a[0]} vs {b[0]}")
        return 0
    dumps = [traced_run(s, experiment, seed, green, dump_call=entry_index)["dumped"] for s in settings]
    print("arguments: " + first_difference(dumps[0]["before"], dumps[1]["before"]))
    print("result and arguments after: " + first_difference(dumps[0]["after"], dumps[1]["after"]))
    putts = {call[1]: call for call in second["calls"] if call[0].endswith("PuttSimulator.putt")}
    for call in first["calls"]:
        if call[0].endswith("PuttSimulator.putt") and putts.get(call[1]) != call:
            print(f"first putt whose command or result differs: putt {call[2] + 1}")
            break
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("settings")
    suite = sub.add_parser("suite")
    suite.add_argument("--settings", nargs="+", choices=SETTINGS, default=list(SETTINGS))
    figures = sub.add_parser("figures")
    figures.add_argument("--settings", nargs="+", choices=SETTINGS, default=["default", "blas_sandybridge",
                                                                            "npy_no_x86_v3_blas_prescott"])
    figures.add_argument("--experiments", nargs="+", default=["table5", "table6"])
    figures.add_argument("--runs", type=int, default=500)
    figures.add_argument("--workers", type=int, default=2)
    figures.add_argument("--out", type=Path, required=True)
    diverge = sub.add_parser("diverge")
    diverge.add_argument("--experiment", default="table5")
    diverge.add_argument("--seed", type=int, required=True)
    diverge.add_argument("--green", help="a bundled green or .toml instead of the run's random green")
    diverge.add_argument("--settings", nargs=2, choices=SETTINGS, default=["default", "blas_sandybridge"])
    child = sub.add_parser("_trace")
    child.add_argument("--experiment", required=True)
    child.add_argument("--seed", type=int, required=True)
    child.add_argument("--green")
    child.add_argument("--out", type=Path, required=True)
    child.add_argument("--dump", type=int)
    args, rest = parser.parse_known_args(argv)
    if args.command == "settings":
        for name in SETTINGS:
            print(f"{name:30s} {describe(name)}")
        return 0
    if args.command == "suite":
        return run_suite(args.settings, [a for a in rest if a != "--"])
    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command == "figures":
        return run_figures(args.settings, args.experiments, args.runs, args.workers, args.out)
    if args.command == "diverge":
        return run_diverge(args.settings, args.experiment, args.seed, args.green)
    trace_child(args.experiment, args.seed, args.green, args.out, args.dump)
    return 0


if __name__ == "__main__":
    sys.exit(main())
