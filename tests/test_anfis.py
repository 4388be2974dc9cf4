import math

import numpy as np
import pytest

from controllers.anfis import ANFIS


def random_model(rng, **kwargs):
    model = ANFIS(2, (2, 3), [[-1.0, 1.0], [0.0, 2.0]], **kwargs)
    model.a *= rng.uniform(0.7, 1.3, model.a.shape)
    model.b = rng.uniform(1.0, 3.0, model.b.shape)
    model.c += rng.normal(0.0, 0.1, model.c.shape)
    model.theta = rng.normal(size=model.theta.shape)
    return model


def central_differences(model, X, y, h=1e-6):
    def error():
        return np.sum((y - model.predict(X)) ** 2)

    grads = {}
    for name in ("a", "b", "c", "theta"):
        values = getattr(model, name).reshape(-1)  # a view: perturb in place
        grads[name] = np.zeros_like(values)
        for i, original in enumerate(values.copy()):
            step = h * max(1.0, abs(original))
            values[i] = original + step
            up = error()
            values[i] = original - step
            grads[name][i] = (up - error()) / (2 * step)
            values[i] = original
    return grads


@pytest.mark.parametrize("at_centre", [False, True])
def test_premise_gradients_match_central_differences(at_centre):
    rng = np.random.default_rng(7)
    model = random_model(rng)
    X = rng.uniform([-1, 0], [1, 2], size=(4, 2))
    if at_centre:  # x = c for one MF of each input: d mu/db and d mu/dc are 0 there
        X[:, 0], X[:, 1] = model.c[1], model.c[2 + rng.integers(3, size=4)]
    y = rng.normal(size=4)
    analytic, numeric = model.error_gradient(X, y), central_differences(model, X, y)
    for name in analytic:
        scale = np.maximum(np.abs(numeric[name]), 1e-3)
        np.testing.assert_array_less(np.abs(analytic[name].ravel() - numeric[name]) / scale, 1e-6, err_msg=name)
        assert np.all(np.isfinite(analytic[name]))


def test_rls_over_a_data_set_equals_batch_least_squares():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, size=(3000, 1))
    y = np.sin(2 * X[:, 0]) + 0.1 * rng.normal(size=3000)
    for s0 in (1e4, 1e8):
        model = ANFIS(1, 3, [-1.0, 1.0], forgetting=1.0, s0=s0)
        for x_row, y_row in zip(X, y):
            model.rls_update(x_row, y_row)
        A = model._forward(X).regressors
        # RLS from theta0 = 0, S0 = s0 I solves the ridge problem (A'A + I/s0) theta = A'y exactly.
        ridge = np.linalg.solve(A.T @ A + np.eye(A.shape[1]) / s0, A.T @ y)
        assert np.linalg.norm(model.theta.ravel() - ridge) / np.linalg.norm(ridge) < 1e-8
    # At s0 = 1e8 the ridge term is negligible for these well-covered data: plain least squares.
    least_squares = np.linalg.lstsq(A, y, rcond=None)[0]
    assert np.linalg.norm(model.theta.ravel() - least_squares) / np.linalg.norm(least_squares) < 1e-8


def test_forgetting_tracks_a_changed_target():
    rng = np.random.default_rng(1)
    models = {lam: ANFIS(1, 3, [0.0, 1.0], forgetting=lam) for lam in (1.0, 0.95)}
    for target in (lambda x: 2 * x, lambda x: 1 - x):
        for x in rng.uniform(size=(300, 1)):
            for model in models.values():
                model.rls_update(x, target(x[0]))
    grid = np.linspace(0, 1, 21)[:, None]
    errors = {lam: model.rmse(grid, 1 - grid[:, 0]) for lam, model in models.items()}
    assert errors[0.95] < 0.05 < errors[1.0]


def test_jang_example1_restarts_beat_the_mlp_bound():
    """Which basin 250 epochs reach depends on rounding: a start moved by 1e-6, or another LAPACK
    kernel for the least squares, lands anywhere from 2e-3 to 2.8e-2, about one start in five in a
    local minimum near 2.1e-2 (`scripts/jang_example1.py --starts 10` under 6 kernel settings,
    `--starts 30` under 4, docs/RESULTS.md). So this asserts what held in every fit with margin: every
    start at least halves its first epoch's error (worst: 0.105 to 0.028), and the best of 10 is
    below 1e-2 (worst: 5.4e-3), against 1.86e-2 for the best of 10 L-BFGS starts of the 2-18-1 MLP
    on the development machine."""
    grid = np.linspace(-10.0, 10.0, 11)
    X = np.array(np.meshgrid(grid, grid, indexing="ij")).reshape(2, -1).T
    y = np.prod(np.sinc(X / np.pi), axis=1)
    rng = np.random.default_rng(0)
    errors = []
    for restart in range(10):
        model = ANFIS(2, 4, [[-10.0, 10.0], [-10.0, 10.0]])
        assert (model.n_rules, model.n_parameters) == (16, 72)
        if restart:
            model.c += rng.normal(0.0, 1e-6, model.c.shape)
        history = model.fit(X, y, epochs=250, step_size=0.1)
        first = history["train_rmse"][0]
        assert first > 0.1  # LSE on the evenly spread bells
        errors.append(model.rmse(X, y))
        assert errors[-1] == pytest.approx(history["train_rmse"].min())  # the lowest epoch is kept
        assert errors[-1] < 0.5 * first
    assert min(errors) < 1e-2


