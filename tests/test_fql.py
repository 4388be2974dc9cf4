import numpy as np
import pytest

from controllers.fql import FuzzyQLearner
from controllers.fuzzy import RuleBase


class ScriptedRng:
    """Stands in for numpy.random.Generator: FuzzyQLearner.choose_local draws one
    rng.random((n_firing_rules, J + 2)) per act, columns [explore?, random j, tie-break noise per j]."""

    def __init__(self, *draws):
        self.draws = list(draws)

    def random(self, shape):
        draw = np.asarray(self.draws.pop(0), dtype=float)
        assert draw.shape == shape
        return draw


def two_rule_learner(**kwargs):
    rules = RuleBase([("distance", [0.0, 1.0], ["Near", "Far"])])
    return FuzzyQLearner(rules, [[0.0, 10.0], [20.0, 30.0]], **kwargs)


def test_two_rules_two_actions_by_hand():
    learner = two_rule_learner(learning_rate=0.5, discount=0.9, epsilon=0.0, trace_decay=0.5)
    np.testing.assert_array_equal(learner.q, 0.0)
    # s = 0.25: alpha_norm = [0.75, 0.25]; s' = 0.5: alpha_norm' = [0.5, 0.5]. gamma*lambda = 0.45.
    # Update 1. All q = 0, so ties: the noise picks j = (1, 0), i.e. singletons 10 and 20.
    #   a = 0.75*10 + 0.25*20 = 12.5, Q = 0, V*(s') = 0, dQ = 1 + 0.9*0 - 0 = 1.
    #   e[0,1] = 0.75, e[1,0] = 0.25; q += 0.5*1*e -> q[0,1] = 0.375, q[1,0] = 0.125.
    action, info = learner.act([0.25], ScriptedRng([[0.5, 0.0, 0.1, 0.9], [0.5, 0.0, 0.9, 0.1]]))
    assert action == 12.5 and info["q"] == 0.0
    np.testing.assert_array_equal(info["rules"], [0, 1])
    np.testing.assert_array_equal(info["local"], [1, 0])
    np.testing.assert_array_equal(info["alpha_norm"], [0.75, 0.25])
    assert learner.update(1.0, [0.5], terminal=False) == 1.0
    np.testing.assert_allclose(learner.q, [[0.0, 0.375], [0.125, 0.0]], rtol=1e-15)
    # Update 2. Greedy without ties: j = (1, 0) again, a = 12.5.
    #   Q = 0.75*0.375 + 0.25*0.125 = 0.3125; V*(s') = 0.5*0.375 + 0.5*0.125 = 0.25.
    #   dQ = -1 + 0.9*0.25 - 0.3125 = -1.0875.
    #   e[0,1] = 0.45*0.75 + 0.75 = 1.0875, e[1,0] = 0.45*0.25 + 0.25 = 0.3625.
    #   q[0,1] = 0.375 + 0.5*(-1.0875)*1.0875 = -0.216328125; q[1,0] = 0.125 - 0.54375*0.3625 = -0.072109375.
    action, info = learner.act([0.25], ScriptedRng([[0.5, 0.0, 0.9, 0.1], [0.5, 0.0, 0.1, 0.9]]))
    assert action == 12.5 and info["q"] == pytest.approx(0.3125, rel=1e-15)
    assert learner.update(-1.0, [0.5], terminal=False) == pytest.approx(-1.0875, rel=1e-15)
    np.testing.assert_allclose(learner.q, [[0.0, -0.216328125], [-0.072109375, 0.0]], rtol=1e-14)
    np.testing.assert_allclose(learner.traces, [[0.0, 1.0875], [0.3625, 0.0]], rtol=1e-15)
    # Update 3, terminal. Greedy: j = (0, 1), a = 0.25*30 = 7.5, Q = 0, V* = 0, dQ = 1.
    #   e = 0.45*e + chosen: e[0,0] = 0.75, e[0,1] = 0.489375, e[1,0] = 0.163125, e[1,1] = 0.25.
    action, _ = learner.act([0.25], ScriptedRng([[0.5, 0.0, 0.5, 0.5], [0.5, 0.0, 0.5, 0.5]]))
    assert action == 7.5
    assert learner.update(1.0, [0.5], terminal=True) == 1.0
    np.testing.assert_allclose(learner.q, [[0.375, 0.028359375], [0.009453125, 0.125]], rtol=1e-13)


