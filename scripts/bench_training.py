"""Benchmark: the learning overhead of training, as a share of the physics time.

    python scripts/bench_training.py [--green single_hill] [--preset thesis_2x2_3words] [--seed 0]
                                     [--episodes 3] [--no-cache]

Trains once (the thesis's protocol, a few episodes) with the agent's act() and learn() and the
simulator's putt() (the physics of each of the environment's putts) timed separately; prints the time
per putt of each, the learning share, and how many putts the simulator's result cache answered
(--no-cache: none, every putt simulated).
"""

from __future__ import annotations

import argparse
import time

from controllers.presets import load_preset
from putter.world.greens import load_green, resolve_green
from putter.world.sim import PuttSimulator
from putter.lab.training import make_agent, make_env, run_training


class Timed:
    """Wraps an object and adds up the wall time of the named methods."""

    def __init__(self, inner, names):
        self._inner, self.seconds = inner, dict.fromkeys(names, 0.0)
        for name in names:
            setattr(self, name, self._timed(name, getattr(inner, name)))

    def _timed(self, name, method):
        def call(*args, **kwargs):
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                self.seconds[name] += time.perf_counter() - start
        return call

    def __getattr__(self, name):
        return getattr(self._inner, name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--green", default="single_hill")
    parser.add_argument("--preset", default="thesis_2x2_3words")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--no-cache", action="store_true", help="simulate every putt, repeated commands too")
    args = parser.parse_args()
    green, preset = load_green(resolve_green(args.green)), load_preset(args.preset)
    simulator = Timed(PuttSimulator(green, **({"result_cache_size": 0} if args.no_cache else {})), ["putt"])
    env = make_env(green, preset, max_putts=1000, simulator=simulator)
    agent = Timed(make_agent(preset, simulator, args.seed), ["act", "learn"])
    result = run_training(env, agent, episodes=args.episodes)
    putts = result.total_putts
    physics, learning = simulator.seconds["putt"], agent.seconds["act"] + agent.seconds["learn"]
    print(f"{args.green}, {args.preset}, seed {args.seed}: {putts} putts ({result.putts_per_episode}), "
          f"{simulator.cache_hits} answered from the result cache; {physics + learning:.1f} s in all")
    print(f"physics (simulator.putt): {physics / putts * 1e3:8.2f} ms/putt")
    print(f"learning (act + learn)  : {learning / putts * 1e3:8.3f} ms/putt")
    print(f"learning share of physics: {learning / physics * 100:.3f} %")


if __name__ == "__main__":
    main()