def test_fit_step_size_rule_error_goal_and_checking_data():
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, size=(80, 1))
    y = np.tanh(3 * X[:, 0])
    model = ANFIS(1, 3, [-1.0, 1.0])
    history = model.fit(X, y, epochs=12, step_size=0.01)
    rmse, steps = history["train_rmse"], history["step_size"]
    assert np.all(np.diff(rmse) < 0)  # a smooth problem: every epoch improves
    np.testing.assert_allclose(steps[:5], 0.01)
    np.testing.assert_allclose(steps[5:], 0.01 * 1.1 ** np.arange(1, 8))  # x1.1 after each run of 4 decreases
    assert np.all(np.isnan(history["check_rmse"]))

    goal = ANFIS(1, 3, [-1.0, 1.0]).fit(X, y, epochs=200, error_goal=rmse[3])
    assert goal["train_rmse"].size == 4

    X_check = rng.uniform(-1, 1, size=(40, 1))
    checked = ANFIS(1, 3, [-1.0, 1.0])
    history = checked.fit(X, y + 0.3 * rng.normal(size=80), epochs=60, step_size=0.2,
                          validation_data=(X_check, np.tanh(3 * X_check[:, 0])))
    assert checked.rmse(X_check, np.tanh(3 * X_check[:, 0])) == pytest.approx(history["check_rmse"].min())


@pytest.mark.parametrize("mode", ["hybrid", "gd", "lse_then_gd", "lse"])
def test_every_mode_learns_offline_and_online(mode):
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 1, size=(200, 1))
    y = np.sqrt(X[:, 0])
    offline = ANFIS(1, 3, [0.0, 1.0], mode=mode)
    history = offline.fit(X, y, epochs=30, step_size=0.05)
    assert history["train_rmse"].min() < 0.5 * np.sqrt(np.mean(y ** 2))
    online = ANFIS(1, 3, [0.0, 1.0], mode=mode, learning_rate=0.05, forgetting=0.99)
    start = online.rmse(X, y)
    for x_row, y_row in zip(X, y):
        online.partial_fit(x_row, y_row)
    assert online.rmse(X, y) < 0.3 * start


def test_premises_stay_valid_even_at_the_centres():
    model = ANFIS(1, 3, [0.0, 1.0], learning_rate=50.0)
    for x in np.tile(model.c, 30):
        model.partial_fit([x], 10.0 * x)
        model.partial_fit([x + 1e-12], -3.0)
    assert np.all(model.a > 0) and np.all(model.b > 0)
    assert all(np.all(np.isfinite(v)) for v in (model.a, model.b, model.c, model.theta, model.S))
    assert np.isfinite(model.predict([0.5]))


def test_init_linear_and_batch_predict():
    model = ANFIS(2, (3, 2), [[0.0, 1.0], [-1.0, 1.0]])
    model.init_linear([2.0, -1.0], 0.5)
    X = np.random.default_rng(4).uniform(-3, 3, size=(5, 7, 2))
    np.testing.assert_allclose(model.predict(X), 2 * X[..., 0] - X[..., 1] + 0.5)
    assert model.predict(X).shape == (5, 7) and np.ndim(model.predict(X[0, 0])) == 0
    one = ANFIS(1, 5, [0.0, 1.0])
    one.init_linear(1.0, 0.0)
    np.testing.assert_allclose(one.predict(np.linspace(0, 1, 9)[:, None]), np.linspace(0, 1, 9))


