"""The `putter` command line. Bad input gets one line on stderr and exit code 2."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

USAGE_ERROR_EXIT = 2


class UsageError(ValueError):
    """A bad argument, path or file: reported as one line, exit code 2."""


def _user_errors() -> tuple[type[BaseException], ...]:
    from putter.greens import GreenError
    from putter.recording import RecordingError
    from putter.sim import CommandError

    return (UsageError, GreenError, CommandError, RecordingError)


def _cmd_greens_list(args) -> None:
    from putter.greens import bundled_greens, load_green

    for name, path in sorted(bundled_greens().items()):
        green = load_green(path)
        length = ((green.hole_m[0] - green.start_m[0]) ** 2 + (green.hole_m[1] - green.start_m[1]) ** 2) ** 0.5
        shape = "curved" if green.outline_m is not None else "rectangle"
        print(f"{name:18s} {green.size_m[0]:g} x {green.size_m[1]:g} m {shape:9s} stimp {green.stimp_ft:4.1f} ft  "
              f"putt {length:4.2f} m  {path}")


def _cmd_greens_make(args) -> None:
    import numpy as np

    from putter.green_maker import make_random_green
    from putter.greens import save_green

    out = Path(args.out)
    if out.suffix != ".toml":
        raise UsageError(f"--out: {out}: the sidecar path must end in .toml")
    if not out.parent.is_dir():
        raise UsageError(f"--out: {out.parent}: no such directory")
    green = make_random_green(np.random.default_rng(args.seed), name=args.name or out.stem)
    path = save_green(green, out, heightfield_format=args.format)
    print(path)


def _cmd_putt(args) -> None:
    from putter.greens import load_green, resolve_green
    from putter.observations import STATE_NAMES, observe
    from putter.recording import open_recorder
    from putter.sim import PuttSimulator

    green = load_green(resolve_green(args.green))
    sim = PuttSimulator(green)
    sim.check_command(args.velocity, args.direction)
    recorder = open_recorder(args, application_id="putter_putt")  # bad flags fail here, before the putt
    result = sim.putt(args.velocity, args.direction)
    summary = {"green": green.name, **result.summary(),
               "states": dict(zip(STATE_NAMES, [round(float(s), 6) for s in observe(green)]))}
    print(json.dumps(summary, indent=2 if args.pretty else None))
    if recorder is not None:
        from putter.rewards import part_rewards

        length_m = ((green.hole_m[0] - green.start_m[0]) ** 2 + (green.hole_m[1] - green.start_m[1]) ** 2) ** 0.5
        rewards = part_rewards(result.stop_reason.value, result.miss_distance_m, result.miss_bearing_deg, length_m)
        with recorder:
            recorder.log_green(green, sim.scene)
            recorder.log_putt(0, result, rewards=rewards)


def _cmd_replay(args) -> None:
    from putter.replay import replay

    replay(args.path, summary=args.summary)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="putter", description="A MuJoCo putting robot that learns with FQL + ANFIS.")
    sub = parser.add_subparsers(dest="command", required=True)

    greens = sub.add_parser("greens", help="list or make green assets").add_subparsers(dest="greens_command",
                                                                                       required=True)
    greens.add_parser("list", help="show the bundled greens").set_defaults(func=_cmd_greens_list)
    make = greens.add_parser("make", help="write a random thesis-style green")
    make.add_argument("--seed", type=int, required=True)
    make.add_argument("--out", required=True, help="sidecar path, PATH.toml")
    make.add_argument("--name", default=None)
    make.add_argument("--format", choices=("png", "npy"), default="png", help="heightfield file format")
    make.set_defaults(func=_cmd_greens_make)

    putt = sub.add_parser("putt", help="hit one putt and print the outcome as JSON")
    putt.add_argument("--green", required=True, help="a bundled green name or a sidecar .toml path")
    putt.add_argument("--velocity", type=float, required=True, help="swing velocity command, rad/s")
    putt.add_argument("--direction", type=float, required=True,
                      help="direction command, degrees (0 = +x, 90 = straight up the green)")
    putt.add_argument("--pretty", action="store_true", help="indent the JSON")
    from putter.recording import add_recording_arguments

    add_recording_arguments(putt)
    putt.set_defaults(func=_cmd_putt)

    replay = sub.add_parser("replay", help="open a Rerun recording (.rrd) in the viewer, or summarise it")
    replay.add_argument("path", metavar="PATH.rrd")
    replay.add_argument("--summary", action="store_true",
                        help="print what the file holds (greens, putts, outcomes) instead of opening the viewer")
    replay.set_defaults(func=_cmd_replay)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except _user_errors() as error:
        print(f"putter: error: {error}", file=sys.stderr)
        return USAGE_ERROR_EXIT
    except KeyboardInterrupt:
        print("putter: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