def test_zero_trace_decay_equals_plain_fql_exactly():
    rules = RuleBase([("x", [0.0, 0.5, 1.0], ["L", "M", "H"]), ("y", [-1.0, 1.0], ["N", "P"])])
    learner = FuzzyQLearner(rules, np.linspace(-1, 1, 4), learning_rate=0.3, discount=0.8, epsilon=0.3,
                            epsilon_decay=0.9, trace_decay=0.0)
    plain_q = np.zeros((rules.n_rules, 4))
    rng, world = np.random.default_rng(1), np.random.default_rng(2)
    for _ in range(5):
        for step in range(30):
            state, next_state = world.uniform([0, -1], [1, 1], size=(2, 2))
            reward, terminal = world.normal(), step == 29
            _, info = learner.act(state, rng)
            # Plain one-step FQL: only the chosen q_ij move, by beta * dQ * alpha_norm_i. The sums run
            # over the firing rules in the learner's order (elementwise, not BLAS: the same bits anywhere).
            alpha_next = rules.truth(next_state)[1]
            firing = np.flatnonzero(alpha_next)
            plain_value = 0.0 if terminal else (alpha_next[firing] * plain_q[firing].max(axis=1)).sum()
            chosen, weights = (info["rules"], info["local"]), info["alpha_norm"][info["rules"]]
            delta = reward + 0.8 * plain_value - (weights * plain_q[chosen]).sum()
            plain_q[chosen] += 0.3 * delta * weights
            learner.update(reward, next_state, terminal)
            np.testing.assert_array_equal(learner.q, plain_q)
        learner.end_episode()
    assert learner.epsilon == pytest.approx(0.3 * 0.9 ** 5)
    assert np.any(plain_q != 0)


def test_eep_explores_with_epsilon_and_breaks_ties_at_random():
    learner = two_rule_learner(epsilon=0.2)
    rng, both = np.random.default_rng(3), np.arange(2)
    ties = np.array([learner.choose_local(rng, both) for _ in range(4000)])
    assert abs(ties.mean() - 0.5) < 0.03  # all q = 0: either singleton, evenly
    learner.q[:] = [[1.0, 0.0], [0.0, 1.0]]
    picks = np.array([learner.choose_local(rng, both) for _ in range(4000)])
    non_greedy = np.mean(picks != [0, 1], axis=0)
    np.testing.assert_allclose(non_greedy, 0.2 / 2, atol=0.02)  # random j hits the greedy one half the time
    np.testing.assert_array_equal(learner.choose_local(rng, both, explore=False), [0, 1])


def test_only_firing_rules_choose():
    rules = RuleBase([("x", [0.0, 1.0, 2.0], ["L", "M", "H"]), ("y", [0.0, 1.0], ["N", "P"])])
    learner = FuzzyQLearner(rules, [-1.0, 1.0])
    action, info = learner.act([0.5, 1.0], np.random.default_rng(0))  # x: L .5 / M .5, y: P 1
    np.testing.assert_array_equal(info["rules"], [1, 3])  # (L, P) and (M, P)
    assert info["alpha_norm"].shape == (6,) and action in (-1.0, 0.0, 1.0)


def test_end_episode_decays_epsilon_and_clears_traces():
    learner = two_rule_learner(epsilon=0.5, epsilon_decay=0.5, trace_decay=0.9)
    learner.act([0.3], np.random.default_rng(0))
    learner.update(1.0, [0.3], terminal=False)
    assert np.any(learner.traces != 0)
    learner.end_episode()
    assert learner.epsilon == 0.25 and np.all(learner.traces == 0)
    with pytest.raises(RuntimeError, match="act"):
        learner.update(1.0, [0.3], terminal=False)


def test_state_dict_and_file_round_trip(tmp_path):
    learner = two_rule_learner(epsilon=0.4, trace_decay=0.7)
    rng = np.random.default_rng(5)
    for _ in range(10):
        learner.act([rng.uniform()], rng)
        learner.update(rng.normal(), [rng.uniform()], terminal=False)
    learner.save(tmp_path / "fql.npz")
    loaded = FuzzyQLearner.load(tmp_path / "fql.npz")
    np.testing.assert_array_equal(loaded.q, learner.q)
    np.testing.assert_array_equal(loaded.traces, learner.traces)
    assert loaded.rule_base.describe() == learner.rule_base.describe()
    assert (loaded.epsilon, loaded.trace_decay) == (learner.epsilon, learner.trace_decay)
    fresh = two_rule_learner()
    fresh.load_state_dict(learner.state_dict())
    np.testing.assert_array_equal(fresh.q, learner.q)
    with pytest.raises(ValueError, match=r"state\['q'\] must have shape \(2, 2\)"):
        fresh.load_state_dict({**learner.state_dict(), "q": np.zeros(3)})


def test_bad_arguments_are_named():
    rules = RuleBase([("distance", [0.0, 1.0], ["Near", "Far"])])
    with pytest.raises(ValueError, match=r"actions must have shape \(J,\) or \(n_rules=2, J\)"):
        FuzzyQLearner(rules, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="actions must be finite"):
        FuzzyQLearner(rules, [0.0, np.nan])
    with pytest.raises(ValueError, match=r"epsilon must lie in \[0.0, 1.0\]"):
        FuzzyQLearner(rules, [0.0, 1.0], epsilon=1.5)
    with pytest.raises(ValueError, match="learning_rate"):
        FuzzyQLearner(rules, [0.0, 1.0], learning_rate=0.0)
    learner = FuzzyQLearner(rules, [0.0, 1.0])
    with pytest.raises(ValueError, match="states must be finite"):
        learner.act([np.nan], np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"state must have shape \(1,\)"):
        learner.act([[0.1], [0.2]], np.random.default_rng(0))
