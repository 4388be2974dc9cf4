"""A model of the green learned from the ball paths already seen, and a planner on it.

Beyond the thesis: THESIS.md §4 estimates each part's desired command from the miss alone. Each
putt also shows the whole path of the ball, and a rolling ball's path is the slope of the green
written out: on a smooth surface a ball that rolls without slipping obeys

    a = -∇H(p) - c v/|v|                                    (H = 5/7 g h for a solid ball)

with c the rolling resistance's deceleration (the stimpmeter's c = v0² / 2d). `SlopeField` fits
H as a guess of the green (`HillPrior`) plus a sum of Gaussian bumps, by ridge least squares on the
accelerations along the paths (linear in the bumps' weights and c). `LaunchMap` learns where the ball is, and how fast, when its skid
after the strike ends, as a function of the swing and yaw commands. `RollPlanner`
(controllers.roll_planner) rolls a grid of candidate commands through the fitted model at once,
and picks the one whose modelled pass by the hole (`hole_approach`) is the goal's. Nothing here
imports MuJoCo: the paths are plain (time, x, y, orientation) samples.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

DIFFERENCE_SAMPLES = 3  # accelerations by central differences over this many path samples either way
MOVED_M = 1e-3  # the ball has left the start once it is this far from it
SLIP_FRACTION = 0.05  # the ball rolls once its contact point slips slower than this share of its speed
SETTLE_S = 0.1  # the slip dies out over about this long after the skid's hard braking ends: not fitted
MIN_FIT_SPEED_MPS = 0.05  # slower samples are left out of the fit (rolling resistance is ill-defined at rest)
HOLE_CLEARANCE_M = 0.15  # samples this close to the hole are left out (the cup's edge is not the green)


@dataclasses.dataclass(frozen=True)
class PathKinematics:
    """A path's rolling samples (positions, velocities, accelerations) and its skid end."""

    positions_m: np.ndarray  # (N, 2)
    velocities_mps: np.ndarray  # (N, 2)
    accelerations_mps2: np.ndarray  # (N, 2)
    skid_end: int | None  # index into the original path of the first rolling sample, None if it never rolled
    skid_end_time_s: float  # from the moment the ball left the start


def angular_velocities(times_s, quats_wxyz) -> np.ndarray:
    """World-frame angular velocity (N, 3) of a body from its orientations, by central differences
    (q(t + dt) = exp(ω dt / 2) q(t)); the first and last rows are 0."""
    times, q = np.asarray(times_s, float), np.asarray(quats_wxyz, float)
    omega = np.zeros((len(q), 3))
    if len(q) < 3:
        return omega
    a, b = q[2:], q[:-2] * np.array([1.0, -1.0, -1.0, -1.0])  # q(t + dt), conj(q(t - dt))
    w = a[:, 0] * b[:, 0] - np.einsum("ij,ij->i", a[:, 1:], b[:, 1:])
    vec = a[:, :1] * b[:, 1:] + b[:, :1] * a[:, 1:] + np.cross(a[:, 1:], b[:, 1:])
    vec *= np.sign(w)[:, None] + (w == 0)[:, None]  # the shorter way round
    norm = np.linalg.norm(vec, axis=1)
    angle = 2.0 * np.arctan2(norm, np.abs(w))
    axis = vec / np.maximum(norm, 1e-15)[:, None]
    omega[1:-1] = axis * (angle / np.maximum(times[2:] - times[:-2], 1e-12))[:, None]
    return omega


