"""ANFIS: first-order TSK model with bell MFs on a grid partition (thesis §2.2.4, §3.2-B; Jang 1993).

Premises: a, b, c of every bell MF, stored flat, input by input. Consequents: theta[i] =
[p_i, r_i] so that f_i = p_i . x + r_i (Eq. 2.12).

The thesis's presets refine each decision with a one-input model of 3 or 5 bells, learned online a
putt at a time. For arrays that small numpy's cost per call is most of the time, so `predict` and
`partial_fit` ("hybrid") take one sample of a one-input model in Python floats (`_OnePass`,
`_partial_fit_one`): the batch path's operations in the same order, its sums numpy's
(controllers.numpy_floats). The two give the same bits wherever numpy's power and log are the C
library's, as on CPUs without AVX-512 (tests/test_anfis.py compares them).
"""

import math
from dataclasses import dataclass

import numpy as np

from controllers import persistence
from controllers.numpy_floats import numpy_sum
from controllers.validation import finite_array, finite_scalar, in_interval, one_of, positive_int

MODES = ("hybrid", "gd", "lse_then_gd", "lse")
MIN_SLOPE = 1e-2  # floor on b; a is floored at 1e-3 of its input's range width
_HUGE = 1e300  # cap on |u|^(2b): far from c, mu = 1e-300 instead of an overflow
_TINY = np.finfo(float).tiny


@dataclass(slots=True)
class _Pass:
    """Intermediate values of one forward pass over a batch X (B, n_inputs)."""

    offset: np.ndarray  # x - c per MF, (B, n_mf_total)
    abs_u: np.ndarray  # |(x - c)/a|
    power: np.ndarray  # |u|^(2b)
    mu: np.ndarray  # layer 1, Eq. 3.2
    others: np.ndarray | float  # per rule and input: product of the rule's other MF degrees, (B, R, n_inputs)
    total: np.ndarray  # sum of w over rules, (B, 1)
    x_aug: np.ndarray  # [x, 1], (B, n_inputs + 1)
    regressors: np.ndarray  # [wbar_1 x, wbar_1, ..., wbar_R x, wbar_R], (B, R (n_inputs + 1)), Eq. 2.14
    y: np.ndarray  # layer 5, Eq. 2.13, (B,)


