"""Membership functions and grid-partition rule bases (thesis §2.2.1, Eq. 2.2-2.4, 3.1-3.2).

Every membership function broadcasts over any batch shape of `x` and of its parameters.
"""

import numpy as np

from controllers.validation import finite_array, increasing, one_of


def triangular_partition(x, centres):
    """Degrees (..., K) of isosceles triangles in a strong partition with shoulders (Eq. 2.2, 2.3).

    Word k peaks at centres[k] and falls to 0 at its neighbours' centres; the first word is 1
    below centres[0] and the last is 1 above centres[-1], so the degrees of any x sum to 1.
    """
    return TriangularPartition(centres)(x)


def trapezoid(x, a, b, c, d):
    """Trapezoid: 0 below a, rising on [a, b], 1 on [b, c], falling on [c, d], 0 above d.

    a = b = -inf (or c = d = inf) gives a left (right) shoulder; a = b (c = d) gives a vertical edge.
    """
    x, a, b, c, d = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, a, b, c, d)))
    if np.any((a > b) | (b > c) | (c > d)):
        raise ValueError("trapezoid corners must satisfy a <= b <= c <= d")
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(x >= b, 1.0, (x - a) / (b - a))
        fall = np.where(x <= c, 1.0, (d - x) / (d - c))
    return np.clip(np.minimum(rise, fall), 0.0, 1.0)


