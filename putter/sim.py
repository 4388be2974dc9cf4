"""Simulate one putt: the arm swings, strikes the ball, and the ball rolls until it stops.

A putt ends for one of four reasons (`StopReason`): the ball is at rest (for
`rest_duration_s`, not a momentary pause), it dropped into the cup, it left
the green, or the time limit passed.
"""

from __future__ import annotations

import collections
import dataclasses
import enum
import math

import mujoco
import numpy as np

from putter.plane_roll import KERNEL, CompiledPlaneRoll, Stop
from putter.greens import GreenError
from putter.rules import BALL_DIAMETER_M, BALL_RADIUS_M, CUP_RADIUS_M
from putter.scene import BACKSWING_RAD, Scene, SceneSettings, build_scene

SAMPLE_STEPS = 10  # one trajectory sample (and stop check) per 10 ms of simulated time
STRIKE_ZONE_RAD = 0.002  # within this swing angle of the ball (the head meets it at 0), step at the strike timestep
RAISED_ARM_RAD = -1.0  # swing angle that parks the head clear of a released ball
MIN_SWING_RADPS = 0.1  # slower swings barely reach the ball; the velocity motor's range starts here
PATH_START_RADIUS_M = 2 * BALL_DIAMETER_M


class StopReason(str, enum.Enum):
    AT_REST = "at_rest"
    HOLED = "holed"
    OFF_GREEN = "off_green"
    TIMEOUT = "timeout"


_KERNEL_STOPS = {Stop.HOLED: StopReason.HOLED, Stop.OFF_GREEN: StopReason.OFF_GREEN,
                 Stop.AT_REST: StopReason.AT_REST, Stop.TIMEOUT: StopReason.TIMEOUT}  # putter.plane_roll's


class CommandError(ValueError):
    """A motor command outside the actuator's limits, or not finite."""


class SimulationError(RuntimeError):
    """MuJoCo warned or diverged during a putt."""


@dataclasses.dataclass(frozen=True)
class PuttResult:
    """The outcome of one putt. Positions are in green coordinates (metres)."""

    swing_radps: float
    direction_deg: float
    stop_reason: StopReason
    final_position_m: np.ndarray
    launch_speed_mps: float
    launch_direction_deg: float
    miss_distance_m: float  # along the start->hole line: + long, - short
    miss_bearing_deg: float  # bearing(start->ball) - bearing(start->hole): + left, - right
    path_miss_distance_m: float  # furthest reach along the start->hole line minus the putt length
    path_miss_bearing_deg: float  # bearing miss of the path point nearest the hole
    sim_time_s: float
    times_s: np.ndarray  # (N,)
    ball_positions_m: np.ndarray  # (N, 3)
    ball_quats_wxyz: np.ndarray  # (N, 4)
    arm_positions_m: np.ndarray  # (N, 2, 3): yaw base and arm bodies
    arm_quats_wxyz: np.ndarray  # (N, 2, 4)
    step_counts: dict  # mj_step calls per phase: stroke (1 ms), strike (strike timestep), roll, plane (roll on it)

    @property
    def holed(self) -> bool:
        return self.stop_reason is StopReason.HOLED

    def summary(self) -> dict:
        """The JSON-ready outcome (the keys scripts rely on)."""
        return {
            "stop_reason": self.stop_reason.value,
            "final_position_m": [round(float(v), 6) for v in self.final_position_m],
            "launch_speed_mps": round(self.launch_speed_mps, 6),
            "launch_direction_deg": round(self.launch_direction_deg, 6),
            "miss_distance_m": round(self.miss_distance_m, 6),
            "miss_bearing_deg": round(self.miss_bearing_deg, 6),
            "path_miss_distance_m": round(self.path_miss_distance_m, 6),
            "path_miss_bearing_deg": round(self.path_miss_bearing_deg, 6),
            "swing_radps": self.swing_radps,
            "direction_deg": self.direction_deg,
            "sim_time_s": round(self.sim_time_s, 4),
        }


