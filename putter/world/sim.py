"""Simulate one putt: the arm swings, strikes the ball, and the ball rolls until it stops.

A putt ends for one of four reasons (`StopReason`): the ball is at rest (for
`rest_duration_s`, not a momentary pause), it dropped into the cup, it left
the green, or the time limit passed.
"""

from __future__ import annotations

import collections
import dataclasses
import math

import mujoco
import numpy as np

from controllers.conventions import bearing_deg, wrap_deg
from putter.world.greens import GreenError
from putter.world.roll import SAMPLE_STEPS, OnGreenMask, Roll, Samples, SimulationError, StopReason, check_health
from putter.world.rules import BALL_DIAMETER_M, BALL_RADIUS_M
from putter.world.scene import BACKSWING_RAD, SWING_PIVOT_HEIGHT_M, Scene, SceneSettings, build_scene

STRIKE_ZONE_RAD = 0.002  # within this swing angle of the ball (the head meets it at 0), step at the strike timestep
# The step before the face meets the ball is cut short to end with the two this far into each other, so that
# every strike's contact begins at the start of a step: 1 um, against the 0.2 mm the head covers in a strike
# step at 2 m/s. Left to the step grid, the contact would begin anywhere within a step, and the launch would
# jump by up to 2 % between commands a thousandth apart (docs/RESULTS.md, "Launch").
CONTACT_START_OVERLAP_M = 1e-6
DISABLE_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
# Until the face is this many strike steps from the ball, the ball is held at rest and nothing's contacts
# are stepped (PuttSimulator.stroke); then the green's contact carries the ball's weight again.
HELD_STRIKE_STEPS = 5
# The strike zone's gap: the strike's contact steps begin once the time to close the face's gap to the ball, up
# to this, is within HELD_STRIKE_STEPS strike steps (for the fastest swings, as soon as the strike zone is
# entered). The held steps before are counted from the whole gap, measured up to STRIKE_GAP_SEARCH_M, beyond
# the widest a stroke leaves for the strike (the zone and two 1 ms steps of the fastest swing): however they are
# grouped, they end at the same step.
STRIKE_ZONE_GAP_M = STRIKE_ZONE_RAD * SWING_PIVOT_HEIGHT_M
STRIKE_GAP_SEARCH_M = 0.05
SETTLE_S = 0.1  # the ball set down on the green rests in its contact within this (solref's 5 ms time constant)
RAISED_ARM_RAD = -1.0  # swing angle that parks the head clear of a released ball
MIN_SWING_RADPS = 0.1  # slower swings barely reach the ball; the velocity motor's range starts here
PATH_START_RADIUS_M = 2 * BALL_DIAMETER_M