def bell(x, a, b, c):
    """Generalised bell 1 / (1 + |(x - c)/a|^(2b)) (Eq. 3.2), with width a > 0 and slope b > 0."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if np.any(a <= 0) or np.any(b <= 0):
        raise ValueError("bell parameters a and b must be > 0")
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.abs((np.asarray(x, dtype=float) - c) / a) ** (2.0 * b))


def gaussian(x, c, sigma):
    """Gaussian exp(-((x - c)/sigma)^2 / 2), with sigma > 0."""
    sigma = np.asarray(sigma, dtype=float)
    if np.any(sigma <= 0):
        raise ValueError("gaussian sigma must be > 0")
    return np.exp(-0.5 * ((np.asarray(x, dtype=float) - c) / sigma) ** 2)


class TriangularPartition:
    """Named words of one input: isosceles triangles in a strong partition (Eq. 2.2, 2.3)."""

    def __init__(self, centres, words=None):
        self.centres = increasing("centres", centres)
        self.words = tuple(f"W{k + 1}" for k in range(self.centres.size)) if words is None else tuple(words)
        if len(self.words) != self.centres.size:
            raise ValueError(f"words must have shape ({self.centres.size},), one per centre, got {len(self.words)}")
        gaps = np.diff(self.centres)
        # mu_k = max(0, min(1 + (x - c_k) * left_k, 1 - (x - c_k) * right_k)); slope 0 makes a shoulder.
        self.left_slope = np.concatenate([[0.0], 1.0 / gaps])
        self.right_slope = np.concatenate([1.0 / gaps, [0.0]])

    @property
    def n_words(self):
        return self.centres.size

    def __call__(self, x):
        return _triangles(np.asarray(x, dtype=float)[..., None] - self.centres, self.left_slope, self.right_slope)


def _triangles(offset, left_slope, right_slope):
    """Triangle degrees from x - centre; a zero slope makes a shoulder."""
    return np.maximum(np.minimum(1.0 + offset * left_slope, 1.0 - offset * right_slope), 0.0)


_TNORMS = {"product": np.multiply, "min": np.minimum}


class RuleBase:
    """Grid partition of named inputs into rules "IF s1 is A AND s2 is B ..." (Eq. 2.4, 3.1).

    `variables` holds (name, centres, words) or (name, TriangularPartition) per input. Rules
    enumerate every combination of words, the last input varying fastest.
    """

    def __init__(self, variables, *, tnorm="product"):
        if len(variables) == 0:
            raise ValueError("variables must hold at least one (name, centres, words) entry")
        self.tnorm = one_of("tnorm", tnorm, _TNORMS)
        self.names = tuple(str(v[0]) for v in variables)
        self.partitions = tuple(v[1] if isinstance(v[1], TriangularPartition) else TriangularPartition(*v[1:])
                                for v in variables)
        sizes = [p.n_words for p in self.partitions]
        self.rule_words = np.indices(sizes).reshape(len(sizes), -1).T  # (n_rules, n_inputs) word index per input
        # All inputs' words evaluated at once: one flat array of centres and slopes, plus gather indices.
        self._input_of_word = np.repeat(np.arange(len(sizes)), sizes)
        self._centres = np.concatenate([p.centres for p in self.partitions])
        self._left_slope = np.concatenate([p.left_slope for p in self.partitions])
        self._right_slope = np.concatenate([p.right_slope for p in self.partitions])
        self._word_slices = [slice(start, start + size) for start, size in zip(np.cumsum([0] + sizes[:-1]), sizes)]
        self._combine = _TNORMS[tnorm]
        self._last_truth = None  # ((shape, bytes) of the states, (alpha, alpha_norm)) of the last truth()

    @property
    def n_inputs(self):
        return len(self.partitions)

    @property
    def n_rules(self):
        return self.rule_words.shape[0]

    def spec(self):
        """JSON-ready arguments that rebuild this rule base: RuleBase(**spec)."""
        return {"variables": [[name, part.centres.tolist(), list(part.words)]
                              for name, part in zip(self.names, self.partitions)],
                "tnorm": self.tnorm}

    def memberships(self, states):
        """Degrees of every word of every input, concatenated: shape (..., total words)."""
        states = finite_array("states", states, last_dim=self.n_inputs)
        return _triangles(states[..., self._input_of_word] - self._centres, self._left_slope, self._right_slope)

    def truth(self, states):
        """Truth values alpha (Eq. 3.1) and normalised alpha / sum(alpha), each (..., n_rules),
        read-only.

        With strong partitions some word of every input has a positive degree, so sum(alpha) > 0.
        The last states' values are kept: FQL asks again for the same states (its next state's
        value, then the next act) wherever every putt starts from the same place.
        """
        states = finite_array("states", states, last_dim=self.n_inputs)
        key = (states.shape, states.tobytes())
        if self._last_truth is not None and self._last_truth[0] == key:
            return self._last_truth[1]
        degrees = self.memberships(states)
        alpha = degrees[..., self._word_slices[0]]
        for words in self._word_slices[1:]:  # grid: combine with the next input's words, last fastest
            alpha = self._combine(alpha[..., :, None], degrees[..., None, words]).reshape(*alpha.shape[:-1], -1)
        values = alpha, alpha / alpha.sum(axis=-1, keepdims=True)
        for array in values:
            array.flags.writeable = False  # shared by every caller that asks for these states
        self._last_truth = key, values
        return values

    def rule_text(self, rule):
        """Rule `rule` as "IF distance is Long AND grass is Normal AND ..."."""
        terms = (f"{name} is {part.words[k]}"
                 for name, part, k in zip(self.names, self.partitions, self.rule_words[rule]))
        return "IF " + " AND ".join(terms)

    def describe(self):
        return "\n".join(f"R{i + 1}: {self.rule_text(i)}" for i in range(self.n_rules))

    __str__ = describe

    def __repr__(self):
        return f"RuleBase({', '.join(self.names)}; {self.n_rules} rules, tnorm={self.tnorm!r})"

    def plot(self, *, points=400):
        """Figure with one panel per input showing its word triangles."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(self.n_inputs, 1, figsize=(6, 1.8 * self.n_inputs), squeeze=False)
        for ax, name, part in zip(axes[:, 0], self.names, self.partitions):
            span = max(part.centres[-1] - part.centres[0], 1.0)
            x = np.linspace(part.centres[0] - 0.1 * span, part.centres[-1] + 0.1 * span, points)
            for word, degree in zip(part.words, part(x).T):
                ax.plot(x, degree, label=word)
            ax.set_ylabel(name)
            ax.set_ylim(-0.05, 1.05)
            ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small")
        fig.tight_layout()
        return fig
