"""controllers.numpy_floats gives numpy's own sum and clip, bit for bit: the learners' single-sample paths rely on it."""

import numpy as np
import pytest

from controllers.numpy_floats import numpy_clip, numpy_sum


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


def test_numpy_clip_is_numpys_clip_bit_for_bit():
    values = [-2.0, -0.0, 0.0, 0.5, 1.0, 3.0, 1e-300, -1e-300, float("nan"), float("inf"), -float("inf")]
    for low, high in ((0.0, 1.0), (-0.0, 1.0), (-1.0, -0.0), (0.5, 0.5), (-1.0, 2.0)):
        for value in values:
            expected = np.clip(value, low, high)
            assert np.array([numpy_clip(value, low, high)]).tobytes() == np.array([expected]).tobytes(), (value, low, high)
