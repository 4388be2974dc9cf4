"""Lockstep putts across runs (putter.lab.lockstep): the same rows as the runs played one by one."""

import pytest

from putter.lab.experiments import EXPERIMENTS
from putter.lab.experiments.runs import run_one
from putter.lab.experiments.thesis import TABLE5
from putter.lab.lockstep import Putt, SerialBackend, ThreadBackend, run_lockstep

SHORT_SEEDS = (18, 17, 6)  # Table 5 seeds that hole out within a few putts (about 0.3 s a run)


def without_seconds(rows):
    return {row["seed"]: {k: v for k, v in row.items() if k != "seconds"} for row in rows}


@pytest.fixture(scope="module")
def sequential_rows():
    return without_seconds(run_one(TABLE5, seed) for seed in SHORT_SEEDS)


@pytest.mark.parametrize("backend", [SerialBackend, lambda: ThreadBackend(2)], ids=["serial", "threads"])
def test_lockstep_rows_are_the_sequential_rows(sequential_rows, backend):
    backend = backend()
    finished = []
    try:
        report = run_lockstep(TABLE5, SHORT_SEEDS, backend, width=2, on_row=finished.append)
    finally:
        backend.close()
    assert without_seconds(report.rows) == sequential_rows
    assert finished == report.rows
    # one putt of every run still going per batch: two at once until the last seed runs alone
    assert report.putts == sum(row["total_putts"] for row in report.rows)
    assert max(report.batch_putts) == 2 and report.batch_putts[-1] == 1
    assert report.batch_putts == sorted(report.batch_putts, reverse=True)
    assert len(report.batch_putts) < report.putts


def test_a_batch_is_one_putt_per_simulator():
    backend = ThreadBackend(2)
    try:
        simulator = object()  # never stepped: the batch is refused first
        with pytest.raises(ValueError, match="one putt per simulator"):
            backend.play([Putt(simulator, 1.0, 90.0), Putt(simulator, 1.0, 90.0)])
    finally:
        backend.close()


def test_experiments_that_pretrain_are_refused():
    pretraining = next(e for e in EXPERIMENTS.values() if e.pretrain_greens)
    with pytest.raises(ValueError, match="pretrain_greens"):
        run_lockstep(pretraining, [0], SerialBackend())


def test_a_perceived_agent_s_lockstep_rows_are_its_sequential_rows():
    """Each run's survey is drawn from its own seed, so lockstep plays the perceived runs as run_one does."""
    seeds = (18, 17)
    sequential = without_seconds(run_one(TABLE5, seed, preset_name="perceived", episodes=1) for seed in seeds)
    report = run_lockstep(TABLE5, seeds, SerialBackend(), preset_name="perceived", episodes=1)
    assert without_seconds(report.rows) == sequential
