"""Jang (1993) Example 1: ANFIS against an MLP of about the same size on sinc(x) sinc(y).

    .venv/bin/python scripts/jang_example1.py [--epochs 250] [--restarts 10] [--seed 0] [--starts 1]

Data: the 121 points of the 11 x 11 grid over [-10, 10]^2, sinc(t) = sin(t)/t. ANFIS: 4 bell
MFs per input, 16 rules, 72 parameters, hybrid training (LSE + GD with Jang's step rule).
MLP: 2-18-1 with tanh, 73 parameters, L-BFGS on the squared error from several random starts
(--restarts 0: no MLP). Writes docs/figures/jang_example1.png and prints the RMSE per epoch.
The fit is chaotic: which basin it reaches depends on rounding. --starts N also fits from N - 1
starts whose centres are moved by N(0, 1e-6) (drawn from --seed, as in tests/test_anfis.py) and
prints the lowest, median and highest RMSE of the N.
"""

import argparse
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from controllers.anfis import ANFIS

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "jang_example1.png"
HIDDEN = 18


def sinc_grid():
    grid = np.linspace(-10.0, 10.0, 11)
    X = np.array(np.meshgrid(grid, grid, indexing="ij")).reshape(2, -1).T
    sinc = np.sinc(X / np.pi)  # numpy's sinc is sin(pi t)/(pi t)
    return X, sinc[:, 0] * sinc[:, 1]


def train_anfis(X, y, epochs, step_size=0.1, centre_shift=0.0):
    model = ANFIS(2, 4, [[-10.0, 10.0], [-10.0, 10.0]])
    model.c += centre_shift
    return model, model.fit(X, y, epochs=epochs, step_size=step_size)


def moved_starts(X, y, epochs, starts, rng):
    """Best training RMSE of the even start and of starts - 1 starts with centres moved by N(0, 1e-6)."""
    return np.array([train_anfis(X, y, epochs, centre_shift=rng.normal(0.0, 1e-6, 8) if i else 0.0)[0].rmse(X, y)
                     for i in range(starts)])


def _mlp_unpack(params):
    w1 = params[: 2 * HIDDEN].reshape(2, HIDDEN)
    b1 = params[2 * HIDDEN: 3 * HIDDEN]
    w2 = params[3 * HIDDEN: 4 * HIDDEN]
    return w1, b1, w2, params[4 * HIDDEN]


def mlp_predict(params, X):
    w1, b1, w2, b2 = _mlp_unpack(params)
    return np.tanh(X @ w1 + b1) @ w2 + b2


def _mlp_loss_and_grad(params, X, y):
    w1, b1, w2, b2 = _mlp_unpack(params)
    hidden = np.tanh(X @ w1 + b1)
    residual = hidden @ w2 + b2 - y
    d_hidden = np.outer(residual, w2) * (1.0 - hidden ** 2)
    grad = np.concatenate([(X.T @ d_hidden).ravel(), d_hidden.sum(0), hidden.T @ residual, [residual.sum()]])
    return 0.5 * residual @ residual, grad


def train_mlp(X, y, restarts, rng, max_iter=5000):
    """Best of `restarts` L-BFGS runs from Glorot-like random starts, inputs scaled to [-1, 1]."""
    best = None
    for _ in range(restarts):
        start = np.concatenate([rng.normal(0, 1.0, 2 * HIDDEN), rng.normal(0, 1.0, HIDDEN),
                                rng.normal(0, 1 / np.sqrt(HIDDEN), HIDDEN), [0.0]])
        result = minimize(_mlp_loss_and_grad, start, args=(X / 10.0, y), jac=True, method="L-BFGS-B",
                          options={"maxiter": max_iter, "maxfun": 2 * max_iter, "gtol": 1e-12, "ftol": 1e-16})
        rmse = np.sqrt(np.mean((mlp_predict(result.x, X / 10.0) - y) ** 2))
        if best is None or rmse < best[0]:
            best = (rmse, result.x, result.nit)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=250)
    parser.add_argument("--restarts", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--starts", type=int, default=1, help="ANFIS fits: the even start and N - 1 moved ones")
    args = parser.parse_args()
    X, y = sinc_grid()
    model, history = train_anfis(X, y, args.epochs)
    if args.starts > 1:
        errors = moved_starts(X, y, args.epochs, args.starts, np.random.default_rng(args.seed))
        print(f"ANFIS over {args.starts} starts (seed {args.seed}): lowest {errors.min():.3g}, median "
              f"{np.median(errors):.3g}, highest {errors.max():.3g}")
    if args.restarts == 0:
        print(f"ANFIS best train RMSE from the even start: {model.rmse(X, y):.6g} after {len(history['train_rmse'])} epochs")
        return
    mlp_rmse, mlp_params, mlp_iterations = train_mlp(X, y, args.restarts, np.random.default_rng(args.seed))
    print(f"ANFIS: {model.n_rules} rules, {model.n_parameters} parameters; MLP 2-{HIDDEN}-1: {mlp_params.size} parameters")
    print("epoch  ANFIS train RMSE  step size")
    for epoch in sorted({0, 1, 4, 9, 24, 49, 99, 149, 199, len(history['train_rmse']) - 1}):
        print(f"{epoch + 1:5d}  {history['train_rmse'][epoch]:.6g}  {history['step_size'][epoch]:.4g}")
    print(f"ANFIS best train RMSE: {model.rmse(X, y):.6g} after {len(history['train_rmse'])} epochs")
    print(f"MLP best train RMSE of {args.restarts} L-BFGS restarts (seed {args.seed}): {mlp_rmse:.6g} "
          f"({mlp_iterations} iterations)")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_err, ax_fit) = plt.subplots(1, 2, figsize=(10, 4))
    epochs = np.arange(1, len(history["train_rmse"]) + 1)
    ax_err.semilogy(epochs, history["train_rmse"], label=f"ANFIS ({model.n_parameters} parameters)")
    ax_err.axhline(mlp_rmse, color="C1", linestyle="--", label=f"MLP 2-{HIDDEN}-1, best of {args.restarts} L-BFGS")
    ax_err.set(xlabel="epoch", ylabel="training RMSE", title="Jang (1993) Example 1: sinc(x) sinc(y)")
    ax_err.legend()
    dense = np.linspace(-10, 10, 101)
    grid = np.array(np.meshgrid(dense, dense, indexing="ij")).reshape(2, -1).T
    image = ax_fit.imshow(model.predict(grid).reshape(101, 101).T, origin="lower", extent=(-10, 10, -10, 10))
    ax_fit.set(xlabel="x", ylabel="y", title="ANFIS output after training")
    fig.colorbar(image, ax=ax_fit)
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=120)
    print(f"figure: {FIGURE.relative_to(FIGURE.parents[2])}")


if __name__ == "__main__":
    main()
