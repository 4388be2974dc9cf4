"""The five observed states s1..s5 of the thesis (THESIS.md §1), measured from the heightfield.
Their names and scales are shared with the agent (controllers.conventions).

Every state is computed from the green's heights, start, hole and stimp, so it
works for any swapped green; nothing is read from a generator's hill parameters.

* s1, distance: |hole - start| in decimetres (86 = the 8.6 m diagonal of a 5 x 7 m green).
* s2, grass: 0 = fast (13 ft stimp) ... 0.5 = normal (10 ft) ... 1 = slow (7 ft), clipped to [0, 1].
* s3, hill height: the highest rise of the terrain above the straight baseline
  between the start and hole heights, over the corridor within
  `corridor_half_width_m` of the start->hole segment, in metres / 1 m, clipped to [0, 1].
* s4, direction: the bearing start->hole in degrees, 0 = most right (+x),
  90 = straight up the green (+y), 180 = most left (-x), clipped to [0, 180].
* s5, hill location: the sideways offset from the start->hole line of the
  corridor point where that rise peaks, divided by the corridor half-width:
  -1 = hill to the left of the line, 0 = on it, +1 = to the right. 0 when the
  corridor rises less than FLAT_RISE_M.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.conventions import (CORRIDOR_HALF_WIDTH_M, DECIMETRES_PER_M, FAST_STIMP_FT, HILL_HEIGHT_UNIT_M,
                                    SLOW_STIMP_FT, STATE_NAMES, bearing_deg)

__all__ = ["STATE_NAMES", "FLAT_RISE_M", "observe", "state_bounds"]

FLAT_RISE_M = 1e-3  # a corridor whose rise stays below this has no hill (s5 = 0)


def state_bounds(size_m) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of s1..s5 on a green of `size_m` (x, y): s1 is at most its diagonal."""
    return (np.array([0.0, 0.0, 0.0, 0.0, -1.0]),
            np.array([DECIMETRES_PER_M * math.hypot(*size_m), 1.0, 1.0, 180.0, 1.0]))


def observe(green, *, corridor_half_width_m: float = CORRIDOR_HALF_WIDTH_M) -> np.ndarray:
    """s1..s5 of `green` (a putter.world.greens.Green), as a float64 array of shape (5,)."""
    start, hole = np.asarray(green.start_m, float), np.asarray(green.hole_m, float)
    line = hole - start
    length_m = float(np.hypot(*line))
    direction = line / length_m
    left_normal = np.array([-direction[1], direction[0]])

    rows, cols = _corridor_box(green, start, hole, corridor_half_width_m)
    n_rows, n_cols = green.heights_m.shape
    # each cell's offset from the start, along the line and to its right: products and sums of two
    # elementwise, not BLAS, so the same bits on every CPU
    x = (np.linspace(0, green.size_m[0], n_cols)[cols] - start[0])[None, :]
    y = (np.linspace(0, green.size_m[1], n_rows)[rows] - start[1])[:, None]
    along = x * direction[0] + y * direction[1]
    right_m = -(x * left_normal[0] + y * left_normal[1])
    corridor = (along >= 0) & (along <= length_m) & (np.abs(right_m) <= corridor_half_width_m)
    heights_m = green.heights_m[rows, cols]

    h_start, h_hole = float(green.height_at(start)), float(green.height_at(hole))
    baseline = h_start + (h_hole - h_start) * along[corridor] / length_m
    rise_m = np.clip(heights_m[corridor] - baseline, 0.0, None)
    peak = int(np.argmax(rise_m)) if rise_m.size else None
    peak_m = float(rise_m[peak]) if peak is not None else 0.0
    location = float(right_m[corridor][peak]) / corridor_half_width_m if peak_m > FLAT_RISE_M else 0.0

    return np.array([
        length_m * DECIMETRES_PER_M,
        float(np.clip((FAST_STIMP_FT - green.stimp_ft) / (FAST_STIMP_FT - SLOW_STIMP_FT), 0.0, 1.0)),
        float(np.clip(peak_m / HILL_HEIGHT_UNIT_M, 0.0, 1.0)),
        float(np.clip(bearing_deg(line), 0.0, 180.0)),
        float(np.clip(location, -1.0, 1.0)),
    ])


def _corridor_box(green, start, hole, half_width_m: float, margin_cells: int = 2) -> tuple[slice, slice]:
    """(rows, cols) of the heightfield's block that holds the corridor: the box around the start and the
    hole widened by the half-width and `margin_cells` cells, so that no rounding of the corridor's test
    can reach a cell outside it. The cells in it keep their order, so the corridor's peak is the one the
    whole grid would give."""
    n_rows, n_cols = green.heights_m.shape
    bounds = []
    for axis, cells in ((1, n_rows), (0, n_cols)):
        cell_m = green.size_m[axis] / (cells - 1)
        low = min(start[axis], hole[axis]) - half_width_m
        high = max(start[axis], hole[axis]) + half_width_m
        bounds.append(slice(max(int(math.floor(low / cell_m)) - margin_cells, 0),
                            min(int(math.ceil(high / cell_m)) + margin_cells + 1, cells)))
    return tuple(bounds)
