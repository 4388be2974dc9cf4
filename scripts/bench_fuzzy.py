"""Time the single-sample hot paths of the fuzzy learners; prints the median microseconds per call.

    .venv/bin/python scripts/bench_fuzzy.py [--calls 20000] [--seed 0]

FQL: one act + update over the putting agent's 45-rule strength base (distance 5 x grass 3 x hill height 3
words), with 2 and with 30 singletons per rule. ANFIS: one partial_fit (hybrid mode) of a
1-input model with 3 and with 5 bell MFs, as the putting agent uses it.
"""

import argparse
import time

import numpy as np

from controllers.anfis import ANFIS
from controllers.fql import FuzzyQLearner
from controllers.fuzzy import RuleBase
from controllers.putting_agent import PART_VARIABLES

STRENGTH_VARIABLES = PART_VARIABLES["strength"]


def median_us(call, inputs):
    """Median over calls of the wall time of call(*inputs[k]), in microseconds."""
    times = np.empty(len(inputs))
    for k, args in enumerate(inputs):
        start = time.perf_counter_ns()
        call(*args)
        times[k] = time.perf_counter_ns() - start
    return float(np.median(times)) / 1e3


def bench_fql(n_singletons, calls, rng):
    learner = FuzzyQLearner(RuleBase(STRENGTH_VARIABLES), np.linspace(0.0, 1.0, n_singletons),
                            epsilon=0.01, trace_decay=0.5)
    states = rng.uniform([3, 0, 0], [86, 1, 1], size=(calls, 3))
    rewards = -rng.uniform(size=calls)

    def act_and_update(state, reward):
        learner.act(state, rng)
        learner.update(reward, state, False)  # the putting task replays the start state

    return median_us(act_and_update, list(zip(states, rewards)))


def bench_anfis(n_mfs, calls, rng):
    model = ANFIS(1, n_mfs, [0.0, 1.0], learning_rate=0.1, forgetting=0.99, s0=1e4)
    model.init_linear(1.0, 0.0)
    x = rng.uniform(size=(calls, 1))
    return median_us(model.partial_fit, list(zip(x, np.sqrt(x[:, 0]))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print(f"numpy {np.__version__}, {args.calls} calls each, seed {args.seed}; median us per call")
    for n_singletons in (2, 30):
        print(f"FQL act+update, 45 rules, {n_singletons:2d} singletons/rule: {bench_fql(n_singletons, args.calls, rng):6.1f}")
    for n_mfs in (3, 5):
        print(f"ANFIS partial_fit, 1 input, {n_mfs} MFs (hybrid):        {bench_anfis(n_mfs, args.calls, rng):6.1f}")


if __name__ == "__main__":
    main()