def test_state_dict_and_file_round_trip(tmp_path):
    rng = np.random.default_rng(5)
    model = random_model(rng, forgetting=0.97, mode="lse")
    for x in rng.uniform([-1, 0], [1, 2], size=(20, 2)):
        model.partial_fit(x, x.sum())
    model.save(tmp_path / "anfis.npz")
    loaded = ANFIS.load(tmp_path / "anfis.npz")
    X = rng.uniform([-1, 0], [1, 2], size=(6, 2))
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
    np.testing.assert_array_equal(loaded.S, model.S)
    assert (loaded.mode, loaded.forgetting, loaded.n_mfs) == ("lse", 0.97, (2, 3))
    with pytest.raises(ValueError, match=r"state\['theta'\] must have shape \(6, 3\)"):
        loaded.load_state_dict({**model.state_dict(), "theta": np.zeros((5, 3))})


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="n_mfs must be an integer >= 1"):
        ANFIS(1, 0, [0.0, 1.0])
    with pytest.raises(ValueError, match=r"n_mfs must be an int or have shape \(2,\)"):
        ANFIS(2, (2, 2, 2), [[0, 1], [0, 1]])
    with pytest.raises(ValueError, match="input_ranges must be non-empty"):
        ANFIS(1, 3, [1.0, 1.0])
    with pytest.raises(ValueError, match=r"input_ranges must have shape \(2, 2\)"):
        ANFIS(2, 3, [0.0, 1.0])
    with pytest.raises(ValueError, match=r"forgetting must lie in \(0.0, 1.0\]"):
        ANFIS(1, 3, [0.0, 1.0], forgetting=1.5)
    with pytest.raises(ValueError, match="mode must be one of"):
        ANFIS(1, 3, [0.0, 1.0], mode="newton")
    model = ANFIS(2, 3, [[0.0, 1.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="X must be finite"):
        model.predict([np.nan, 0.0])
    with pytest.raises(ValueError, match=r"X must have shape \(\.\.\., 2\)"):
        model.predict([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"x must have shape \(2,\)"):
        model.partial_fit([0.0], 1.0)
    with pytest.raises(ValueError, match="y_desired must be a finite number"):
        model.partial_fit([0.0, 0.0], np.inf)
    with pytest.raises(ValueError, match=r"y must have shape \(3,\)"):
        model.fit(np.zeros((3, 2)), np.zeros(4), epochs=1)
    with pytest.raises(ValueError, match="rls_update"):
        ANFIS(1, 3, [0.0, 1.0], mode="lse").rls_update([0.5], 1.0)


def numpy_is_libm(u, exponents):
    """Whether numpy's log and power of these give the C library's (math's) bits."""
    for value, exponent in zip(u.tolist(), exponents.tolist()):
        try:
            power = value ** exponent
        except OverflowError:
            power = np.inf
        with np.errstate(over="ignore"):
            if np.power(value, exponent) != power or (value > 0 and np.log(value) != math.log(value)):
                return False
    return True


def batch_hybrid_step(model, x, y_desired):
    """partial_fit's "hybrid" step through the batch path (`_forward` and its kin) on one sample."""
    forward = model._forward(np.array([[x]]))
    y_before = float(forward.y[0])
    model.theta += model._rls_step(forward.regressors[0], y_desired - y_before).reshape(model.theta.shape)
    forward.y = (forward.regressors * model.theta.ravel()).sum(axis=1)
    gain = 2.0 * model.learning_rate * (y_desired - forward.y[0])
    d_a, d_b, d_c = model._premise_jacobians(forward)
    model._apply_step(gain * d_a[0], gain * d_b[0], gain * d_c[0])
    return y_before


@pytest.mark.parametrize("n_mfs", [1, 3, 5, 8])
def test_one_sample_path_is_the_batch_path(n_mfs):
    """predict and partial_fit of one sample of a one-input model run in Python floats (_OnePass): the same
    numbers as the batch path, bit for bit where numpy's power and log are the C library's (no AVX-512
    kernels), and within rounding otherwise. The samples include x at a bell's centre and far outside."""
    rng = np.random.default_rng(n_mfs)
    fast, batch = (ANFIS(1, n_mfs, [0.0, 1.0], learning_rate=0.2, forgetting=0.98, s0=1e3) for _ in range(2))
    for model in (fast, batch):
        model.init_linear(0.8, 0.1)
    libm = True
    for step in range(300):
        x = float(rng.choice([rng.uniform(-0.5, 1.5), 0.0, 0.5, 1.0, 40.0]))
        y = float(rng.normal())
        libm &= numpy_is_libm(np.abs((x - batch.c) / batch.a), 2.0 * batch.b)
        predicted = (fast.predict([x]), batch.predict([[x]])[0])
        before = (fast.partial_fit([x], y), batch_hybrid_step(batch, x, y))
        for name, pair in (("predict", predicted), ("partial_fit", before), *((k, (getattr(fast, k), getattr(batch, k)))
                                                                             for k in ("a", "b", "c", "theta", "S"))):
            if libm:
                assert np.asarray(pair[0]).tobytes() == np.asarray(pair[1]).tobytes(), (name, step)
            else:
                np.testing.assert_allclose(pair[0], pair[1], rtol=1e-9, atol=1e-12, err_msg=name)
    assert isinstance(predicted[0], np.float64)