class CommandError(ValueError):
    """A motor command outside the actuator's limits, or not finite."""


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
    step_counts: dict  # mj_step calls per phase: stroke (1 ms), strike (strike timestep), roll, plane (roll on
    # it), skid (the skid on it)
    head_speed_mps: float = float("nan")  # the face's speed along the aim when it meets the ball (nan: a release)

    @property
    def holed(self) -> bool:
        return self.stop_reason is StopReason.HOLED

    def summary(self) -> dict:
        """The JSON-ready outcome (the keys scripts rely on)."""
        return {
            "stop_reason": self.stop_reason.value,
            "final_position_m": [round(float(v), 6) for v in self.final_position_m],
            "launch_speed_mps": round(self.launch_speed_mps, 6),
            "head_speed_mps": round(self.head_speed_mps, 6),
            "launch_direction_deg": round(self.launch_direction_deg, 6),
            "miss_distance_m": round(self.miss_distance_m, 6),
            "miss_bearing_deg": round(self.miss_bearing_deg, 6),
            "path_miss_distance_m": round(self.path_miss_distance_m, 6),
            "path_miss_bearing_deg": round(self.path_miss_bearing_deg, 6),
            "swing_radps": self.swing_radps,
            "direction_deg": self.direction_deg,
            "sim_time_s": round(self.sim_time_s, 4),
        }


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

    A putt is `stroke` (the swing up to the moment the head leaves the ball), then the roll
    (`putter.world.roll.Roll`, the simulator's `roll`).

    Args:
      green: a `putter.world.greens.Green`.
      settings: scene settings (cell size, cup carving, what the ball rolls on).
      time_limit_s: simulated time after which a putt stops as `timeout`.
      rest_speed_mps: the ball is at rest below this speed...
      rest_duration_s: ...held for this long.
      result_cache_size: how many recent putts' results to keep for repeated commands (0: none).
      compiled_roll: roll on the tangent plane with the C kernel (putter.world.plane_roll) when it was
        built; False: always in Python (the same results, bit for bit, more slowly).
      sample_capacity: the trajectory rows a putt's sample arrays start with (they double when full).
    """

    def __init__(self, green, *, settings: SceneSettings = SceneSettings(), time_limit_s: float = 30.0,
                 rest_speed_mps: float = 0.005, rest_duration_s: float = 0.3, result_cache_size: int = 64,
                 compiled_roll: bool = True, sample_capacity: int = 1024):
        self.scene: Scene = build_scene(green, settings)
        _check_the_ball_rests_at_the_start(green, self.scene.rolling_friction)
        self.green = green
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.time_limit_s = time_limit_s
        self.rest_speed_mps = rest_speed_mps
        self.rest_duration_s = rest_duration_s
        self.result_cache_size = result_cache_size
        self.sample_capacity = sample_capacity
        self._results: collections.OrderedDict[tuple[float, float], PuttResult] = collections.OrderedDict()
        self.cache_hits = 0  # putts answered from the result cache
        self.head_speed_mps = float("nan")  # the last stroke's head speed at impact (PuttSimulator.stroke)
        self._start = np.asarray(green.start_m, float)
        self.roll = Roll(self.scene, self.data, OnGreenMask(green, settings.cell_m), compiled=compiled_roll)
        arm_bodies = [self.model.body("yaw_base").id, self.model.body("arm").id]
        assert arm_bodies[1] == arm_bodies[0] + 1, "the arm body must follow its yaw base"
        arm = slice(arm_bodies[0], arm_bodies[0] + 2)
        self._arm_views = (self.data.xpos[arm], self.data.xquat[arm])
        head, ball = self.scene.head_geom, self.scene.ball_geom
        self._head_ball = ([head, ball], [ball, head])  # a contact's geom pair, either way round
        hi = self.model.actuator_ctrlrange[self.scene.swing_actuator][1]
        self.swing_limits_radps = (MIN_SWING_RADPS, float(hi))
        lo, hi = np.degrees(self.model.actuator_ctrlrange[self.scene.direction_actuator])
        self.direction_limits_deg = (float(lo), float(hi))
        self._settled_ball_qpos = self._settle_the_ball()

    def _settle_the_ball(self) -> np.ndarray:
        """The ball's qpos at rest on the green at the start: set down there (`reset`), then stepped
        with the arm held at the top of its backswing for SETTLE_S, as long as the soft contact takes to
        carry its weight."""
        self.reset(0.0, 0.0)
        steps = int(round(SETTLE_S / self.scene.timestep_s))
        mujoco.mj_step(self.model, self.data, steps)
        check_health(self.data)
        return self.data.qpos[self.scene.ball_qpos].copy()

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
    def reset(self, swing_radps: float, direction_deg: float, *, forward: bool = True) -> None:
        """The state every putt starts from: the ball at the green's start, the arm at the top of its
        backswing aimed at `direction_deg`, its motors commanded to swing at `swing_radps`; the
        model stepping as the stroke does (Scene.enter "stroke"). With `forward` False only the bodies'
        poses are computed (mj_kinematics), as a stroke needs before its first step computes the rest."""
        m, d, s = self.model, self.data, self.scene
        mujoco.mj_resetData(m, d)
        m.opt.disableactuator = 0  # the swing motor drives again (stroke releases it for the strike)
        s.enter(m, "stroke")
        self.roll.reset()  # the stroke and the strike stand on the heightfields; a ball at rest holds by its rolling friction
        d.qpos[s.ball_qpos] = [*s.ball_start_m, 1.0, 0.0, 0.0, 0.0]
        yaw_rad = math.radians(direction_deg)
        d.qpos[s.yaw_qpos] = yaw_rad  # the direction servo has settled before the stroke
        d.qpos[s.swing_qpos] = -BACKSWING_RAD
        d.ctrl[s.direction_actuator] = yaw_rad
        d.ctrl[s.swing_actuator] = swing_radps
        (mujoco.mj_forward if forward else mujoco.mj_kinematics)(m, d)

    def address(self, direction_deg: float) -> None:
        """Set up the pose every putt starts from: the ball at rest at the start and the arm at the
        top of its backswing, aimed at `direction_deg`, the swing motor stopped."""
        self.check_command(self.swing_limits_radps[0], direction_deg)
        self.reset(0.0, float(direction_deg))

    def head_touches_ball(self) -> bool:
        d = self.data
        return any(pair in self._head_ball for pair in d.contact.geom[: d.ncon].tolist())

    def new_samples(self) -> Samples:
        """Empty trajectory arrays for one putt, holding the current state as their first row."""
        return Samples(self.data, self.roll.ball_qpos, *self._arm_views, capacity=self.sample_capacity)

    def putt(self, swing_radps: float, direction_deg: float) -> PuttResult:
        """Swing at `swing_radps` (velocity motor) aimed at `direction_deg` (direction motor)."""
        swing_radps, direction_deg = float(swing_radps), float(direction_deg)
        self.check_command(swing_radps, direction_deg)
        key = (swing_radps, direction_deg)
        if key in self._results:
            self._results.move_to_end(key)
            self.cache_hits += 1
            return self._results[key]
        samples = self.stroke(swing_radps, direction_deg)
        result = self._roll_out(samples, swing_radps, direction_deg, head_speed_mps=self.head_speed_mps)
        if self.result_cache_size > 0:
            for value in vars(result).values():
                if isinstance(value, np.ndarray):
                    value.flags.writeable = False  # shared by every caller that repeats the command
            self._results[key] = result
            if len(self._results) > self.result_cache_size:
                self._results.popitem(last=False)
        return result

    def release(self, position_m, velocity_mps) -> PuttResult:
        """Set the ball down at `position_m` (x, y) already rolling at `velocity_mps` (vx, vy; along the
        green's slope there, so its vertical speed follows the slope), with the arm lifted clear: a
        stimpmeter release, or a ball arriving at the cup."""
        (x, y), (vx, vy) = np.asarray(position_m, float), np.asarray(velocity_mps, float)
        self.reset(self.swing_limits_radps[1], 0.0)
        s, d = self.scene, self.data
        d.qpos[s.swing_qpos] = RAISED_ARM_RAD
        d.ctrl[s.swing_actuator] = 0.0
        d.qpos[s.ball_qpos][:3] = [x, y, s.ball_rest_height((x, y))]
        radius = self.model.geom_size[s.ball_geom][0]
        # along the green (its slope lifts the velocity), rolling: w = n x v / r, n the green's normal
        slope_x, slope_y = self.green.gradient_at((x, y))
        velocity = np.array([vx, vy, slope_x * vx + slope_y * vy])
        normal = np.array([-slope_x, -slope_y, 1.0]) / math.sqrt(1.0 + slope_x**2 + slope_y**2)
        d.qvel[s.ball_qvel] = [*velocity, *(np.cross(normal, velocity) / radius)]
        mujoco.mj_forward(self.model, d)
        return self._roll_out(self.new_samples(), float("nan"), float("nan"), launch=(vx, vy))

    def stroke(self, swing_radps: float, direction_deg: float) -> Samples:
        """`reset`, then step until the head has struck and left the ball, and brake the head to
        0 rad/s. Returns the trajectory so far; the data is left at the moment of separation, and
        `head_speed_mps` holds the face's speed along the aim as it met the ball.

        Near the ball the steps shrink to the scene's strike timestep: the stiff strike contact
        lasts about a millisecond, and resolving it finely makes the launch repeatable. There the
        swing motor lets go (its actuator group disabled), so that the head strikes as a free body
        of its own effective mass, as a putter head does: the contact is far shorter than anything
        a golfer's hands add through the shaft. The strike's restitution is then the contact's
        (models/putting_green.xml, docs/RESULTS.md "Launch"). The step in which the face would reach
        the ball is cut short at the touch (`_step_to_the_contact`), so that the contact is stepped
        alike for every command, and the launch grows smoothly with the swing."""
        self.reset(swing_radps, direction_deg, forward=False)
        samples = self.new_samples()
        m, d, s = self.model, self.data, self.scene
        last_sample_s = d.time
        # Far from the ball, step in chunks of a sample, then one step at a time: the head cannot
        # cover the gap left within one chunk or step (the single steps that all leave it so are taken in
        # one call, `_held_stroke_steps`). Nothing touches there but the resting ball and
        # the green, so until the face is HELD_STRIKE_STEPS strike steps from the ball the steps skip the
        # contacts (the ball's on the heightfield is most of a step's cost), and the ball is held where it
        # rests, settled into the green (`_settle_the_ball`); the last steps before the strike step it on
        # the green again, so that the strike meets a ball pressed on the green by its weight.
        for steps in (SAMPLE_STEPS, 1):
            gap_rad = 2.0 * d.ctrl[s.swing_actuator] * steps * s.timestep_s
            while d.qpos[s.swing_qpos] + gap_rad < -STRIKE_ZONE_RAD:
                batch = steps if steps > 1 else self._steps_before_a_sample(
                    self._held_stroke_steps(gap_rad), s.timestep_s, last_sample_s)
                last_sample_s = self._step_held(batch, "stroke", samples, last_sample_s)
        s.enter(m, "strike")
        m.opt.disableactuator = 1 << int(m.actuator_group[s.swing_actuator])
        self.roll.set_skidding(True)  # the struck ball slides on the green
        touched = False
        while True:
            if not touched:
                gap_m = self._gap_to_the_ball_m()
                to_the_ball_s = self._time_to_the_ball_s(min(gap_m, STRIKE_ZONE_GAP_M))
                cut = self._step_to_the_contact(to_the_ball_s)
                samples.steps["strike"] += cut
                if not cut and to_the_ball_s > HELD_STRIKE_STEPS * s.strike_timestep_s:
                    # the steps that all find the face that far yet, counted from the whole gap, in one call
                    held = self._held_strike_steps(self._time_to_the_ball_s(gap_m), last_sample_s)
                    last_sample_s = self._step_held(held, "strike", samples, last_sample_s)
                    continue
            swing_before_radps = float(d.qvel[s.swing_qvel])
            mujoco.mj_step(m, d)
            samples.steps["strike"] += 1
            check_health(d)  # MuJoCo resets the data on a warning, so check every step here
            touching = self.head_touches_ball()
            if touching and not touched:  # the contact this step found: the face had not yet pushed
                self.head_speed_mps = swing_before_radps * SWING_PIVOT_HEIGHT_M
            touched |= touching
            if touched and not touching:
                break
            if self._sample_due(d.time, last_sample_s):
                samples.take()
                last_sample_s = d.time
            if d.time > self.time_limit_s:
                raise SimulationError(f"the head never struck the ball within {self.time_limit_s} s")
        s.enter(m, "stroke")
        m.opt.disableactuator = 0
        samples.take()  # the moment of separation
        d.ctrl[s.swing_actuator] = 0.0
        return samples

    def _gap_to_the_ball_m(self) -> float:
        """The distance between the face and the ball (up to STRIKE_GAP_SEARCH_M)."""
        m, d, s = self.model, self.data, self.scene
        mujoco.mj_kinematics(m, d)  # the geoms where the last step left them
        return mujoco.mj_geomDistance(m, d, s.head_geom, s.ball_geom, STRIKE_GAP_SEARCH_M, None)

    def _time_to_the_ball_s(self, gap_m: float) -> float:
        """How long the face takes to close `gap_m` and meet the ball (CONTACT_START_OVERLAP_M into it), at the
        swing's speed times the pivot's height (the head flies free in the strike zone: its speed changes
        by parts in a million a step)."""
        closing_mps = float(self.data.qvel[self.scene.swing_qvel]) * SWING_PIVOT_HEIGHT_M
        return (gap_m + CONTACT_START_OVERLAP_M) / closing_mps if closing_mps > 0 else math.inf

    def _step_held(self, steps: int, phase: str, samples: Samples, last_sample_s: float) -> float:
        """`steps` steps in one call, skipping every contact, then the ball held where it settled; counted
        for `phase`, MuJoCo's health checked, and the trajectory sample taken if one falls due. Returns
        the time of the last sample taken."""
        m, d, s = self.model, self.data, self.scene
        m.opt.disableflags |= DISABLE_CONTACT
        try:
            mujoco.mj_step(m, d, steps)
        finally:
            m.opt.disableflags &= ~DISABLE_CONTACT
        d.qpos[s.ball_qpos], d.qvel[s.ball_qvel] = self._settled_ball_qpos, 0.0
        samples.steps[phase] += steps
        check_health(d)
        if self._sample_due(d.time, last_sample_s):
            samples.take()
            return d.time
        return last_sample_s

    def _held_stroke_steps(self, step_rad: float) -> int:
        """How many single stroke steps from now all find the swing more than `step_rad` (the most a step
        covers, the stroke's bound of twice the commanded speed) short of the strike zone: n steps, with
        the swing now n `step_rad` short of it at least; at least 1."""
        room_rad = -STRIKE_ZONE_RAD - float(self.data.qpos[self.scene.swing_qpos])
        return max(int(room_rad / step_rad) - 1, 1)

    def _held_strike_steps(self, to_the_ball_s: float, last_sample_s: float) -> int:
        """How many strike steps from now all find the face more than HELD_STRIKE_STEPS steps from the ball
        (it closes at an all but constant speed: a step to spare), none but the last bringing the next
        trajectory sample due (`_steps_before_a_sample`); at least 1. Stepped in one call they are the steps
        the loop would take one at a time, bit for bit."""
        dt = self.scene.strike_timestep_s
        return self._steps_before_a_sample(max(int(to_the_ball_s / dt) - HELD_STRIKE_STEPS - 1, 1), dt, last_sample_s)

    def _steps_before_a_sample(self, steps: int, dt: float, last_sample_s: float) -> int:
        """`steps` steps of `dt`, or fewer: up to the first that brings the next trajectory sample due
        (`_sample_due`, on the time MuJoCo adds up a step at a time, as here)."""
        time_s = self.data.time
        for k in range(1, steps + 1):
            time_s += dt
            if self._sample_due(time_s, last_sample_s):
                return k
        return steps

    def _sample_due(self, time_s: float, last_sample_s: float) -> bool:
        """Whether the stroke's next trajectory sample is due at `time_s`: a sample's time after the last."""
        return time_s - last_sample_s >= SAMPLE_STEPS * self.scene.timestep_s - 1e-9

    def _step_to_the_contact(self, duration_s: float) -> int:
        """If the face would meet the ball (in `duration_s`, `_time_to_the_ball_s`) within the next two
        strike steps, step once, until it touches, so that the contact starts with the next step; the
        steps taken (0 or 1)."""
        m, d, s = self.model, self.data, self.scene
        if 0.0 < duration_s < 2.0 * s.strike_timestep_s:  # within two steps: a full step could end just short
            m.opt.timestep = duration_s
            mujoco.mj_step(m, d)
            m.opt.timestep = s.strike_timestep_s
            check_health(d)
            return 1
        return 0

    def _roll_out(self, samples: Samples, swing_radps: float, direction_deg: float, *, launch=None,
                  head_speed_mps: float = float("nan")) -> PuttResult:
        """Roll the ball from the data's state (`Roll.run`) and read the putt's result."""
        d, s = self.data, self.scene
        launch = d.qvel[s.ball_qvel][:2].copy() if launch is None else np.asarray(launch, float)
        reason = self.roll.run(samples, rest_speed_mps=self.rest_speed_mps, rest_duration_s=self.rest_duration_s,
                               time_limit_s=self.time_limit_s)
        final = d.qpos[s.ball_qpos][:3].copy()
        arrays = samples.arrays()
        holed = reason is StopReason.HOLED
        hole = self.roll.hole_m
        miss_d, miss_b = (0.0, 0.0) if holed else miss_of(self._start, hole, final[:2])
        path_d, path_b = (0.0, 0.0) if holed else path_miss_of(self._start, hole, arrays["ball_positions_m"][:, :2])
        return PuttResult(
            swing_radps=swing_radps, direction_deg=direction_deg, stop_reason=reason,
            final_position_m=final, launch_speed_mps=float(np.hypot(*launch)),
            launch_direction_deg=bearing_deg(launch),
            miss_distance_m=miss_d, miss_bearing_deg=miss_b, path_miss_distance_m=path_d,
            path_miss_bearing_deg=path_b, sim_time_s=float(d.time), head_speed_mps=head_speed_mps, **arrays,
        )