def _length(dx: float, dy: float) -> float:
    """|(dx, dy)| for the roll's checks, as putter/_plane_roll.c computes it: C's hypot and Python's
    math.hypot round differently in the last bit, a correctly rounded sqrt does not."""
    return math.sqrt(dx * dx + dy * dy)


def bearing_deg(vector_xy) -> float:
    """Bearing of a green-plane vector: 0 deg = +x (most right), 90 deg = +y (straight up the green)."""
    return math.degrees(math.atan2(vector_xy[1], vector_xy[0]))


def wrap_deg(angle_deg: float) -> float:
    return (angle_deg + 180.0) % 360.0 - 180.0


def miss_of(start_xy, hole_xy, final_xy) -> tuple[float, float]:
    """(distance miss along the start->hole line, bearing miss) of a ball stopped at `final_xy`."""
    to_hole = np.asarray(hole_xy, float) - np.asarray(start_xy, float)
    to_ball = np.asarray(final_xy, float) - np.asarray(start_xy, float)
    length = float(np.hypot(*to_hole))
    along = float((to_ball * to_hole).sum()) / length
    bearing_miss = wrap_deg(bearing_deg(to_ball) - bearing_deg(to_hole)) if np.hypot(*to_ball) > 1e-9 else 0.0
    return along - length, bearing_miss


def path_miss_of(start_xy, hole_xy, path_xy) -> tuple[float, float]:
    """The miss read from the ball's whole path instead of its resting point: (furthest distance
    reached along the start->hole line minus the putt length, bearing miss of the path point
    nearest the hole). A ball that stops short and rolls back down a hill is measured at its
    apex, and one that runs past the hole at where it passed the hole. Points within
    PATH_START_RADIUS_M of the start are not candidates for the nearest point (a ball sent away
    from the hole would otherwise be read at the start, with no bearing)."""
    start, hole, path = (np.asarray(a, float) for a in (start_xy, hole_xy, path_xy))
    to_hole = hole - start
    length = float(np.hypot(*to_hole))
    furthest = float(((path - start) * to_hole).sum(axis=1).max()) / length
    away = path[np.hypot(*(path - start).T) > PATH_START_RADIUS_M]
    candidates = away if len(away) else path[-1:]
    nearest = candidates[int(np.argmin(np.hypot(*(candidates - hole).T)))]
    return furthest - length, miss_of(start, hole, nearest)[1]


def _check_the_ball_rests_at_the_start(green, rolling_friction: float) -> None:
    """A ball stays put only where the slope is below rolling friction / ball radius (8.0 % at stimp
    10); steeper, it would roll away before the putter reaches it. Raises GreenError (start_m)."""
    limit = rolling_friction / BALL_RADIUS_M
    slope = green.slope_at(green.start_m)
    if slope >= limit:
        where = green.source if green.source is not None else f"<green {green.name!r}>"
        raise GreenError(f"{where}: start_m: the green slopes {slope:.1%} at {green.start_m}, steeper than the "
                         f"{limit:.1%} a ball rests on at stimp {green.stimp_ft:g} ft; it would roll away before the stroke")


