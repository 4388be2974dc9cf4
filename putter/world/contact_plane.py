"""The roll's contact surface away from the cup: a plane kept tangent to the green under the ball.

The heightfield is a mesh of flat triangles, and a ball rolling over it is pushed sideways at the
triangle edges (docs/RESULTS.md, "Straight rolls"); it also costs up to 100 triangle prisms per
collision. The green it samples is smooth. With `SceneSettings(roll_contact="tangent_plane")`
the roll away from the cup is on the green's smooth surface under the ball (`TangentPlane.surface`):
the bilinear interpolation of the heights the heightfield holds before it is sunk under the cup, and
of their central-difference gradients. The rolling sphere (putter/world/rolling_sphere.py, the default
plane physics) rolls on that plane; with plane_physics "mujoco" the ball touches a mocap plane, which
`TangentPlane.place` moves there before every step. Near the cup the heightfield and the cup take
over again (putter.world.roll).
"""

from __future__ import annotations

import math

import numpy as np


class TangentPlane:
    """Heights and slopes on the grid (x_m, y_m) of `heights_m` (rows along y), for `place`."""

    def __init__(self, heights_m: np.ndarray, x_m: np.ndarray, y_m: np.ndarray):
        self._x0, self._y0 = float(x_m[0]), float(y_m[0])
        self._cell = (float(x_m[1] - x_m[0]), float(y_m[1] - y_m[0]))
        self._last = (len(y_m) - 2, len(x_m) - 2)  # the last cell's (row, column)
        slope_y, slope_x = np.gradient(heights_m, y_m, x_m)
        self._grids = (np.ascontiguousarray(heights_m), slope_x, slope_y)
        # Each cell's bilinear coefficients as plain floats, made when the ball first reaches it:
        # scalar arithmetic on Python floats is several times faster than indexing numpy arrays.
        self._cells: dict[tuple[int, int], tuple[float, ...]] = {}

    def _coefficients(self, i: int, j: int) -> tuple[float, ...]:
        """(a, b, c, d) of v = a + b fx + c fy + d fx fy for height, dh/dx and dh/dy in cell (i, j)."""
        table = []
        for grid in self._grids:
            v00, v01, v10, v11 = grid.item(i, j), grid.item(i, j + 1), grid.item(i + 1, j), grid.item(i + 1, j + 1)
            table += [v00, v01 - v00, v10 - v00, v11 - v10 - v01 + v00]
        return tuple(table)

    def layout(self) -> tuple[tuple[np.ndarray, ...], tuple[float, float], tuple[float, float], tuple[int, int]]:
        """The grids (heights, dh/dx, dh/dy), the first vertex (x, y), the cell's size (x, y) and the
        last cell's (row, column): what putter/world/_plane_roll.c interpolates as `surface` does."""
        return self._grids, (self._x0, self._y0), self._cell, self._last

    def surface(self, x: float, y: float) -> tuple[float, float, float]:
        """(height, dh/dx, dh/dy) at (x, y), bilinearly interpolated; clamped to the grid's edge."""
        col = min(max((x - self._x0) / self._cell[0], 0.0), self._last[1] + 1.0)
        row = min(max((y - self._y0) / self._cell[1], 0.0), self._last[0] + 1.0)
        j, i = min(int(col), self._last[1]), min(int(row), self._last[0])
        fx, fy = col - j, row - i
        cell = self._cells.get((i, j))
        if cell is None:
            cell = self._cells[(i, j)] = self._coefficients(i, j)
        fxy = fx * fy
        return (cell[0] + cell[1] * fx + cell[2] * fy + cell[3] * fxy,
                cell[4] + cell[5] * fx + cell[6] * fy + cell[7] * fxy,
                cell[8] + cell[9] * fx + cell[10] * fy + cell[11] * fxy)

    def place(self, mocap_pos: np.ndarray, mocap_quat: np.ndarray, x: float, y: float) -> None:
        """Move the plane (a mocap body's row of `mocap_pos`, `mocap_quat`) to touch the green at
        (x, y) with its normal n = (-h_x, -h_y, 1) / |.|: the rotation of +z onto n."""
        height, slope_x, slope_y = self.surface(x, y)
        nz = 1.0 / math.sqrt(1.0 + slope_x * slope_x + slope_y * slope_y)
        w, qx, qy = 1.0 + nz, slope_y * nz, -slope_x * nz
        scale = 1.0 / math.sqrt(w * w + qx * qx + qy * qy)
        mocap_pos[:] = (x, y, height)
        mocap_quat[:] = (w * scale, qx * scale, qy * scale, 0.0)
