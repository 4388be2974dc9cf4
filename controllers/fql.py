"""Fuzzy Q-Learning with eligibility traces (thesis §2.2.3, Eq. 2.7-2.10; Jouffe 1998)."""

import numpy as np

from controllers import persistence
from controllers.fuzzy import RuleBase
from controllers.numpy_floats import numpy_sum
from controllers.validation import finite_array, finite_scalar, in_interval


class FuzzyQLearner:
    """Rules "IF s is L_i THEN a_i1 with q_i1 OR ... OR a_iJ with q_iJ" (Eq. 2.7), q starting at 0.

    `actions` holds J singletons shared by every rule, shape (J,), or one set per rule,
    shape (n_rules, J). `trace_decay` is lambda; 0 gives plain one-step FQL.
    """

    KIND = "FuzzyQLearner"

    def __init__(self, rule_base, actions, *, learning_rate=0.1, discount=1.0, epsilon=0.01,
                 epsilon_decay=1.0, trace_decay=0.0):
        self.rule_base = rule_base
        n_rules = rule_base.n_rules
        actions = finite_array("actions", actions)
        if actions.ndim == 1 and actions.size >= 1:
            actions = np.tile(actions, (n_rules, 1))
        if actions.ndim != 2 or actions.shape[0] != n_rules or actions.shape[1] < 1:
            raise ValueError(f"actions must have shape (J,) or (n_rules={n_rules}, J) with J >= 1, got {actions.shape}")
        self.actions = actions
        self.learning_rate = in_interval("learning_rate", learning_rate, 0.0, np.inf, low_open=True)
        self.discount = in_interval("discount", discount, 0.0, 1.0)
        self.epsilon = in_interval("epsilon", epsilon, 0.0, 1.0)
        self.epsilon_decay = in_interval("epsilon_decay", epsilon_decay, 0.0, 1.0, low_open=True)
        self.trace_decay = in_interval("trace_decay", trace_decay, 0.0, 1.0)
        self.q = np.zeros_like(actions)
        self.traces = np.zeros_like(actions)
        self._pending = None  # (firing rules, their local indices, their alpha_norm, global Q) of the last act()
        self._firing_of = None  # _firing's last (alpha_norm, rules, weights)

    @property
    def n_actions(self):
        return self.actions.shape[1]

    def choose_local(self, rng, rules, *, explore=True):
        """EEP for each rule in `rules`: a random j with probability epsilon, else argmax_j q_ij, random ties.

        In Python floats: a rule base fires a few rules at a time, and numpy's cost per call would be most
        of the time."""
        n_actions, epsilon = self.n_actions, self.epsilon
        draws = rng.random((rules.size, n_actions + 2)).tolist()  # [explore?, random j, tie-break noise per j]
        local = []
        for q_row, draw in zip(self.q[rules].tolist(), draws):
            if explore and draw[0] < epsilon:
                local.append(int(draw[1] * n_actions))
                continue
            best = max(q_row)
            ties = [j for j, q in enumerate(q_row) if q == best]
            # the tie with the largest noise, the first of equals (np.argmax)
            local.append(ties[0] if len(ties) == 1 else max(ties, key=lambda j: draw[2 + j]))
        return np.array(local, dtype=np.intp)

    def act(self, state, rng, *, explore=True):
        """Global action a(s) and Q(s, a) (Eq. 2.9); remembered for update().

        Only firing rules (alpha > 0) choose; info holds "rules" (their indices), "local" (the
        singleton index each chose), "alpha_norm" (all rules) and "q" (the global Q). The weighted
        sums are numpy's (controllers.numpy_floats) on Python floats.
        """
        alpha_norm, rules, weights = self._firing(state)
        local = self.choose_local(rng, rules, explore=explore)
        chosen = list(zip(weights, rules.tolist(), local.tolist()))
        action = np.float64(numpy_sum([w * self.actions.item(i, j) for w, i, j in chosen]))
        q = np.float64(numpy_sum([w * self.q.item(i, j) for w, i, j in chosen]))
        self._pending = (rules, local, alpha_norm[rules], q)
        return action, {"rules": rules, "local": local, "alpha_norm": alpha_norm, "q": q}

    def value(self, state):
        """V*(s) = sum_i alpha_norm_i max_j q_ij."""
        _, rules, weights = self._firing(state)
        return np.float64(numpy_sum([w * max(q_row) for w, q_row in zip(weights, self.q[rules].tolist())]))

    def _firing(self, state):
        """(alpha_norm, the firing rules, their alpha_norm as floats) of one state; kept for the rule base's
        kept truth values (RuleBase.truth), which come back for the same state every putt on a green."""
        _, alpha_norm = self.rule_base.truth(state)
        if self._firing_of is not None and self._firing_of[0] is alpha_norm:
            return self._firing_of
        if alpha_norm.ndim != 1:
            raise ValueError(f"state must have shape ({self.rule_base.n_inputs},), one state, got {np.shape(state)}")
        rules = np.flatnonzero(alpha_norm)
        self._firing_of = (alpha_norm, rules, alpha_norm[rules].tolist())
        return self._firing_of

    def update(self, reward, next_state, terminal):
        """TD step on the last act(): dQ = r + gamma V*(s') - Q(s, a), V* = 0 if terminal (Eq. 2.10).

        Traces: e <- gamma lambda e, plus alpha_norm_i at each chosen j_i; then q <- q + beta dQ e.
        Returns the TD error.
        """
        if self._pending is None:
            raise RuntimeError("update() needs a preceding act()")
        reward = finite_scalar("reward", reward)
        rules, local, weights, q = self._pending
        next_value = 0.0 if terminal else self.value(next_state)
        td_error = reward + self.discount * next_value - q
        self.traces *= self.discount * self.trace_decay
        self.traces[rules, local] += weights
        self.q += (self.learning_rate * td_error) * self.traces
        self._pending = None
        return td_error

    def end_episode(self):
        """Decay epsilon by epsilon_decay and clear the traces."""
        self.epsilon *= self.epsilon_decay
        self.traces.fill(0.0)
        self._pending = None

    def state_dict(self):
        return {"rule_base": self.rule_base.spec(), "actions": self.actions.copy(), "q": self.q.copy(),
                "traces": self.traces.copy(), "learning_rate": self.learning_rate, "discount": self.discount,
                "epsilon": self.epsilon, "epsilon_decay": self.epsilon_decay, "trace_decay": self.trace_decay}

    def load_state_dict(self, state):
        """Restore q, traces and epsilon from `state`; its actions must equal this learner's."""
        shape = self.actions.shape
        persistence.check_state(state, {"actions": shape, "q": shape, "traces": shape, "epsilon": None})
        if not np.array_equal(state["actions"], self.actions):
            raise ValueError("state['actions'] differ from this learner's actions")
        self.q = finite_array("state['q']", state["q"]).copy()
        self.traces = finite_array("state['traces']", state["traces"]).copy()
        self.epsilon = in_interval("state['epsilon']", state["epsilon"], 0.0, 1.0)
        self._pending = None

    @classmethod
    def from_state_dict(cls, state):
        persistence.check_state(state, {"rule_base": None, "actions": None, "learning_rate": None,
                                        "discount": None, "epsilon_decay": None, "trace_decay": None})
        learner = cls(RuleBase(**state["rule_base"]), state["actions"], learning_rate=state["learning_rate"],
                      discount=state["discount"], epsilon_decay=state["epsilon_decay"],
                      trace_decay=state["trace_decay"])
        learner.load_state_dict(state)
        return learner

    def save(self, path):
        persistence.save_state(path, self.state_dict(), kind=self.KIND)

    @classmethod
    def load(cls, path):
        return cls.from_state_dict(persistence.load_state(path, kind=cls.KIND))
