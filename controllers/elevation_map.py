"""The green as a depth camera surveys it, and the slope guess made from that survey.

Beyond the thesis's five states: a real robot can look at the green before it putts, as Golfi
does. `ElevationMap` is such a survey, heights on a coarse square grid with the sensor's noise,
in the frame the agent plans in (its origin at the ball's start, x and y as the green's).
`MappedGreen` turns it into what the planner rolls balls on (the same interface as
controllers.roll_model.HillPrior): H = 5/7 g h, the rolling ball's slope term, from a smooth
surface fitted through the map's noisy heights, differenced, sampled bilinearly.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from controllers.roll_model import bilinear

ROLLING_SLOPE_MPS2 = 5.0 / 7.0 * 9.81  # a solid ball rolling on a slope s accelerates 5/7 g s down it


@dataclasses.dataclass(frozen=True, eq=False)
class ElevationMap:
    """Heights (m) of a survey: row i, column j is the height at origin_m + (j, i) * cell_m, in the
    planning frame (origin at the ball's start)."""

    heights_m: np.ndarray  # (rows, columns)
    origin_m: tuple[float, float]
    cell_m: float

    def __post_init__(self):
        heights = np.asarray(self.heights_m, float)
        if heights.ndim != 2 or min(heights.shape) < 3 or not np.all(np.isfinite(heights)):
            raise ValueError(f"elevation map: heights_m must be a finite 2-D grid of at least 3 x 3 cells, "
                             f"got shape {heights.shape}")
        if not (math.isfinite(self.cell_m) and self.cell_m > 0):
            raise ValueError(f"elevation map: cell_m must be > 0, got {self.cell_m!r}")
        object.__setattr__(self, "heights_m", heights)


FIT_RIDGE = 1e-3  # on the bumps' weights: enough to keep the fit of a bump the map barely covers tame


def _bumps(cells: int, spacing_cells: float) -> np.ndarray:
    """(cells, bumps): Gaussian bumps as wide as their spacing, from one spacing before the first cell to
    one spacing past the last, at each cell of one axis."""
    centres = np.arange(-spacing_cells, cells - 1 + 2 * spacing_cells, spacing_cells)
    return np.exp(-0.5 * ((np.arange(cells)[:, None] - centres[None, :]) / spacing_cells) ** 2)


def bump_fitted(heights: np.ndarray, spacing_cells: float) -> np.ndarray:
    """`heights` fitted by ridge least squares with a tensor product of Gaussian bumps `spacing_cells`
    apart (By W Bxᵀ, each axis's fit (BᵀB + FIT_RIDGE I)⁻¹ Bᵀ applied in turn): a smooth surface
    through noisy cells, each bump averaging the noise of about spacing_cells² of them. 0: unchanged."""
    if spacing_cells <= 0:
        return heights.copy()
    by, bx = _bumps(heights.shape[0], spacing_cells), _bumps(heights.shape[1], spacing_cells)
    fit_y = np.linalg.solve(by.T @ by + FIT_RIDGE * np.eye(by.shape[1]), by.T)  # (bumps, rows)
    fit_x = np.linalg.solve(bx.T @ bx + FIT_RIDGE * np.eye(bx.shape[1]), bx.T)  # (bumps, columns)
    return by @ (fit_y @ heights @ fit_x.T) @ bx.T


class MappedGreen:
    """The surveyed green's slope term ∇H = 5/7 g ∇h of a = -∇H - c v/|v| (controllers.roll_model): the
    map's heights bump_fitted with bumps `fit_spacing_m` apart, then central differences, bilinear
    between cells and 0 off the map; c is the stimp's `decel_mps2`. The frame is one where the ball
    starts at `start_m` (the map's origin is from the start); `lower`, `upper` bound the map there (m)."""

    def __init__(self, survey: ElevationMap, *, start_m=(0.0, 0.0), fit_spacing_m: float, decel_mps2: float):
        heights = bump_fitted(survey.heights_m, fit_spacing_m / survey.cell_m)
        d_dy, d_dx = np.gradient(heights, survey.cell_m)
        self._gradient_grid = ROLLING_SLOPE_MPS2 * np.stack([d_dx, d_dy], axis=-1)  # (rows, columns, 2)
        self.cell_m = survey.cell_m
        self.lower = np.asarray(start_m, float) + survey.origin_m
        self.upper = self.lower + survey.cell_m * (np.array(heights.shape[::-1]) - 1)
        self.decel_mps2 = decel_mps2

    def gradient(self, points) -> np.ndarray:
        """∇H at (N, 2) points."""
        return bilinear(self._gradient_grid, self.lower, self.cell_m, points)
