"""Record a real training run to an .rrd, through the same `putter.training.train_to_directory`
that `putter train` runs (until `putter train --rerun PATH.rrd` does this itself).

    python scripts/record_training_rerun.py run.rrd [--green single_hill] [--preset thesis_2x2_3words]
        [--seed 1] [--episodes 5] [--max-putts 40] [--rerun-every 1] [--out DIR]

It prints the training summary, the wall time, and the file's size per putt.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from controllers.presets import load_preset
from putter.greens import load_green, resolve_green
from putter.recording import Recorder
from putter.training import train_to_directory


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rrd")
    parser.add_argument("--green", default="single_hill")
    parser.add_argument("--preset", default="thesis_2x2_3words")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--max-putts", type=int, default=40)
    parser.add_argument("--rerun-every", type=int, default=1)
    parser.add_argument("--out", default=None, help="training output directory (default: a temporary one)")
    args = parser.parse_args()

    green = load_green(resolve_green(args.green))
    preset = load_preset(args.preset)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        with Recorder.open(rrd=args.rrd, every=args.rerun_every, application_id="putter_train",
                           recording_name=f"train {args.green} {args.preset} seed {args.seed}") as recorder:
            result = train_to_directory(green, preset, seed=args.seed, episodes=args.episodes,
                                        max_putts=args.max_putts, out=out, recorder=recorder, progress=False)
    size = Path(args.rrd).stat().st_size
    print(json.dumps(result.summary()))
    print(f"{time.perf_counter() - start:.1f} s; {args.rrd}: {size / 1e6:.2f} MB for {result.total_putts} putts "
          f"({recorder.putts_recorded} recorded), {size / result.total_putts / 1e3:.1f} kB per putt with the static green")


if __name__ == "__main__":
    main()
