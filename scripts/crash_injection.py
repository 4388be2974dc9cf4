"""Pull the plug on `putter experiment` and `putter train`, resume, and compare with a run never stopped.

Each round starts the command into a fresh directory and stops it with SIGKILL, SIGINT (to the
whole process group, as Ctrl-C does) or SIGTERM at a moment drawn from a seeded generator, then
runs the same command again, stopping it again, until a run ends by itself. The moments are drawn
between the time the interpreter takes to reach putter's main and half the length of an
uninterrupted run, a quarter of it longer at each try (so that every round ends). The directory's
results are then compared with those of an uninterrupted run: `experiment`'s runs.csv row for row
(by seed) and byte for byte with the wall-clock `seconds` column left out, summary.json byte for
byte; `train`'s putts.jsonl and summary.json byte for byte. After every stop, the processes the
command had started (workers, multiprocessing's resource tracker) must end within a few seconds:
those that do not are counted as orphans (and then killed).

    python scripts/crash_injection.py --seed 0 --rounds 3
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

SIGNALS = (signal.SIGKILL, signal.SIGINT, signal.SIGTERM)
EXPECTED_EXIT = {signal.SIGKILL: -signal.SIGKILL, signal.SIGINT: 130, signal.SIGTERM: 143}
WALL_CLOCK_COLUMNS = ("seconds",)
ORPHAN_WAIT_S = 5.0


def commands(args) -> dict[str, list[str]]:
    putter = [sys.executable, "-m", "putter.cli"]
    return {
        "experiment": [*putter, "experiment", "table5", "--runs", str(args.runs), "--episodes", str(args.episodes),
                       "--workers", str(args.workers)],
        "train": [*putter, "train", "--green", "single_hill", "--preset", "thesis_fql30", "--seed", "0",
                  "--episodes", str(args.train_episodes), "--max-putts", "40"],  # 40 putts an episode
    }


def run_plain(command: list[str], out: Path) -> float:
    started = time.monotonic()
    subprocess.run([*command, "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - started


def start(command: list[str], out: Path) -> subprocess.Popen:
    return subprocess.Popen([*command, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def start_up_s(command: list[str]) -> float:
    """How long the interpreter takes to reach putter's main (`--help`): a signal before it meets
    Python's defaults (SIGTERM kills, SIGINT interrupts an import), not putter's handlers."""
    started = time.monotonic()
    subprocess.run([*command[:3], "--help"], check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - started


def stop_at_random(command, out: Path, rng: np.random.Generator, signum, window_s: tuple[float, float],
                   tally: dict) -> bool:
    """Start `command`, send `signum` after a random delay within `window_s`; True if it was stopped
    (False: it ended first). Checks the exit code and one-line message, and counts the processes
    left behind."""
    process = start(command, out)
    delay_s = float(rng.uniform(*window_s))
    children: dict[int, psutil.Process] = {}
    deadline = time.monotonic() + delay_s
    while time.monotonic() < deadline and process.poll() is None:
        try:  # the pool's processes come and go: keep every one seen
            children.update({c.pid: c for c in psutil.Process(process.pid).children(recursive=True)})
        except psutil.NoSuchProcess:
            break
        time.sleep(0.05)
    if process.poll() is not None:
        _, err = process.communicate()
        if process.returncode != 0:
            raise SystemExit(f"{' '.join(command)} failed on its own (rc {process.returncode}): {err}")
        return False
    signalled = time.monotonic()
    if signum == signal.SIGINT:
        os.killpg(process.pid, signum)
    else:
        process.send_signal(signum)
    _, err = process.communicate(timeout=120)
    if process.returncode == 0:  # it ended as the signal arrived
        return False
    if signum != signal.SIGKILL:
        tally["longest_stop_s"] = max(tally["longest_stop_s"], time.monotonic() - signalled)
    if process.returncode != EXPECTED_EXIT[signum] or (signum != signal.SIGKILL and err.count("\n") != 1):
        tally["bad_exits"].append(f"{signal.Signals(signum).name}: rc {process.returncode}: {err.strip()!r}")
    _, alive = psutil.wait_procs(list(children.values()), timeout=ORPHAN_WAIT_S)
    tally["orphans"] += len(alive)
    for orphan in alive:
        orphan.kill()
    tally["kills"][signal.Signals(signum).name] += 1
    return True


def without_wall_clock(csv_path: Path) -> list[str]:
    """runs.csv rows sorted by seed, each as CSV text without the wall-clock columns."""
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        rows = sorted(reader, key=lambda row: int(row["seed"]))
        kept = [c for c in reader.fieldnames if c not in WALL_CLOCK_COLUMNS]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=kept, extrasaction="ignore", lineterminator="\n")
    for row in rows:
        writer.writerow(row)
    return text.getvalue().splitlines()


def compare(kind: str, reference: Path, resumed: Path) -> tuple[int, list[str]]:
    """(rows compared, differences)."""
    problems = []
    if kind == "experiment":
        want, got = without_wall_clock(reference / "runs.csv"), without_wall_clock(resumed / "runs.csv")
        problems += [f"runs.csv row {i}: {a!r} != {b!r}" for i, (a, b) in enumerate(zip(want, got)) if a != b]
        if len(want) != len(got):
            problems.append(f"runs.csv: {len(got)} rows, not {len(want)}")
        rows = len(got)
        files = ("summary.json",)
    else:
        rows = len((resumed / "putts.jsonl").read_bytes().splitlines())
        files = ("putts.jsonl", "summary.json")
    problems += [f"{name} differs" for name in files if (reference / name).read_bytes() != (resumed / name).read_bytes()]
    return rows, problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0, help="seeds the moments of the kills")
    parser.add_argument("--rounds", type=int, default=3, help="interrupted runs per command")
    parser.add_argument("--runs", type=int, default=12, help="experiment: table5 --runs")
    parser.add_argument("--episodes", type=int, default=2, help="experiment: --episodes")
    parser.add_argument("--workers", type=int, default=2, help="experiment: --workers")
    parser.add_argument("--train-episodes", type=int, default=4, help="train: --episodes (FQL on single_hill)")
    parser.add_argument("--only", choices=("experiment", "train"), default=None)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    tally = {"kills": {s.name: 0 for s in SIGNALS}, "orphans": 0, "bad_exits": [], "rows": 0, "mismatches": [],
             "longest_stop_s": 0.0}
    work = Path(tempfile.mkdtemp(prefix="putter-crash-"))
    try:
        for kind, command in commands(args).items():
            if args.only not in (None, kind):
                continue
            reference = work / f"{kind}-reference"
            window_s = (start_up_s(command), run_plain(command, reference))
            print(f"{kind}: uninterrupted run {window_s[1]:.1f} s; signals sent from {window_s[0]:.1f} s after "
                  "the start", flush=True)
            for round_ in range(args.rounds):
                out = work / f"{kind}-{round_}"
                stops = 0  # each try's window is longer, so that a loaded machine still ends
                while stop_at_random(command, out, rng, SIGNALS[int(rng.integers(len(SIGNALS)))],
                                     (window_s[0], window_s[1] * (0.5 + 0.25 * stops)), tally):
                    stops += 1
                rows, problems = compare(kind, reference, out)
                tally["rows"] += rows
                tally["mismatches"] += [f"{kind} round {round_}: {p}" for p in problems]
                print(f"{kind} round {round_}: stopped {stops} times, then finished; {rows} rows compared, "
                      f"{len(problems)} differences", flush=True)
                shutil.rmtree(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    kills = sum(tally["kills"].values())
    print(f"kills survived: {kills} ({', '.join(f'{n} {s}' for s, n in tally['kills'].items())}); "
          f"rows compared: {tally['rows']}; differences: {len(tally['mismatches'])}; orphans: {tally['orphans']}; "
          f"unexpected exits: {len(tally['bad_exits'])}; longest exit after SIGINT/SIGTERM: "
          f"{tally['longest_stop_s']:.2f} s")
    for line in tally["mismatches"] + tally["bad_exits"]:
        print("  " + line)
    return 1 if tally["mismatches"] or tally["bad_exits"] or tally["orphans"] else 0


if __name__ == "__main__":
    sys.exit(main())