def path_kinematics(times_s, path_xy, quats_wxyz, hole_xy, *, ball_radius_m: float) -> PathKinematics:
    """Central differences along a path (over DIFFERENCE_SAMPLES either way); its rolling part:
    from where the contact point's slip |v - r ω × ẑ| falls under SLIP_FRACTION of the speed."""
    times, path = np.asarray(times_s, float), np.asarray(path_xy, float)
    k = DIFFERENCE_SAMPLES
    empty = np.zeros((0, 2))
    moved = np.flatnonzero(np.hypot(*(path - path[0]).T) > MOVED_M)
    if len(moved) == 0 or len(path) < 2 * k + 1:
        return PathKinematics(empty, empty, empty, None, math.nan)
    centre = slice(k, len(path) - k)
    ahead, behind = times[2 * k:] - times[centre], times[centre] - times[:-2 * k]  # samples are not all evenly spaced
    velocity = (path[2 * k:] - path[:-2 * k]) / (ahead + behind)[:, None]
    acceleration = 2 * ((path[2 * k:] - path[centre]) / ahead[:, None]
                        - (path[centre] - path[:-2 * k]) / behind[:, None]) / (ahead + behind)[:, None]
    speed = np.hypot(*velocity.T)
    index = np.arange(k, len(path) - k)
    omega = angular_velocities(times, quats_wxyz)[centre]
    rolling_velocity = ball_radius_m * np.stack([omega[:, 1], -omega[:, 0]], axis=-1)
    slip = np.hypot(*(velocity - rolling_velocity).T)
    rolling = (index > moved[0] + k) & (slip < SLIP_FRACTION * speed) & (speed > MIN_FIT_SPEED_MPS)
    if not rolling.any():
        return PathKinematics(empty, empty, empty, None, math.nan)
    first = int(np.argmax(rolling))
    settled = int(np.searchsorted(times[centre], times[index[first]] + SETTLE_S))  # spin still catching up
    keep = np.zeros_like(rolling)
    keep[settled:] = speed[settled:] > MIN_FIT_SPEED_MPS
    keep &= np.hypot(*(path[centre] - np.asarray(hole_xy, float)).T) > HOLE_CLEARANCE_M
    return PathKinematics(path[centre][keep], velocity[keep], acceleration[keep], int(index[first]),
                          float(times[index[first]] - times[moved[0]]))


GRID_CELL_M = 0.05  # the slope model's gradient grid, sampled bilinearly along the modelled rolls


def bilinear(grid, lower_m, cell_m: float, points) -> np.ndarray:
    """Values (N, 2) of `grid` (rows along y, columns along x, 2 values a cell; cell [0, 0] at
    `lower_m`, cells `cell_m` apart) at (N, 2) points, bilinear between cells; 0 off the grid."""
    points = np.asarray(points, float)
    rows, columns = grid.shape[:2]
    fx = (points[:, 0] - lower_m[0]) / cell_m
    fy = (points[:, 1] - lower_m[1]) / cell_m
    inside = (fx >= 0) & (fy >= 0) & (fx < columns - 1) & (fy < rows - 1)
    ix, iy = np.clip(fx.astype(int), 0, columns - 2), np.clip(fy.astype(int), 0, rows - 2)
    tx, ty = (np.clip(fx - ix, 0, 1)[:, None], np.clip(fy - iy, 0, 1)[:, None])
    value = ((1 - tx) * (1 - ty) * grid[iy, ix] + tx * (1 - ty) * grid[iy, ix + 1]
             + (1 - tx) * ty * grid[iy + 1, ix] + tx * ty * grid[iy + 1, ix + 1])
    return np.where(inside[:, None], value, 0.0)