class ANFIS:
    """`ANFIS(n_inputs, n_mfs, input_ranges)`: n_mfs bells per input (int or one per input) spread evenly.

    mode selects the learning variant of §2.2.4-B: "hybrid" (LSE/RLS consequents + GD premises),
    "gd" (GD on all), "lse_then_gd" (one LSE pass, then GD on all; in `fit` only, online it is
    "gd"), "lse" (sequential LSE on all,
    premises linearised: an extended Kalman filter). `learning_rate` is the GD rate of `partial_fit`,
    `forgetting` the RLS factor lambda (Eq. 3.3), `s0` the initial covariance S0 = s0 I.
    """

    KIND = "ANFIS"

    def __init__(self, n_inputs, n_mfs, input_ranges, *, learning_rate=0.01, forgetting=1.0, s0=1e4, mode="hybrid"):
        self.n_inputs = positive_int("n_inputs", n_inputs)
        n_mfs = [n_mfs] * self.n_inputs if np.ndim(n_mfs) == 0 else list(n_mfs)
        if len(n_mfs) != self.n_inputs:
            raise ValueError(f"n_mfs must be an int or have shape ({self.n_inputs},), got {len(n_mfs)} values")
        self.n_mfs = tuple(positive_int("n_mfs", m) for m in n_mfs)
        ranges = finite_array("input_ranges", input_ranges)
        ranges = ranges.reshape(1, 2) if ranges.shape == (2,) and self.n_inputs == 1 else ranges
        if ranges.shape != (self.n_inputs, 2):
            raise ValueError(f"input_ranges must have shape ({self.n_inputs}, 2), got {ranges.shape}")
        if np.any(ranges[:, 1] <= ranges[:, 0]):
            raise ValueError(f"input_ranges must be non-empty (low < high) for every input, got {ranges.tolist()}")
        self.input_ranges = ranges
        self.learning_rate = in_interval("learning_rate", learning_rate, 0.0, np.inf, low_open=True)
        self.forgetting = in_interval("forgetting", forgetting, 0.0, 1.0, low_open=True)
        self.s0 = in_interval("s0", s0, 0.0, np.inf, low_open=True)
        self.mode = one_of("mode", mode, MODES)

        self._input_of_mf = np.repeat(np.arange(self.n_inputs), self.n_mfs)
        first_mf = np.concatenate([[0], np.cumsum(self.n_mfs)[:-1]])
        rule_mfs = np.indices(self.n_mfs).reshape(self.n_inputs, -1).T + first_mf  # (R, n_inputs) flat MF index
        self._rule_mfs = rule_mfs
        widths = ranges[:, 1] - ranges[:, 0]
        self._min_a = 1e-3 * widths[self._input_of_mf]
        self.theta = np.zeros((self.n_rules, self.n_inputs + 1))
        self.reset_premises()
        self.reset_covariance()

    @property
    def n_rules(self):
        return self._rule_mfs.shape[0]

    @property
    def n_mf_total(self):
        return self._input_of_mf.size

    @property
    def n_parameters(self):
        return 3 * self.n_mf_total + self.theta.size

    def reset_premises(self):
        """Spread the bells evenly over each range: c on a linspace, a = half the spacing, b = 2."""
        low, high = self.input_ranges.T
        self.c = np.concatenate([np.linspace(lo, hi, m) if m > 1 else [(lo + hi) / 2]
                                 for lo, hi, m in zip(low, high, self.n_mfs)])
        self.a = np.concatenate([np.full(m, (hi - lo) / (2 * max(m - 1, 1))) for lo, hi, m in zip(low, high, self.n_mfs)])
        self.b = np.full(self.n_mf_total, 2.0)

    def reset_covariance(self):
        """S = s0 I over the parameters estimated by least squares (consequents; all in "lse" mode)."""
        size = self.n_parameters if self.mode == "lse" else self.theta.size
        self.S = self.s0 * np.eye(size)

    def init_linear(self, slope, intercept):
        """Set every rule's f_i = slope . x + intercept, so the model starts as that linear map."""
        self.theta[:, :-1] = finite_array("slope", np.broadcast_to(slope, (self.n_inputs,)))
        self.theta[:, -1] = finite_scalar("intercept", intercept)

    def predict(self, X):
        """Output y (Eq. 2.13) for X of shape (..., n_inputs); returns shape (...)."""
        X = finite_array("X", X, last_dim=self.n_inputs)
        if X.shape == (1,):
            return np.float64(self._one_pass(X.item(), self.a.tolist(), self.b.tolist()).y)
        return self._forward(X.reshape(-1, self.n_inputs)).y.reshape(X.shape[:-1])[()]

    def rmse(self, X, y):
        X, y = self._batch(X, y)
        return float(np.sqrt(np.mean((y - self._forward(X).y) ** 2)))

    def error_gradient(self, X, y):
        """Gradients of E = sum (y - y_hat)^2 over a batch: {"a", "b", "c", "theta"} (Eq. 3.4, 3.5)."""
        X, y = self._batch(X, y)
        forward = self._forward(X)
        d_e_dy = -2.0 * (y - forward.y)
        grads = [_weighted_rows(d_e_dy, jacobian) for jacobian in self._premise_jacobians(forward)]
        return dict(zip("abc", grads), theta=_weighted_rows(d_e_dy, forward.regressors).reshape(self.theta.shape))

    def rls_update(self, x, y_desired):
        """RLS with forgetting on the consequents alone, premises fixed (Eq. 3.3); returns the prior output."""
        if self.mode == "lse":
            raise ValueError("rls_update needs a consequent-only covariance; mode 'lse' estimates all parameters, use partial_fit")
        x, y_desired = self._sample(x, y_desired)
        forward = self._forward(x[None])
        y_before = float(forward.y[0])
        self.theta += self._rls_step(forward.regressors[0], y_desired - y_before).reshape(self.theta.shape)
        return y_before

    def partial_fit(self, x, y_desired):
        """One online step on (x, y_desired) in the selected mode; returns the output before the step.

        "hybrid" (the thesis's mode): RLS with forgetting on the consequents (Eq. 3.3), then one GD
        step of rate learning_rate on the premises with the updated consequents (Eq. 3.4, 3.5).
        """
        x, y_desired = self._sample(x, y_desired)
        if self.mode == "hybrid" and self.n_inputs == 1:
            return self._partial_fit_one(x.item(), y_desired)
        forward = self._forward(x[None])
        y_before = float(forward.y[0])
        if self.mode == "lse":
            m = self.n_mf_total
            jacobian = np.concatenate([*self._premise_jacobians(forward), forward.regressors], axis=1)[0]
            self._apply_step(*np.split(self._rls_step(jacobian, y_desired - y_before), [m, 2 * m, 3 * m]))
            return y_before
        if self.mode == "hybrid":
            self.theta += self._rls_step(forward.regressors[0], y_desired - y_before).reshape(self.theta.shape)
            forward.y = (forward.regressors * self.theta.ravel()).sum(axis=1)
        # GD: delta = -eta dE/dparam with E = (y_d - y)^2, dE/dy = -2 (y_d - y).
        gain = 2.0 * self.learning_rate * (y_desired - forward.y[0])
        d_a, d_b, d_c = self._premise_jacobians(forward)
        d_theta = None if self.mode == "hybrid" else gain * forward.regressors[0]
        self._apply_step(gain * d_a[0], gain * d_b[0], gain * d_c[0], d_theta)
        return y_before

    def fit(self, X, y, *, epochs, validation_data=None, step_size=0.01, step_increase=1.1, step_decrease=0.9,
            error_goal=0.0):
        """Offline training as MATLAB's `anfis`; returns {"train_rmse", "check_rmse", "step_size"} per epoch.

        Each epoch: least squares for the consequents (every epoch in "hybrid", the first in
        "lse_then_gd"; a sequential pass over all parameters in "lse"), the errors, then a GD step of
        length step_size along the gradient (Jang's normalised step). The step grows by
        step_increase after 4 decreases in a row and shrinks by step_decrease after two up-down
        alternations. Stops at error_goal. Keeps the parameters of the epoch with the lowest checking
        RMSE (training RMSE without validation_data). Afterwards S is the RLS covariance of the data
        (except in "lse", whose S is that of its sequential pass).
        """
        X, y = self._batch(X, y)
        epochs = positive_int("epochs", epochs)
        if validation_data is not None:
            X_check, y_check = self._batch(*validation_data, names=("validation_data[0]", "validation_data[1]"))
        history = {"train_rmse": [], "check_rmse": [], "step_size": []}
        best_score, best = np.inf, None
        for epoch in range(epochs):
            if self.mode == "lse":
                for x_row, y_row in zip(X, y):
                    self.partial_fit(x_row, y_row)
            forward = self._forward(X)
            if self.mode == "hybrid" or (self.mode == "lse_then_gd" and epoch == 0):
                self.theta = np.linalg.lstsq(forward.regressors, y, rcond=None)[0].reshape(self.theta.shape)
                forward.y = (forward.regressors * self.theta.ravel()).sum(axis=1)
            train_rmse = float(np.sqrt(np.mean((y - forward.y) ** 2)))
            check_rmse = np.nan if validation_data is None else self.rmse(X_check, y_check)
            for key, value in zip(history, (train_rmse, check_rmse, step_size)):
                history[key].append(value)
            score = train_rmse if validation_data is None else check_rmse
            if score < best_score:
                best_score, best = score, (self.a.copy(), self.b.copy(), self.c.copy(), self.theta.copy())
            if train_rmse <= error_goal:
                break
            if self.mode != "lse":
                residual = y - forward.y
                descent = [_weighted_rows(residual, jacobian) for jacobian in self._premise_jacobians(forward)]  # -dE/d/2
                if self.mode != "hybrid":
                    descent.append(_weighted_rows(residual, forward.regressors).reshape(self.theta.shape))
                norm = np.sqrt(sum(np.sum(d ** 2) for d in descent))
                if norm > 0:
                    self._apply_step(*(step_size / norm * d for d in descent))
                step_size *= _step_factor(history["train_rmse"], step_increase, step_decrease)
        self.a, self.b, self.c, self.theta = best
        if self.mode != "lse":
            regressors = self._forward(X).regressors
            self.S = np.linalg.inv(regressors.T @ regressors + np.eye(self.theta.size) / self.s0)
        return {key: np.array(values) for key, values in history.items()}

    def _sample(self, x, y_desired):
        return finite_array("x", x, shape=(self.n_inputs,)), finite_scalar("y_desired", y_desired)

    def _batch(self, X, y, names=("X", "y")):
        X = finite_array(names[0], X, ndim=2)
        if X.shape[1] != self.n_inputs:
            raise ValueError(f"{names[0]} must have shape (n_samples, {self.n_inputs}), got {X.shape}")
        return X, finite_array(names[1], y, shape=(X.shape[0],))

    def _forward(self, X):
        offset = X[:, self._input_of_mf] - self.c
        abs_u = np.abs(offset / self.a)
        with np.errstate(over="ignore"):
            power = np.minimum(abs_u ** (2.0 * self.b), _HUGE)
        mu = 1.0 / (1.0 + power)
        if self.n_inputs == 1:  # one input: w = mu, no other degrees to multiply
            w, others = mu, 1.0
        else:
            degrees = mu[:, self._rule_mfs]  # (B, R, n_inputs)
            ones = np.ones(degrees.shape[:-1] + (1,))
            before = np.concatenate([ones, np.cumprod(degrees[..., :-1], axis=-1)], axis=-1)
            after = np.concatenate([np.cumprod(degrees[..., :0:-1], axis=-1)[..., ::-1], ones], axis=-1)
            w, others = before[..., -1] * degrees[..., -1], before * after  # layer 2, product T-norm
        total = np.maximum(w.sum(axis=1, keepdims=True), _TINY)
        x_aug = np.column_stack([X, np.ones(X.shape[0])])
        regressors = ((w / total)[:, :, None] * x_aug[:, None, :]).reshape(X.shape[0], -1)
        y = (regressors * self.theta.ravel()).sum(axis=1)
        return _Pass(offset, abs_u, power, mu, others, total, x_aug, regressors, y)

    def _one_pass(self, x: float, a: list, b: list) -> "_OnePass":
        """`_OnePass` of x, with the bells' a and b as lists."""
        return _OnePass(x, a, b, self.c.tolist(), self.theta.ravel().tolist())

    def _partial_fit_one(self, x: float, y_desired: float) -> float:
        """partial_fit in "hybrid" mode of one sample of a one-input model: `_rls_step`, then
        `_premise_jacobians` in Python floats, operation for operation, and `_apply_step`."""
        a, b = self.a.tolist(), self.b.tolist()
        one = self._one_pass(x, a, b)
        self.theta += self._rls_step(np.array(one.regressors), y_desired - one.y).reshape(self.theta.shape)
        theta = self.theta.ravel().tolist()
        y_after = one.output(theta)
        gain = 2.0 * self.learning_rate * (y_desired - y_after)
        d_a, d_b, d_c = [], [], []
        for k, (ak, bk) in enumerate(zip(a, b)):
            consequent = numpy_sum([x * theta[2 * k], 1.0 * theta[2 * k + 1]])
            dy_dmu = 0.0 + ((consequent - y_after) / one.total) * 1.0  # one input: a rule's degree is its bell's
            spread = dy_dmu * one.power[k] * (one.mu[k] * one.mu[k])
            log_u = math.log(one.abs_u[k] if one.abs_u[k] > 0 else 1.0)
            two_b, offset = 2.0 * bk, one.offset[k]
            d_a.append(gain * (spread * (two_b / ak)))
            d_b.append(gain * (-2.0 * spread * log_u))
            d_c.append(gain * (two_b * spread / (offset if offset != 0 else 1.0)))
        self._apply_step(np.array(d_a), np.array(d_b), np.array(d_c))
        return one.y

    def _premise_jacobians(self, forward):
        """dy/da, dy/db, dy/dc per sample, each (B, n_mf_total) (Eq. 3.4, 3.5; 0 at x = c)."""
        f = (forward.x_aug[:, None, :] * self.theta).sum(axis=-1)
        dy_dw = (f - forward.y[:, None]) / forward.total
        per_rule = (dy_dw[:, :, None] * forward.others).reshape(dy_dw.shape[0], -1)  # d/d(each rule's MF degree)
        dy_dmu = np.zeros((dy_dw.shape[0], self.n_mf_total))
        np.add.at(dy_dmu, (slice(None), self._rule_mfs.ravel()), per_rule)  # summed into each MF
        spread = dy_dmu * forward.power * forward.mu ** 2  # dy/dmu * mu (1 - mu), exact near x = c
        log_u = np.log(np.where(forward.abs_u > 0, forward.abs_u, 1.0))
        two_b = 2.0 * self.b
        return [spread * (two_b / self.a), -2.0 * spread * log_u,
                two_b * spread / np.where(forward.offset == 0, 1.0, forward.offset)]

    def _rls_step(self, regressor, error):
        """Sequential LSE with forgetting (Eq. 3.3): updates S, returns the parameter change."""
        s_h = (self.S * regressor).sum(axis=1)
        gain = s_h / (self.forgetting + (regressor * s_h).sum())
        self.S -= np.outer(gain, s_h)
        self.S /= self.forgetting
        return gain * error

    def _apply_step(self, d_a, d_b, d_c, d_theta=None):
        """Add steps to the premises (and consequents), keeping a and b above their floors."""
        self.a = np.maximum(self.a + d_a, self._min_a)
        self.b = np.maximum(self.b + d_b, MIN_SLOPE)
        self.c = self.c + d_c
        if d_theta is not None:
            self.theta += d_theta.reshape(self.theta.shape)

    def state_dict(self):
        return {"n_inputs": self.n_inputs, "n_mfs": list(self.n_mfs), "input_ranges": self.input_ranges.copy(),
                "learning_rate": self.learning_rate, "forgetting": self.forgetting, "s0": self.s0,
                "mode": self.mode, "a": self.a.copy(), "b": self.b.copy(), "c": self.c.copy(),
                "theta": self.theta.copy(), "S": self.S.copy()}

    def load_state_dict(self, state):
        """Restore the learned parameters (a, b, c, theta, S) of a model of the same structure."""
        m = (self.n_mf_total,)
        persistence.check_state(state, {"a": m, "b": m, "c": m, "theta": self.theta.shape, "S": self.S.shape})
        a, b = (finite_array(f"state[{k!r}]", state[k]) for k in "ab")
        if np.any(a <= 0) or np.any(b <= 0):
            raise ValueError("state['a'] and state['b'] must be > 0")
        self.a, self.b = a.copy(), b.copy()
        self.c = finite_array("state['c']", state["c"]).copy()
        self.theta = finite_array("state['theta']", state["theta"]).copy()
        self.S = finite_array("state['S']", state["S"]).copy()

    @classmethod
    def from_state_dict(cls, state):
        keys = ("n_inputs", "n_mfs", "input_ranges", "learning_rate", "forgetting", "s0", "mode")
        persistence.check_state(state, dict.fromkeys(keys))
        model = cls(state["n_inputs"], state["n_mfs"], state["input_ranges"],
                    **{k: state[k] for k in keys[3:]})
        model.load_state_dict(state)
        return model

    def save(self, path):
        persistence.save_state(path, self.state_dict(), kind=self.KIND)

    @classmethod
    def load(cls, path):
        return cls.from_state_dict(persistence.load_state(path, kind=cls.KIND))


