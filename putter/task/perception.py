"""What a depth camera over the green gives the robot: a coarse, noisy elevation map (a
controllers.elevation_map.ElevationMap), for the `perceived` preset's agent.

The survey samples the green's surface (the bilinear heightfield, putter.world.greens.Green.height_at)
on a square grid of `cell_m` over the whole green and adds independent Gaussian noise of `noise_m`
to every cell, drawn from the generator passed in. The cup is not in the green's heights, so it
is not in the map: a real camera's map would be masked around the hole, which the agent knows.
The map's frame is the agent's: its origin at the ball's start.
"""

from __future__ import annotations

import numpy as np

from controllers.elevation_map import ElevationMap

SURVEY_STREAM = 1  # a survey's noise: default_rng([*its seed, SURVEY_STREAM]), apart from the agent's stream


def survey_cells(size_m, cell_m: float) -> tuple[int, int]:
    """(rows, columns) of a survey of a green of `size_m` (x, y) at `cell_m`: the grid points on it."""
    return int(size_m[1] / cell_m + 1e-9) + 1, int(size_m[0] / cell_m + 1e-9) + 1


def survey(green, *, cell_m: float, noise_m: float, rng: np.random.Generator) -> ElevationMap:
    """The elevation map of `green` (module docstring). Its size is bounded by the green's
    (putter.world.greens.MAX_SIDE_M) and the preset's smallest cell (controllers.presets.MIN_SURVEY_CELL_M)."""
    rows, columns = survey_cells(green.size_m, cell_m)
    x, y = np.meshgrid(np.arange(columns) * cell_m, np.arange(rows) * cell_m, indexing="xy")
    heights = green.height_at(np.stack([x, y], axis=-1))
    if noise_m > 0:
        heights = heights + rng.normal(0.0, noise_m, size=heights.shape)
    start = np.asarray(green.start_m, float)
    return ElevationMap(heights, (float(-start[0]), float(-start[1])), float(cell_m))
