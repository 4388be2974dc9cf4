"""Start N identical `putter experiment` (and `putter train`) commands at once into one directory:
exactly one may run, the others must be refused at once in one line with exit code 2, and the
directory must hold each row once.

    python scripts/concurrency.py --commands 4 --rounds 3
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REFUSAL = "in use by another putter command"


def commands(args) -> dict[str, list[str]]:
    putter = [sys.executable, "-m", "putter.cli"]
    return {
        "experiment": [*putter, "experiment", "table5", "--runs", str(args.runs), "--episodes", str(args.episodes),
                       "--workers", "1"],
        "train": [*putter, "train", "--green", "single_hill", "--preset", "thesis_fql30", "--seed", "0",
                  "--episodes", "2", "--max-putts", "60"],
    }


def one_round(kind: str, command: list[str], out: Path, n: int, runs: int) -> dict:
    processes = [subprocess.Popen([*command, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                  text=True) for _ in range(n)]
    started = time.monotonic()
    ended_s = {}
    while len(ended_s) < n:  # when each one ends, not in the order they were started
        ended_s.update({i: time.monotonic() - started for i, p in enumerate(processes)
                        if i not in ended_s and p.poll() is not None})
        time.sleep(0.02)
    finished = [(p.returncode, p.stderr.read(), ended_s[i]) for i, p in enumerate(processes)]
    ran = [f for f in finished if f[0] == 0]
    refused = [f for f in finished if f[0] == 2 and REFUSAL in f[1] and f[1].count("\n") == 1]
    result = {"ran": len(ran), "refused": len(refused), "other": len(finished) - len(ran) - len(refused),
              "slowest_refusal_s": max((f[2] for f in refused), default=0.0),
              "run_s": max((f[2] for f in ran), default=0.0)}
    if kind == "experiment":
        with open(out / "runs.csv", newline="") as f:
            seeds = [int(row["seed"]) for row in csv.DictReader(f)]
        result["rows"] = len(seeds)
        result["rows_ok"] = sorted(seeds) == list(range(runs))
        result["rows_ok"] &= json.loads((out / "summary.json").read_text())["ours"]["runs"] == runs
    else:
        summary = json.loads((out / "summary.json").read_text())
        result["rows"] = len((out / "putts.jsonl").read_text().splitlines())
        result["rows_ok"] = result["rows"] == summary["total_putts"]
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--commands", type=int, default=4, help="identical commands started at once")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--runs", type=int, default=12, help="experiment: table5 --runs")
    parser.add_argument("--episodes", type=int, default=2, help="experiment: --episodes")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="putter-concurrency-"))
    failures = 0
    try:
        for kind, command in commands(args).items():
            for round_ in range(args.rounds):
                out = work / f"{kind}-{round_}"
                r = one_round(kind, command, out, args.commands, args.runs)
                ok = r["ran"] == 1 and r["refused"] == args.commands - 1 and r["other"] == 0 and r["rows_ok"]
                failures += not ok
                print(f"{kind} round {round_}: {args.commands} at once: {r['ran']} ran, {r['refused']} refused "
                      f"(the last {r['slowest_refusal_s']:.1f} s after the start; the run took {r['run_s']:.1f} s), "
                      f"{r['other']} other; {r['rows']} rows, "
                      f"{'each once' if r['rows_ok'] else 'DOUBLED OR MISSING'}{'' if ok else '  FAILED'}",
                      flush=True)
                shutil.rmtree(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"rounds failed: {failures}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