class PuttSimulator:
    """Plays putts on one green. Every putt starts from the same reset state, so the
    same command gives a bit-identical result; the last `result_cache_size` results are
    therefore kept and a repeated command is answered from them (a trained agent repeats
    its holing command in every later episode). The cache assumes that neither the model nor
    the stop settings below change between putts: pass `result_cache_size=0` to a simulator
    whose model you edit.

    Args:
      green: a `putter.greens.Green`.
      settings: scene settings (cell size, cup carving, what the ball rolls on).
      time_limit_s: simulated time after which a putt stops as `timeout`.
      rest_speed_mps: the ball is at rest below this speed...
      rest_duration_s: ...held for this long.
      result_cache_size: how many recent putts' results to keep for repeated commands (0: none).
      compiled_roll: roll on the tangent plane with the C kernel (putter.plane_roll) when it was
        built; False: always in Python (the same results, bit for bit, more slowly).
    """

    def __init__(self, green, *, settings: SceneSettings = SceneSettings(), time_limit_s: float = 30.0,
                 rest_speed_mps: float = 0.005, rest_duration_s: float = 0.3, result_cache_size: int = 64,
                 compiled_roll: bool = True):
        self.scene: Scene = build_scene(green, settings)
        _check_the_ball_rests_at_the_start(green, self.scene.rolling_friction)
        self.green = green
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.time_limit_s = time_limit_s
        self.rest_speed_mps = rest_speed_mps
        self.rest_duration_s = rest_duration_s
        self.result_cache_size = result_cache_size
        self._results: collections.OrderedDict[tuple[float, float], PuttResult] = collections.OrderedDict()
        self.cache_hits = 0  # putts answered from the result cache
        self._hole = tuple(float(v) for v in green.hole_m)
        # views into the data, read and written every step
        self._warnings = self.data.warning.number
        self._ball_qpos, self._ball_qvel = self.data.qpos[self.scene.ball_qpos], self.data.qvel[self.scene.ball_qvel]
        if self.scene.plane is not None:
            self._plane_pos = self.data.mocap_pos[self.scene.plane_mocap]
            self._plane_quat = self.data.mocap_quat[self.scene.plane_mocap]
            plane_steps = SAMPLE_STEPS * self.scene.timestep_s / self.scene.plane_timestep_s
            if plane_steps < 1 or abs(plane_steps - round(plane_steps)) > 1e-9:
                raise ValueError(f"plane_timestep_s: {self.scene.plane_timestep_s:g} s does not divide the "
                                 f"{SAMPLE_STEPS * self.scene.timestep_s:g} s trajectory sample")
            self._plane_steps = int(round(plane_steps))  # plane steps per trajectory sample
        self._start = np.asarray(green.start_m, float)
        self._on_green = OnGreenMask(green, settings.cell_m)
        self._arm_bodies = [self.model.body("yaw_base").id, self.model.body("arm").id]
        assert self._arm_bodies[1] == self._arm_bodies[0] + 1, "the arm body must follow its yaw base"
        arm = slice(self._arm_bodies[0], self._arm_bodies[0] + 2)
        self._arm_views = (self.data.xpos[arm], self.data.xquat[arm])
        head, ball = self.scene.head_geom, self.scene.ball_geom
        self._head_ball = ([head, ball], [ball, head])  # a contact's geom pair, either way round
        hi = self.model.actuator_ctrlrange[self.scene.swing_actuator][1]
        self.swing_limits_radps = (MIN_SWING_RADPS, float(hi))
        lo, hi = np.degrees(self.model.actuator_ctrlrange[self.scene.direction_actuator])
        self.direction_limits_deg = (float(lo), float(hi))
        self._compiled_roll = None
        if compiled_roll and KERNEL is not None and self.scene.plane is not None:
            self._compiled_roll = CompiledPlaneRoll(self, sample_steps=SAMPLE_STEPS, cup_radius_m=CUP_RADIUS_M,
                                                    drop_depth_m=BALL_DIAMETER_M)

    # -- commands -----------------------------------------------------------------
    def check_command(self, swing_radps: float, direction_deg: float) -> None:
        """Raise CommandError unless both commands are finite and inside the actuator limits."""
        for name, value, (lo, hi), unit in (
            ("swing_radps", swing_radps, self.swing_limits_radps, "rad/s"),
            ("direction_deg", direction_deg, self.direction_limits_deg, "deg"),
        ):
            if not math.isfinite(value):
                raise CommandError(f"{name}: {value} is not a finite number")
            if not lo <= value <= hi:
                raise CommandError(f"{name}: {value} {unit} is outside the actuator range [{lo:g}, {hi:g}]")

    # -- simulation ---------------------------------------------------------------
    def _reset(self, swing_radps: float, direction_deg: float) -> None:
        m, d, s = self.model, self.data, self.scene
        mujoco.mj_resetData(m, d)
        m.opt.integrator = s.stroke_integrator
        m.opt.timestep = s.timestep_s
        d.qpos[s.ball_qpos] = [*s.ball_start_m, 1.0, 0.0, 0.0, 0.0]
        yaw_rad = math.radians(direction_deg)
        d.qpos[s.yaw_qpos] = yaw_rad  # the direction servo has settled before the stroke
        d.qpos[s.swing_qpos] = -BACKSWING_RAD
        d.ctrl[s.direction_actuator] = yaw_rad
        d.ctrl[s.swing_actuator] = swing_radps
        if s.plane is not None:
            s.use_plane(m, False)  # the stroke and the strike stand on the heightfields
        self._on_plane = False
        mujoco.mj_forward(m, d)

    def address(self, direction_deg: float) -> None:
        """Set up the pose every putt starts from: the ball at rest at the start and the arm at the
        top of its backswing, aimed at `direction_deg`, the swing motor stopped."""
        self.check_command(self.swing_limits_radps[0], direction_deg)
        self._reset(0.0, float(direction_deg))

    def _head_touches_ball(self) -> bool:
        d = self.data
        return any(pair in self._head_ball for pair in d.contact.geom[: d.ncon].tolist())

    def _check_health(self) -> None:
        """Raise if MuJoCo warned. Its checks of non-finite or huge qpos, qvel and qacc (after which
        it resets the data) run at the start of each step, so a bad state left by the last step is
        caught by the roll's own finiteness checks."""
        d = self.data
        if any(self._warnings.tolist()):
            warned = [mujoco.mjtWarning(i).name for i, n in enumerate(d.warning.number) if n > 0]
            raise SimulationError(
                f"MuJoCo diverged at t={d.time:.3f} s (warnings: {', '.join(warned) or 'none'}; "
                f"qpos finite: {bool(np.isfinite(d.qpos).all())})")

    def putt(self, swing_radps: float, direction_deg: float) -> PuttResult:
        """Swing at `swing_radps` (velocity motor) aimed at `direction_deg` (direction motor)."""
        swing_radps, direction_deg = float(swing_radps), float(direction_deg)
        self.check_command(swing_radps, direction_deg)
        key = (swing_radps, direction_deg)
        if key in self._results:
            self._results.move_to_end(key)
            self.cache_hits += 1
            return self._results[key]
        self._reset(swing_radps, direction_deg)
        samples = _Samples(self)
        self._swing(samples)
        result = self._roll(samples, swing_radps, direction_deg)
        if self.result_cache_size > 0:
            for value in vars(result).values():
                if isinstance(value, np.ndarray):
                    value.flags.writeable = False  # shared by every caller that repeats the command
            self._results[key] = result
            if len(self._results) > self.result_cache_size:
                self._results.popitem(last=False)
        return result

    def release(self, position_m, velocity_mps) -> PuttResult:
        """Set the ball down at `position_m` (x, y) already rolling at `velocity_mps` (vx, vy),
        with the arm lifted clear: a stimpmeter release, or a ball arriving at the cup."""
        (x, y), (vx, vy) = np.asarray(position_m, float), np.asarray(velocity_mps, float)
        self._reset(self.swing_limits_radps[1], 0.0)
        s, d = self.scene, self.data
        d.qpos[s.swing_qpos] = RAISED_ARM_RAD
        d.ctrl[s.swing_actuator] = 0.0
        d.qpos[s.ball_qpos][:3] = [x, y, s.ball_rest_height((x, y))]
        radius = self.model.geom_size[s.ball_geom][0]
        d.qvel[s.ball_qvel] = [vx, vy, 0.0, -vy / radius, vx / radius, 0.0]  # pure rolling
        mujoco.mj_forward(self.model, d)
        samples = _Samples(self)
        return self._roll(samples, float("nan"), float("nan"), launch=(vx, vy))

    def _swing(self, samples: "_Samples") -> None:
        """Step until the head has struck and left the ball, then brake the head to 0 rad/s.

        Near the ball the steps shrink to the scene's strike timestep: the stiff strike contact
        lasts only a few milliseconds, and resolving it finely makes the launch repeatable."""
        m, d, s = self.model, self.data, self.scene
        sample_s, last_sample_s = SAMPLE_STEPS * s.timestep_s, d.time
        # Far from the ball, step in chunks of a sample, then one step at a time: the head cannot
        # cover the gap left within one chunk or step.
        for steps in (SAMPLE_STEPS, 1):
            gap_rad = 2.0 * d.ctrl[s.swing_actuator] * steps * s.timestep_s
            while d.qpos[s.swing_qpos] + gap_rad < -STRIKE_ZONE_RAD:
                mujoco.mj_step(m, d, steps)
                samples.steps["stroke"] += steps
                self._check_health()
                if d.time - last_sample_s >= sample_s - 1e-9:
                    samples.take()
                    last_sample_s = d.time
        m.opt.timestep = s.strike_timestep_s
        touched = False
        while True:
            mujoco.mj_step(m, d)
            samples.steps["strike"] += 1
            self._check_health()  # MuJoCo resets the data on a warning, so check every step here
            touching = self._head_touches_ball()
            touched |= touching
            if touched and not touching:
                break
            if d.time - last_sample_s >= sample_s - 1e-9:
                samples.take()
                last_sample_s = d.time
            if d.time > self.time_limit_s:
                raise SimulationError(f"the head never struck the ball within {self.time_limit_s} s")
        m.opt.timestep = s.timestep_s
        samples.take()  # the moment of separation
        d.ctrl[s.swing_actuator] = 0.0

    def _roll(self, samples: "_Samples", swing_radps: float, direction_deg: float, *, launch=None) -> PuttResult:
        """Step until the ball rests, drops, leaves the green, or time runs out, a sample at a time
        (`_roll_sample`, then `_stop_after_sample`). With the compiled kernel
        (putter.plane_roll), the samples on the tangent plane are rolled in C, the same loop bit
        for bit, and only those near the cup here."""
        m, d, s = self.model, self.data, self.scene
        launch = d.qvel[s.ball_qvel][:2].copy() if launch is None else np.asarray(launch, float)
        m.opt.integrator = s.roll_integrator
        rest_samples = int(round(self.rest_duration_s / (SAMPLE_STEPS * m.opt.timestep)))
        qpos, qvel = self._ball_qpos, self._ball_qvel
        if not math.isfinite(sum(qpos.tolist()) + sum(qvel.tolist())):  # the strike's last step is unchecked
            raise SimulationError(f"MuJoCo diverged at t={d.time:.3f} s (the ball's state is not finite)")
        still, reason = 0, None
        try:
            while reason is None:
                if self._compiled_roll is not None and self._clear_of_the_cup_zone():
                    if not self._on_plane:
                        self._roll_on_plane(True)
                    stop, still = self._compiled_roll.run(samples, still, rest_samples)
                    if stop in _KERNEL_STOPS:
                        reason = _KERNEL_STOPS[stop]
                        break
                    if stop is Stop.WARNED:
                        self._check_health()  # raises its SimulationError
                        raise RuntimeError("the compiled roll saw a MuJoCo warning that _check_health did not")
                    if stop is Stop.BAD_STATE:
                        self._stop_after_sample(still, rest_samples)  # raises its SimulationError
                        raise RuntimeError("the compiled roll and _stop_after_sample disagree on a bad state")
                    # Stop.ZONE: the next sample is on the heightfields
                self._roll_sample(samples.steps)
                samples.take()
                reason, still = self._stop_after_sample(still, rest_samples)
        finally:
            if self._on_plane:
                self._roll_on_plane(False)  # leave the model as a reset leaves it

        final = d.qpos[s.ball_qpos][:3].copy()
        arrays = samples.arrays()
        holed = reason is StopReason.HOLED
        miss_d, miss_b = (0.0, 0.0) if holed else miss_of(self._start, self._hole, final[:2])
        path_d, path_b = (0.0, 0.0) if holed else path_miss_of(self._start, self._hole,
                                                                 arrays["ball_positions_m"][:, :2])
        return PuttResult(
            swing_radps=swing_radps, direction_deg=direction_deg, stop_reason=reason,
            final_position_m=final, launch_speed_mps=float(np.hypot(*launch)),
            launch_direction_deg=bearing_deg(launch),
            miss_distance_m=miss_d, miss_bearing_deg=miss_b, path_miss_distance_m=path_d,
            path_miss_bearing_deg=path_b, sim_time_s=float(d.time), **arrays,
        )

    def _stop_after_sample(self, still: int, rest_samples: int) -> tuple[StopReason | None, int]:
        """The checks after each roll sample (putter/_plane_roll.c makes the same): raises
        SimulationError on a bad state; returns why the roll stops (None: on) and the count of
        samples at rest so far, `still` before this one."""
        d, s = self.data, self.scene
        x, y, z = self._ball_qpos[:3].tolist()
        if not math.isfinite(x + y + z):  # MuJoCo warns of a bad state only on the next step
            raise SimulationError(f"MuJoCo diverged at t={d.time:.3f} s (the ball's position is not finite)")
        if z < s.floor_height_m:
            raise SimulationError(f"the ball fell through the green at t={d.time:.3f} s "
                                  f"(z = {z:.3f} m, below the cup floor)")
        if self._on_plane and z < self._plane_pos[2]:
            raise SimulationError(f"the ball sank through the tangent plane at t={d.time:.3f} s "
                                  f"(its centre {self._plane_pos[2] - z:.3f} m below the green)")
        if self._in_cup(x, y, z):
            return StopReason.HOLED, still
        if not self._on_green(x, y):
            return StopReason.OFF_GREEN, still
        vx, vy, vz = self._ball_qvel[:3].tolist()
        still = still + 1 if math.sqrt(vx * vx + vy * vy + vz * vz) < self.rest_speed_mps else 0
        if still >= rest_samples:
            return StopReason.AT_REST, still
        if d.time >= self.time_limit_s:
            return StopReason.TIMEOUT, still
        return None, still

    def _roll_sample(self, steps: dict) -> None:
        """Roll on for one trajectory sample (SAMPLE_STEPS steps of the scene's timestep): on the
        heightfields, or with a tangent plane on the plane while the ball cannot reach the cup zone
        within the sample (the plane placed before each of its steps) and on the heightfields
        otherwise; `steps` counts the steps per phase. Raises SimulationError when MuJoCo warned."""
        m, d, s = self.model, self.data, self.scene
        if s.plane is not None:
            on_plane = self._clear_of_the_cup_zone()
            if on_plane != self._on_plane:
                self._roll_on_plane(on_plane)
            if on_plane:
                place, plane_pos, plane_quat = s.plane.place, self._plane_pos, self._plane_quat
                for _ in range(self._plane_steps):
                    x, y = self._ball_qpos[:2].tolist()
                    place(plane_pos, plane_quat, x, y)
                    mujoco.mj_step(m, d)
                steps["plane"] += self._plane_steps
                self._check_health()
                return
        mujoco.mj_step(m, d, SAMPLE_STEPS)
        steps["roll"] += SAMPLE_STEPS
        self._check_health()

    def _clear_of_the_cup_zone(self) -> bool:
        """The ball cannot come within the scene's cup_zone_radius_m of the hole in the next sample
        (at its speed now): that sample can roll on the tangent plane."""
        s = self.scene
        x, y = self._ball_qpos[:2].tolist()
        vx, vy = self._ball_qvel[:2].tolist()
        reach_m = _length(vx, vy) * SAMPLE_STEPS * s.timestep_s  # how far the ball gets in this sample
        return _length(x - self._hole[0], y - self._hole[1]) - reach_m >= s.cup_zone_radius_m

    def _roll_on_plane(self, on: bool) -> None:
        """Switch the roll onto the tangent plane (its integrator and timestep) or back onto the
        heightfields."""
        m, s = self.model, self.scene
        s.use_plane(m, on)
        m.opt.integrator = s.plane_integrator if on else s.roll_integrator
        m.opt.timestep = s.plane_timestep_s if on else s.timestep_s
        self._on_plane = on

    def _in_cup(self, x: float, y: float, z: float) -> bool:
        """Dropped: inside the cup's radius and the ball's centre a diameter below the rim."""
        return (_length(x - self._hole[0], y - self._hole[1]) < CUP_RADIUS_M
                and z < self.scene.rim_height_m - BALL_DIAMETER_M)


