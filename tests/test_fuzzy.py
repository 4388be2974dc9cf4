import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from controllers import fuzzy
from controllers.putting_agent import PART_VARIABLES

# the putting agent's words for s1, s2, s3 (the strength part) and s4, s5 (THESIS.md §1)
STRENGTH_AND_DIRECTION_WORDS = [*PART_VARIABLES["strength"], *PART_VARIABLES["direction"][:2]]
TABLE3_STATE = [51.4, 0.5, 0.195, 122.85, -0.61]
TABLE3_DEGREES = {  # thesis Table 3, two decimals
    "distance": {"Normal": 0.67, "Long": 0.33},
    "grass": {"Normal": 1.0},
    "hill_height": {"Flat": 0.61, "LittleHigh": 0.39},  # the thesis's "inclination"
    "direction": {"Left": 0.73, "Middle": 0.27},
    "hill_location": {"Left": 0.61, "Middle": 0.39},
}


def test_table3_membership_degrees():
    for (name, centres, words), x in zip(STRENGTH_AND_DIRECTION_WORDS, TABLE3_STATE):
        degrees = fuzzy.TriangularPartition(centres, words)(x)
        expected = np.array([TABLE3_DEGREES[name].get(w, 0.0) for w in words])
        np.testing.assert_allclose(degrees, expected, atol=0.005, err_msg=name)


def test_table3_rule_truths_of_strength_part():
    rules = fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:3])
    alpha, alpha_norm = rules.truth(TABLE3_STATE[:3])
    assert rules.n_rules == 45 and np.count_nonzero(alpha) == 4
    firing = {rules.rule_text(i): alpha[i] for i in np.flatnonzero(alpha)}
    assert firing["IF distance is Normal AND grass is Normal AND hill_height is Flat"] == pytest.approx(0.67 * 0.61, abs=0.005)
    assert firing["IF distance is Long AND grass is Normal AND hill_height is LittleHigh"] == pytest.approx(0.33 * 0.39, abs=0.005)
    np.testing.assert_allclose(alpha_norm, alpha, atol=1e-12)  # strong partitions: sum(alpha) = 1


def test_triangles_are_a_strong_partition_with_shoulders():
    part = fuzzy.TriangularPartition([0.0, 1.0, 3.0], ["A", "B", "C"])
    x = np.linspace(-5, 8, 1001).reshape(7, 11, 13)
    degrees = part(x)
    assert degrees.shape == (7, 11, 13, 3)
    np.testing.assert_allclose(degrees.sum(-1), 1.0, atol=1e-12)
    np.testing.assert_array_equal(part([-4.0, 0.0, 1.0, 3.0, 9.0]),
                                  [[1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1]])
    np.testing.assert_allclose(part(2.0), [0, 0.5, 0.5])
    np.testing.assert_allclose(fuzzy.triangular_partition(0.25, [0.0, 1.0]), [0.75, 0.25])


def test_other_membership_functions():
    x = np.array([[-3.0, 0.0, 1.0], [2.0, 2.5, 6.0]])
    np.testing.assert_allclose(fuzzy.trapezoid(x, 0, 1, 2, 4), [[0, 0, 1], [1, 0.75, 0]])
    np.testing.assert_allclose(fuzzy.trapezoid(x, -np.inf, -np.inf, 0, 2), [[1, 1, 0.5], [0, 0, 0]])
    np.testing.assert_allclose(fuzzy.trapezoid(x, 1, 1, 2, 2), [[0, 0, 1], [1, 0, 0]])
    np.testing.assert_allclose(fuzzy.bell(x, 2.0, 1.0, 0.0), 1 / (1 + (x / 2) ** 2))
    np.testing.assert_allclose(fuzzy.bell(1e9, 1e-3, 50.0, 0.0), 0.0)  # overflow gives 0, not NaN
    np.testing.assert_allclose(fuzzy.gaussian(x, 1.0, 2.0), np.exp(-((x - 1) / 2) ** 2 / 2))
    batch = fuzzy.bell(x[..., None], np.array([1.0, 2.0]), 2.0, np.array([0.0, 1.0]))
    assert batch.shape == (2, 3, 2)
    with pytest.raises(ValueError, match="a <= b <= c <= d"):
        fuzzy.trapezoid(0.0, 1, 0, 2, 3)
    with pytest.raises(ValueError, match="a and b"):
        fuzzy.bell(0.0, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="sigma"):
        fuzzy.gaussian(0.0, 0.0, -1.0)