class _OnePass:
    """`ANFIS._forward` (Eq. 2.12-2.14, 3.2) of one sample x of a one-input model, in Python floats: bells
    a, b, c, and the consequents theta flat (p_0, r_0, p_1, r_1, ...)."""

    __slots__ = ("offset", "abs_u", "power", "mu", "total", "regressors", "y")

    def __init__(self, x: float, a: list, b: list, c: list, theta: list):
        self.offset = [x - ck for ck in c]
        self.abs_u = [abs(offset / ak) for offset, ak in zip(self.offset, a)]
        self.power = [_capped_power(u, 2.0 * bk) for u, bk in zip(self.abs_u, b)]
        self.mu = [1.0 / (1.0 + power) for power in self.power]
        self.total = max(numpy_sum(self.mu), _TINY)
        self.regressors = []
        for w in self.mu:  # one input: a rule's degree is its bell's
            self.regressors += [w / self.total * x, w / self.total * 1.0]
        self.y = self.output(theta)

    def output(self, theta: list) -> float:
        return numpy_sum([r * t for r, t in zip(self.regressors, theta)])


def _capped_power(base: float, exponent: float) -> float:
    """min(base ** exponent, _HUGE): an overflow is capped, as numpy's inf is in `_forward`."""
    try:
        return min(base ** exponent, _HUGE)
    except OverflowError:
        return _HUGE


def _weighted_rows(weights, rows):
    """sum_k weights[k] rows[k] (weights @ rows) by elementwise products and numpy's fixed-order sum,
    not BLAS, whose kernels (FMA or not, blocking) differ from one CPU to another."""
    return (weights[:, None] * rows).sum(axis=0)


def _step_factor(errors, increase, decrease):
    """Jang's rule on the last five errors: 4 decreases -> increase; two up-down alternations -> decrease."""
    if len(errors) < 5:
        return 1.0
    signs = np.sign(np.diff(errors[-5:]))
    if np.all(signs < 0):
        return increase
    if np.all(signs != 0) and np.all(signs[1:] == -signs[:-1]):
        return decrease
    return 1.0