class OnGreenMask:
    """`green.contains` precomputed on a grid of `cell_m` cells, for a cheap check in the putt loop
    (a green without an outline is its rectangle, and needs no grid)."""

    def __init__(self, green, cell_m: float):
        self._size = green.size_m
        self._mask, self._scale = None, (0.0, 0.0)
        if green.outline_m is not None:
            n_cols, n_rows = (int(round(extent / cell_m)) + 1 for extent in green.size_m)
            y, x = np.meshgrid(np.linspace(0, self._size[1], n_rows), np.linspace(0, self._size[0], n_cols),
                               indexing="ij")
            self._mask = np.asarray(green.contains(np.stack([x, y], axis=-1)))
            self._scale = ((n_cols - 1) / self._size[0], (n_rows - 1) / self._size[1])

    def layout(self) -> tuple[np.ndarray | None, tuple[float, float], tuple[float, float]]:
        """The grid (rows along y; None for a rectangle), the cells per metre (x, y) and the green's
        size (x, y): what putter/_plane_roll.c looks up as `__call__` does."""
        return self._mask, self._scale, self._size

    def __call__(self, x: float, y: float) -> bool:
        if not (0.0 <= x <= self._size[0] and 0.0 <= y <= self._size[1]):
            return False
        return self._mask is None or bool(self._mask[int(round(y * self._scale[1])), int(round(x * self._scale[0]))])