class SlopeField:
    """H(p) = H₀(p) + Σ w_k exp(-|p - c_k|² / 2s²) over a square grid of centres c_k (spacing s),
    fitted with the rolling resistance c to a = -∇H(p) - c v̂ by ridge least squares (`ridge` on
    the weights). H₀ is the `base` guess (a HillPrior, or a survey's elevation_map.MappedGreen; none:
    0): the bumps fit what the paths say differs from it, and where no path has been the model is
    the guess, so the hill's curvature across a lone path (how balls aimed beside it diverge) comes
    from the guess, not from a flat extrapolation. Normal equations accumulate, so a fit costs one small solve however many paths."""

    def __init__(self, lower_m, upper_m, *, spacing_m: float, ridge: float, smoothing: float,
                 decel_prior_mps2: float, decel_prior_weight: float, grid_cell_m: float = GRID_CELL_M,
                 base=None):
        self.lower, self.upper = np.asarray(lower_m, float), np.asarray(upper_m, float)
        self.base = base
        self.spacing_m = spacing_m
        self._centre_x, self._centre_y = (np.arange(lo, hi + spacing_m / 2, spacing_m)
                                          for lo, hi in zip(self.lower, self.upper))
        self.centres = np.stack(np.meshgrid(self._centre_x, self._centre_y, indexing="xy"), axis=-1).reshape(-1, 2)
        n = len(self.centres) + 1
        self.normal = np.zeros((n, n))
        self.rhs = np.zeros(n)
        self.ridge, self.smoothing = ridge, smoothing
        self.decel_prior = (decel_prior_mps2, decel_prior_weight)
        self.samples = 0
        self._grid_x, self._grid_y = (np.arange(lo, hi + grid_cell_m / 2, grid_cell_m)
                                      for lo, hi in zip(self.lower, self.upper))
        self.grid_cell_m = grid_cell_m
        self.weights = np.zeros(n - 1)
        self.decel_mps2 = decel_prior_mps2
        self._base_grid = np.zeros((len(self._grid_y), len(self._grid_x), 2))
        if base is not None:
            grid = np.stack(np.meshgrid(self._grid_x, self._grid_y, indexing="xy"), axis=-1)
            self._base_grid = base.gradient(grid.reshape(-1, 2)).reshape(grid.shape)
        self._gradient_grid = self._base_grid

    def _bumps_1d(self, coordinates, centres) -> tuple[np.ndarray, np.ndarray]:
        """One axis of the separable bumps: exp(-(x - c)² / 2s²) and its derivative, (N, C) each."""
        offset = np.asarray(coordinates, float)[:, None] - centres[None, :]
        bump = np.exp(-0.5 * offset**2 / self.spacing_m**2)
        return bump, -offset * bump / self.spacing_m**2

    def _gradient_basis(self, points) -> np.ndarray:
        """(N, 2, K): ∂φ_k/∂x and ∂φ_k/∂y at each point (φ_k = bump_x · bump_y, centres x-fastest)."""
        points = np.asarray(points, float)
        bx, dbx = self._bumps_1d(points[:, 0], self._centre_x)
        by, dby = self._bumps_1d(points[:, 1], self._centre_y)
        d_dx = (by[:, :, None] * dbx[:, None, :]).reshape(len(points), -1)
        d_dy = (dby[:, :, None] * bx[:, None, :]).reshape(len(points), -1)
        return np.stack([d_dx, d_dy], axis=1)

    def add(self, kinematics: PathKinematics) -> None:
        """Accumulate one path's rolling samples: -a - ∇H₀(p) = Σ w_k ∇φ_k(p) + c v̂."""
        if len(kinematics.positions_m) == 0:
            return
        basis = self._gradient_basis(kinematics.positions_m)  # (N, 2, K)
        unit = kinematics.velocities_mps / np.hypot(*kinematics.velocities_mps.T)[:, None]
        rows = np.concatenate([basis, unit[:, :, None]], axis=2).reshape(-1, len(self.rhs))
        target = -kinematics.accelerations_mps2
        if self.base is not None:
            target = target - self.base.gradient(kinematics.positions_m)
        target = target.reshape(-1)
        self.normal += rows.T @ rows
        self.rhs += rows.T @ target
        self.samples += len(kinematics.positions_m)

    def _roughness(self) -> np.ndarray:
        """Σ of squared second differences of the weights along x and along y, as a quadratic form:
        it keeps H smooth where the paths say nothing (the fit then extends their slopes)."""
        nx, ny = len(self._centre_x), len(self._centre_y)
        form = np.zeros((nx * ny, nx * ny))
        for n, other, axis_x in ((nx, ny, True), (ny, nx, False)):
            second = np.diff(np.eye(n), 2, axis=0)  # (n - 2, n)
            one_axis = second.T @ second
            form += np.kron(np.eye(other), one_axis) if axis_x else np.kron(one_axis, np.eye(other))
        return form

    def solve(self) -> None:
        """Refit the weights and c from everything added, and tabulate ∇H on the grid."""
        decel, weight = self.decel_prior
        regulariser = np.zeros_like(self.normal)
        regulariser[:-1, :-1] = self.ridge * np.eye(len(self.weights)) + self.smoothing * self._roughness()
        regulariser[-1, -1] = weight
        solution = np.linalg.solve(self.normal + regulariser, self.rhs + np.r_[np.zeros(len(self.weights)),
                                                                                 weight * decel])
        self.weights, self.decel_mps2 = solution[:-1], float(solution[-1])
        weights = self.weights.reshape(len(self._centre_y), len(self._centre_x))
        bx, dbx = self._bumps_1d(self._grid_x, self._centre_x)
        by, dby = self._bumps_1d(self._grid_y, self._centre_y)
        self._gradient_grid = self._base_grid + np.stack([by @ weights @ dbx.T, dby @ weights @ bx.T], axis=-1)

    def gradient(self, points) -> np.ndarray:
        """∇H at (N, 2) points, bilinear on the tabulated grid (0 outside it)."""
        return bilinear(self._gradient_grid, self.lower, self.grid_cell_m, points)

    def state(self) -> dict:
        return {"normal": self.normal, "rhs": self.rhs, "samples": self.samples}

    def load_state(self, state: dict) -> None:
        self.normal, self.rhs = np.array(state["normal"], float), np.array(state["rhs"], float)
        self.samples = int(state["samples"])
        if self.samples:
            self.solve()