def test_rule_base_batches_and_min_tnorm():
    variables = STRENGTH_AND_DIRECTION_WORDS[:3]
    prod_rules, min_rules = fuzzy.RuleBase(variables), fuzzy.RuleBase(variables, tnorm="min")
    states = np.random.default_rng(0).uniform([0, 0, 0], [90, 1, 1], size=(4, 6, 3))
    alpha, alpha_norm = prod_rules.truth(states)
    assert alpha.shape == alpha_norm.shape == (4, 6, 45)
    np.testing.assert_allclose(alpha_norm.sum(-1), 1.0)
    single_alpha, _ = prod_rules.truth(states[2, 3])
    np.testing.assert_array_equal(single_alpha, alpha[2, 3])
    mins, mins_norm = min_rules.truth(states)
    degrees = [p(states[..., n]) for n, p in enumerate(prod_rules.partitions)]
    for i, (k0, k1, k2) in enumerate(prod_rules.rule_words):
        np.testing.assert_allclose(alpha[..., i], degrees[0][..., k0] * degrees[1][..., k1] * degrees[2][..., k2])
        np.testing.assert_allclose(mins[..., i], np.minimum(np.minimum(degrees[0][..., k0], degrees[1][..., k1]), degrees[2][..., k2]))
    np.testing.assert_allclose(mins_norm.sum(-1), 1.0)


def test_truth_of_the_same_states_is_kept_read_only_and_others_recomputed():
    rules = fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:3])
    state, other = np.array([40.0, 0.3, 0.1]), np.array([60.0, 0.7, 0.2])
    first = rules.truth(state)
    again = rules.truth(state.copy())
    assert again[0] is first[0] and again[1] is first[1]  # the kept values
    with pytest.raises(ValueError, match="read-only"):
        first[1][0] = 1.0
    moved = rules.truth(other)
    assert not np.array_equal(moved[0], first[0])
    np.testing.assert_array_equal(rules.truth(state)[0], fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:3]).truth(state)[0])
    assert rules.truth(np.stack([state, other]))[0].shape == (2, 45)  # a batch of the same first row is its own key


def test_rule_base_prints_and_plots():
    rules = fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:3])
    lines = str(rules).splitlines()
    assert len(lines) == 45
    assert lines[0] == "R1: IF distance is VeryShort AND grass is Fast AND hill_height is Flat"
    assert lines[-1] == "R45: IF distance is VeryLong AND grass is Slow AND hill_height is High"
    assert "R31: IF distance is Long AND grass is Normal AND hill_height is Flat" in lines
    fig = rules.plot()
    assert len(fig.axes) == 3
    matplotlib.pyplot.close(fig)


def test_rule_base_rejects_bad_arguments():
    rules = fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:3])
    with pytest.raises(ValueError, match=r"states must have shape \(\.\.\., 3\)"):
        rules.truth([1.0, 2.0])
    with pytest.raises(ValueError, match="states must be finite"):
        rules.truth([np.nan, 0.5, 0.5])
    with pytest.raises(ValueError, match="centres must be .*increasing"):
        fuzzy.TriangularPartition([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"words must have shape \(2,\)"):
        fuzzy.TriangularPartition([0.0, 1.0], ["A"])
    with pytest.raises(ValueError, match="tnorm must be one of"):
        fuzzy.RuleBase(STRENGTH_AND_DIRECTION_WORDS[:1], tnorm="max")