class _Samples:
    """Trajectory samples of the ball and arm bodies, taken every SAMPLE_STEPS steps, in arrays that
    grow as needed (the compiled plane roll writes its rows into them too)."""

    def __init__(self, sim: PuttSimulator, capacity: int = 1024):
        self._data, self._views = sim.data, (sim._ball_qpos, *sim._arm_views)
        arm_bodies = len(sim._arm_bodies)
        self._arrays = (np.empty(capacity), np.empty((capacity, 7)), np.empty((capacity, arm_bodies, 3)),
                        np.empty((capacity, arm_bodies, 4)))
        self.count = 0
        self.steps = {"stroke": 0, "strike": 0, "roll": 0, "plane": 0}  # mj_step calls per phase
        self.take()

    @property
    def capacity(self) -> int:
        return len(self._arrays[0])

    def buffers(self) -> tuple[np.ndarray, ...]:
        """The rows' arrays: times, ball qpos (7), arm body positions and quaternions."""
        return self._arrays

    def grow(self) -> None:
        self._arrays = tuple(np.concatenate([a, np.empty_like(a)]) for a in self._arrays)

    def take(self) -> None:
        if self.count == self.capacity:
            self.grow()
        times, ball, arm_pos, arm_quat = self._arrays
        row = self.count
        times[row] = self._data.time
        ball[row], arm_pos[row], arm_quat[row] = self._views
        self.count += 1

    def arrays(self) -> dict:
        times, ball, arm_pos, arm_quat = (a[: self.count].copy() for a in self._arrays)
        return {"times_s": times, "ball_positions_m": ball[:, :3], "ball_quats_wxyz": ball[:, 3:],
                "arm_positions_m": arm_pos, "arm_quats_wxyz": arm_quat, "step_counts": dict(self.steps)}