def _round_hill(offsets, sigma_m: float) -> np.ndarray:
    """exp(-|offset|² / 2σ²) for offsets (N, 2) from a round hill's top: its height, per unit."""
    return np.exp(-0.5 * np.einsum("ij,ij->i", offsets, offsets) / sigma_m**2)


class HillPrior:
    """A guessed green before any path on it: one round hill, H = 5/7 g h exp(-|p - c|² / 2σ²)
    (a rolling ball's slope term, as in SlopeField), and the stimp's rolling resistance."""

    def __init__(self, lower_m, upper_m, *, height_m: float, centre_m, sigma_m: float, decel_mps2: float):
        self.lower, self.upper = np.asarray(lower_m, float), np.asarray(upper_m, float)
        self.height, self.centre, self.sigma = 5.0 / 7.0 * 9.81 * height_m, np.asarray(centre_m, float), sigma_m
        self.decel_mps2 = decel_mps2

    @classmethod
    def from_rise(cls, lower_m, upper_m, *, start_m, hole_m, rise_m: float, centre_m, sigma_m: float,
                  decel_mps2: float, max_height_m: float = 1.0) -> "HillPrior":
        """The hill at `centre_m` whose rise above the straight start -> hole baseline at its top is
        `rise_m` (how s3 is measured): h (1 - e) = rise, e the mean of exp(-|p - c|² / 2σ²) at the
        start and hole (both stand on the hill's flank), capped at `max_height_m`. On a short putt
        on a wide hill the rise is a small part of the height, and the flank's slope, which turns
        the ball, is about the same for any σ."""
        centre = np.asarray(centre_m, float)
        flank = float(_round_hill(np.array([start_m, hole_m], float) - centre, sigma_m).mean())
        height = min(rise_m / (1.0 - flank), max_height_m) if flank < 1.0 else max_height_m
        return cls(lower_m, upper_m, height_m=height, centre_m=centre, sigma_m=sigma_m, decel_mps2=decel_mps2)

    def gradient(self, points) -> np.ndarray:
        offset = np.asarray(points, float) - self.centre
        value = self.height * _round_hill(offset, self.sigma)
        return -offset / self.sigma**2 * value[:, None]


@dataclasses.dataclass(frozen=True)
class Launch:
    """Where the ball's skid ended on one putt, relative to the start and to the commands."""

    swing_radps: float
    yaw_deg: float
    distance_m: float  # start -> skid end
    position_offset_deg: float  # bearing(start -> skid end) - yaw
    speed_mps: float  # rolling speed at the skid end
    velocity_offset_deg: float  # bearing of the velocity at the skid end - yaw


class LaunchMap:
    """The ball's state at the end of its skid as a function of (swing, yaw): the rolling speed
    affine in the swing, the skid's length proportional to the swing squared (the skid lasts in
    proportion to the launch speed), and the bearings a mean offset from the yaw."""

    def __init__(self):
        self.launches: list[Launch] = []

    def add(self, launch: Launch) -> None:
        self.launches.append(launch)

    def latest(self, count: int) -> "LaunchMap":
        """The map of the last `count` launches alone."""
        latest = LaunchMap()
        latest.launches = self.launches[len(self.launches) - count:]
        return latest

    def predict(self, swing_radps, yaw_deg, start_xy) -> tuple[np.ndarray, np.ndarray]:
        """Skid-end positions and velocities (each (N, 2)) for arrays of commands."""
        swing, yaw = np.asarray(swing_radps, float), np.asarray(yaw_deg, float)
        table = np.array([dataclasses.astuple(launch) for launch in self.launches])
        swings, speeds = table[:, 0], table[:, 4]
        if np.ptp(swings) > 1e-3 * swings.mean():
            slope, intercept = np.polyfit(swings, speeds, 1)
        else:
            slope, intercept = speeds.mean() / swings.mean(), 0.0
        skid_per_swing2 = float(table[:, 2] @ swings**2 / (swings**4).sum())
        speed = slope * swing + intercept
        distance = skid_per_swing2 * swing**2
        position_bearing = np.radians(yaw + table[:, 3].mean())
        velocity_bearing = np.radians(yaw + table[:, 5].mean())
        position = np.asarray(start_xy, float) + distance[:, None] * np.stack(
            [np.cos(position_bearing), np.sin(position_bearing)], axis=-1)
        velocity = speed[:, None] * np.stack([np.cos(velocity_bearing), np.sin(velocity_bearing)], axis=-1)
        return position, velocity

    def state(self) -> list:
        return [dataclasses.astuple(launch) for launch in self.launches]

    def load_state(self, state: list) -> None:
        self.launches = [Launch(*row) for row in state]


