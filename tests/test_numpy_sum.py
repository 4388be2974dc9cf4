"""controllers.numpy_sum gives numpy's own sum, bit for bit: the learners' single-sample paths rely on it."""

import numpy as np
import pytest

from controllers.numpy_sum import numpy_sum


@pytest.mark.parametrize("count", [*range(0, 40), 127, 128, 129, 200, 300, 1000])
def test_numpy_sum_is_numpys_sum_bit_for_bit(count):
    rng = np.random.default_rng(count)
    for _ in range(200):
        values = rng.standard_normal(count) * 10.0 ** rng.uniform(-8, 8, count)
        values[rng.random(count) < 0.1] = rng.choice([0.0, -0.0])  # signed zeros as the learners meet them
        expected = values.sum()
        assert np.array([numpy_sum(values.tolist())]).tobytes() == np.array([expected]).tobytes()
        assert numpy_sum(values.tolist()) == values[None].sum(axis=1)[0]  # a row of a batch sums the same way


def test_numpy_sum_of_signed_zeros_is_numpys():
    for values in ([-0.0], [-0.0] * 8, [-0.0] * 9, []):
        assert np.array([numpy_sum(values)]).tobytes() == np.array([np.array(values).sum()]).tobytes()


def test_numpy_sum_rounds_as_pairwise_not_left_to_right():
    """Eight values are summed in eight running sums: 1e16 + 1 + ... is not (1e16 + 1) + 1 + ..."""
    values = [1e16, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    left_to_right = 0.0
    for v in values:
        left_to_right += v
    assert numpy_sum(values) == np.array(values).sum() != left_to_right
