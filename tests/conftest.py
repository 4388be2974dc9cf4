"""Shared fixtures: simulators on bundled and purpose-built flat greens."""

import numpy as np
import pytest

from putter.greens import Green, load_green, resolve_green
from putter.sim import PuttSimulator


def flat_green(*, size_m=(5.0, 7.0), start_m=(2.5, 1.0), hole_m=(2.5, 2.0), stimp_ft=10.0, name="test_flat"):
    """A flat green with a 2 cm grid (the scene resamples to its own 1 cm cell)."""
    n_cols, n_rows = (int(round(extent / 0.02)) + 1 for extent in size_m)
    return Green(name=name, heights_m=np.zeros((n_rows, n_cols)), size_m=size_m, start_m=start_m,
                 hole_m=hole_m, stimp_ft=stimp_ft)


@pytest.fixture(scope="session")
def short_flat_sim():
    """A 1 m straight putt up a flat green."""
    return PuttSimulator(flat_green())


@pytest.fixture(scope="session")
def wide_flat_sim():
    """An 8 x 8 m flat green, room for a 3 m roll in every direction from its centre."""
    return PuttSimulator(flat_green(size_m=(8.0, 8.0), start_m=(4.0, 4.0), hole_m=(7.5, 7.5)))


@pytest.fixture(scope="session")
def bundled_sims():
    return {name: PuttSimulator(load_green(resolve_green(name))) for name in ("flat", "single_hill")}