def hole_approach(nearest_xy, velocity_xy, *, start_xy, hole_xy, decel_mps2: float, aim_past_hole_m: float):
    """How a ball's pass by the hole misses, from the point of its path nearest the hole and its
    velocity there (arrays (N, 2)): (strength, side), both in metres.

    strength = v² / 2c - (the hole's distance ahead along the travel) - aim: the flat-green roll
    left beyond the hole, less the aim; a ball that stops short counts its shortfall. side: the
    hole's sideways offset from the travel direction (+ left of it). A ball slower than
    MIN_FIT_SPEED_MPS there is read along the start -> ball direction instead."""
    nearest, velocity = np.asarray(nearest_xy, float), np.asarray(velocity_xy, float)
    to_hole = np.asarray(hole_xy, float) - nearest
    speed = np.hypot(*velocity.T)
    from_start = nearest - np.asarray(start_xy, float)
    heading = np.where((speed > MIN_FIT_SPEED_MPS)[:, None], velocity, from_start)
    heading = heading / np.maximum(np.hypot(*heading.T), 1e-9)[:, None]
    ahead = np.einsum("ij,ij->i", to_hole, heading)
    side = heading[:, 0] * to_hole[:, 1] - heading[:, 1] * to_hole[:, 0]
    return speed**2 / (2.0 * decel_mps2) - ahead - aim_past_hole_m, side


def path_pass(times_s, path_xy, hole_xy) -> tuple[np.ndarray, np.ndarray]:
    """An observed path's point nearest the hole and the ball's velocity there (central differences)."""
    times, path = np.asarray(times_s, float), np.asarray(path_xy, float)
    i = int(np.argmin(np.hypot(*(path - np.asarray(hole_xy, float)).T)))
    lo, hi = max(i - 1, 0), min(i + 1, len(path) - 1)
    return path[i], (path[hi] - path[lo]) / max(times[hi] - times[lo], 1e-9)


def modelled_approach(field: SlopeField, positions, velocities, *, start_xy, hole_xy, aim_past_hole_m: float,
                      step_s: float, max_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Roll balls from (positions, velocities) on the fitted field, all at once (semi-implicit
    Euler), until each rests or leaves the field; returns each one's hole_approach."""
    hole = np.asarray(hole_xy, float)
    p, v = np.array(positions, float), np.array(velocities, float)
    nearest, nearest_velocity = p.copy(), v.copy()
    nearest_distance = np.hypot(*(p - hole).T)
    moving = np.ones(len(p), bool)
    c = field.decel_mps2
    for _ in range(int(max_time_s / step_s)):
        if not moving.any():
            break
        pm, vm = p[moving], v[moving]
        speed = np.hypot(*vm.T)
        gradient = field.gradient(pm)
        unit = vm / np.maximum(speed, 1e-9)[:, None]
        stopping = speed < c * step_s
        vm = np.where(stopping[:, None], 0.0, vm - step_s * (gradient + c * unit))
        resting = stopping & (np.hypot(*gradient.T) < c)
        pm = pm + step_s * vm
        p[moving], v[moving] = pm, vm
        distance = np.hypot(*(pm - hole).T)
        closer = distance < nearest_distance[moving]
        idx = np.flatnonzero(moving)[closer]
        nearest[idx], nearest_velocity[idx], nearest_distance[idx] = pm[closer], vm[closer], distance[closer]
        outside = np.any((pm < field.lower) | (pm > field.upper), axis=1)
        moving[np.flatnonzero(moving)[resting | outside]] = False
    return hole_approach(nearest, nearest_velocity, start_xy=start_xy, hole_xy=hole, decel_mps2=c,
                         aim_past_hole_m=aim_past_hole_m)
