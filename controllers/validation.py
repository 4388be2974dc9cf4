"""Argument checks shared by the fuzzy learners: each error names the argument and what it expects."""

import math

import numpy as np

SMALL_ARRAY = 16  # up to this many values, finiteness is checked in Python floats: a numpy call costs more


def finite_array(name, value, *, shape=None, last_dim=None, ndim=None):
    """Return `value` as a float array, checking it is finite and has the expected shape.

    `shape` is an exact shape; `last_dim` checks shape (..., last_dim); `ndim` the number of axes.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be numeric, got {type(value).__name__}") from err
    if shape is not None and array.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {array.shape}")
    if last_dim is not None and (array.ndim == 0 or array.shape[-1] != last_dim):
        raise ValueError(f"{name} must have shape (..., {last_dim}), got {array.shape}")
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} axes, got shape {array.shape}")
    if not (all(map(math.isfinite, array.ravel().tolist())) if array.size <= SMALL_ARRAY else np.isfinite(array).all()):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {array!r}")
    return array


def finite_scalar(name, value):
    """Return `value` as a finite float."""
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise TypeError(f"{name} must be a finite number, got {value!r}") from err
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


def positive_int(name, value):
    """Return `value` as an int >= 1."""
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def in_interval(name, value, low, high, *, low_open=False, high_open=False):
    """Return `value` as a float, checking low <(=) value <(=) high."""
    value = float(value)
    too_low = value <= low if low_open else value < low
    too_high = value >= high if high_open else value > high
    if not np.isfinite(value) or too_low or too_high:
        bounds = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
        raise ValueError(f"{name} must lie in {bounds}, got {value!r}")
    return value


def increasing(name, value):
    """Return a finite 1-D float array, checking it is strictly increasing."""
    array = finite_array(name, value, ndim=1)
    if array.size == 0 or np.any(np.diff(array) <= 0):
        raise ValueError(f"{name} must be a non-empty, strictly increasing 1-D array, got {array!r}")
    return array


def one_of(name, value, choices):
    """Return `value`, checking it is one of `choices`."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}, got {value!r}")
    return value
