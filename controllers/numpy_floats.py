"""numpy's sum and clip, in Python floats, for the learners' single-sample paths.

A handful of numbers is summed several times faster in Python than through a numpy call. To give
the same bits as the numpy code it stands in for, the sum must be numpy's: `ndarray.sum` starts from
0.0 and adds the pairwise sum of numpy's loops (numpy/_core/src/umath/loops_utils.h.src,
`pairwise_sum`): under 8 values one after another; up to 128 in eight running sums, a value in
eight to each, then ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)) and the rest one by one;
beyond 128 the two halves (the first a multiple of 8) summed apart. tests/test_numpy_floats.py checks
it against numpy's own, so a numpy that sums otherwise fails there.

`numpy_clip` is `np.clip` of one float, NaN and signed zeros alike: a value equal to a bound is kept.
"""

PAIRWISE_BLOCK = 128


def numpy_sum(values: list[float]) -> float:
    """`np.array(values).sum()`, bit for bit, of a list of floats."""
    return 0.0 + _pairwise(values, 0, len(values))


def _pairwise(values: list[float], start: int, count: int) -> float:
    if count < 8:
        total = 0.0
        for k in range(start, start + count):
            total += values[k]
        return total
    if count <= PAIRWISE_BLOCK:
        r = values[start:start + 8]
        end = start + count - count % 8
        for k in range(start + 8, end, 8):
            for j in range(8):
                r[j] += values[k + j]
        total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        for k in range(end, start + count):
            total += values[k]
        return total
    half = count // 2
    half -= half % 8
    return _pairwise(values, start, half) + _pairwise(values, start + half, count - half)


def numpy_clip(value: float, low: float, high: float) -> float:
    """`float(np.clip(value, low, high))`, bit for bit: NaN stays NaN, and a value equal to a bound is kept
    (Python's max and min return their first argument unless the second is larger or smaller)."""
    return min(max(value, low), high)
