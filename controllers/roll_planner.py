"""The desired (swing, yaw) of the next putt, planned on a model of the green fitted from the
paths seen so far (controllers.roll_model); beyond the thesis's per-part miss correction.

After each putt the planner adds the path to its model, rolls a grid of candidate commands
around the last one through the model, refines around the best with a finer grid and Newton
steps: the candidate whose modelled pass by the hole (roll_model.hole_approach) goes through it
with STRENGTH_WINDOW_M of the roll `aim_past_hole_m` past it left over. With
`bias_correction` the goal is shifted by what the model got wrong on the last putt, so that a
model that is off by a constant still lands the next putt (iterative learning control). When no
candidate comes within `accept_cost` (a hill whose crest sends every ball that clears it past
the hole fast), it looks again for a faster pass that is closer to the hole's centre: the cup
still takes a ball at FAST_SPEED_MPS within FAST_SIDE_M of its centre (RESULTS.md, cup capture
off centre). When that fails too, it says nothing and the agent falls back to its per-part
correction.

Before any of that, a putt that passed the hole faster than the window but slowly enough to
drop, and close by, is held (`held_command`): the next putt keeps its swing and only re-aims, on the
line through the passes seen at that swing. On a hill's ridge the pass moves by decimetres for
a change of swing far below the model's error, and with the bias correction's swing changes the
planner circled there (RESULTS.md, `tuned`).

The launch map (how the strike sends the ball off) belongs to the putter, not the green, so it
carries over from green to green, starting from the putter's calibration (`putter_launches`, measured
on a flat green by scripts/calibrate_putter.py); on a new green `first_putt` plans the first putt
with it on a guess of the green made from the observed states alone (roll_model.HillPrior). Once
the ball has left the start on this green, this green's own launches replace the carried ones: the
skid of a strike on a slope is not the flat green's. The guess stays as the slope model's prior
mean (SlopeField's base), so what one path cannot show (the hill's curvature across it) is the
guess's. With a depth camera's survey (controllers.elevation_map.ElevationMap) the guess is the
surveyed green (MappedGreen) instead of the hill the states give.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from controllers import persistence
from controllers.conventions import bearing_deg, stimp_decel_mps2, wrap_deg
from controllers.elevation_map import ElevationMap, MappedGreen
from controllers.persistence import Nullable
from controllers.roll_model import GRID_CELL_M, HillPrior, Launch, LaunchMap, SlopeField, hole_approach, \
    modelled_approach, path_kinematics, path_pass

STRENGTH_WINDOW_M = (-0.3, 0.6)  # the strength reading within this of the goal is fine (the ball drops up to ~1 m/s)
TOLERANCES_M = (0.05, 0.03)  # of the strength beyond that window, and of the side
FAST_SPEED_MPS = 1.4  # the fastest pass at the hole planned for when nothing slower is possible ...
FAST_SIDE_M = 0.015  # ... and the side tolerance then (the cup takes 1.4 m/s up to ~21 mm off centre: a margin)
CENTRE_WEIGHT = 0.5  # inside the window, the cost of its edge against its centre (a margin for the model's errors)
BIAS_LIMITS_M = (0.5, 0.3)  # a model this far off the last putt is in another regime (crested, or not): no plan
NEWTON_STEPS = 3
# The slope model's size at most, counted before it is allocated: its normal equations hold (bumps + 1)^2
# floats (4097^2: 134 MB), its gradient grid 16 bytes a cell (64 MB). The tuned preset on the largest
# green (a putt across 40 x 10 m: putter.world.greens.MAX_SIDE_M, putter.world.scene.MAX_SCENE_CELLS) needs 3996.
MAX_SLOPE_BUMPS = 4096
MAX_SLOPE_GRID_CELLS = 4_000_000
NEARNESS_WEIGHT = 0.1  # cost of moving the whole coarse span, against 1 for a miss of one tolerance
HOLD_SPEED_MPS = 1.55  # a pass that reached the hole this slowly would drop, centred (1.54-1.82 m/s by bearing) ...
HOLD_SIDE_M = 1.0  # ... and this close to it: the next putt keeps its swing and only re-aims
HOLD_TRIES = 8  # held putts at one swing before the swing is nudged up by HOLD_BUMP (a ridge can split its balls)
HOLD_BUMP = 0.005  # of log swing: also after a held swing re-aimed fell short of the hole (a crest's edge)
HOLD_STEP_DEG = 2.0  # the most a held putt re-aims
HOLD_SPREAD_DEG = 0.05  # passes spread over this much yaw measure the side's slope; closer ones take the model's
PRIOR_SIGMA_M = 1.05  # the first putt's guessed hill: its spread, the middle of the random greens' 0.6-1.5 m


@dataclasses.dataclass(frozen=True)
class Target:
    """What a candidate's modelled hole approach (strength, side) should be: `goal` (m), the strength
    window around it that is fine, and the tolerances (m) of the strength outside it and of the side."""

    goal: np.ndarray
    window_m: tuple[float, float] = STRENGTH_WINDOW_M
    tolerances_m: tuple[float, float] = TOLERANCES_M


@dataclasses.dataclass(frozen=True)
class HillGuess:
    """What the observed states say of the hill: its rise above the start-hole baseline (s3, m) and
    how far to the right of the line it stands (s5, m)."""

    rise_m: float
    right_m: float


@dataclasses.dataclass(frozen=True)
class PuttPath:
    """What the planner reads of one putt: the ball's path from the start (times in s, green-plane
    positions in m, orientations as w, x, y, z quaternions), the hole, the grass's stimp, and
    the ball's radius (its spin tells when its skid ends)."""

    times_s: np.ndarray
    xy_m: np.ndarray
    quats_wxyz: np.ndarray
    hole_xy_m: tuple[float, float]
    stimp_ft: float
    ball_radius_m: float


class RollPlanner:
    """Plans on one green at a time: `situation` (the observed states) changing starts afresh."""

    def __init__(self, config, *, swing_limits: tuple[float, float], yaw_limits: tuple[float, float],
                 aim_past_hole_m: float, source: str = "preset", survey_fit_spacing_m: float = 0.0):
        self.config = config
        self.survey_fit_spacing_m = survey_fit_spacing_m  # a survey's bumps are this far apart (MappedGreen)
        self.source = source  # the preset's file, named in a refusal
        self.swing_limits, self.yaw_limits = swing_limits, yaw_limits
        self.aim_past_hole_m = aim_past_hole_m
        self.situation: list | None = None
        self.frame: tuple | None = None  # (start_xy, hole_xy, stimp_ft)
        self.field: SlopeField | None = None
        self.guess: HillGuess | ElevationMap | None = None  # of the green in `frame`
        self.launches = LaunchMap()
        self.launches.launches = [Launch(swing, 0.0, *rest) for swing, *rest in config.putter_launches]  # yaw unused
        self.launches_here = 0  # the last of `launches` made on this green
        self.passes: list[list[float]] = []  # [log swing, yaw, observed strength, side, pass speed] per putt

    def _start(self, situation: list, start_xy, hole_xy, stimp_ft: float,
               guess: HillGuess | ElevationMap | None) -> None:
        c = self.config
        start, hole = np.asarray(start_xy, float), np.asarray(hole_xy, float)
        self._check_model_size(np.abs(hole - start) + 2 * c.margin_m)
        self.situation, self.frame, self.guess = situation, (start.tolist(), hole.tolist(), float(stimp_ft)), guess
        self.field = SlopeField(np.minimum(start, hole) - c.margin_m, np.maximum(start, hole) + c.margin_m,
                                spacing_m=c.spacing_m, ridge=c.ridge, smoothing=c.smoothing, decel_prior_mps2=stimp_decel_mps2(stimp_ft),
                                decel_prior_weight=c.decel_prior_weight,
                                base=None if guess is None else self._prior(start, hole, stimp_ft, guess))
        self.passes = []
        self.launches_here = 0

    def _prior(self, start, hole, stimp_ft: float, guess: HillGuess | ElevationMap) -> HillPrior | MappedGreen:
        """The guessed green. From a survey, the MappedGreen of it. From the states' HillGuess,
        HillPrior.from_rise: the round hill of spread PRIOR_SIGMA_M halfway along the line and
        `guess.right_m` to its right, whose rise above the start-hole baseline is `guess.rise_m`,
        over the model's box."""
        if isinstance(guess, ElevationMap):
            return MappedGreen(guess, start_m=start, fit_spacing_m=self.survey_fit_spacing_m,
                               decel_mps2=stimp_decel_mps2(stimp_ft))
        line = hole - start
        right = np.array([line[1], -line[0]]) / np.hypot(*line)
        margin = self.config.margin_m
        return HillPrior.from_rise(np.minimum(start, hole) - margin, np.maximum(start, hole) + margin,
                                   start_m=start, hole_m=hole, rise_m=guess.rise_m,
                                   centre_m=start + 0.5 * line + guess.right_m * right, sigma_m=PRIOR_SIGMA_M,
                                   decel_mps2=stimp_decel_mps2(stimp_ft))

    def _check_model_size(self, box_m: np.ndarray) -> None:
        """Refuse (PresetError) a slope model over `box_m` (x, y) with more than MAX_SLOPE_BUMPS bumps or
        MAX_SLOPE_GRID_CELLS cells of its gradient grid, counted before either is allocated."""
        from controllers.presets import PresetError

        bumps = math.prod(int(side / self.config.spacing_m + 0.5) + 1 for side in box_m)
        cells = math.prod(int(side / GRID_CELL_M + 0.5) + 1 for side in box_m)
        if bumps > MAX_SLOPE_BUMPS or cells > MAX_SLOPE_GRID_CELLS:
            raise PresetError(f"{self.source}: planner.spacing_m: a {box_m[0]:g} x {box_m[1]:g} m slope model "
                              f"(the putt and margin_m {self.config.margin_m:g} m around it) has {bumps} bumps at "
                              f"{self.config.spacing_m:g} m and {cells} grid cells; the limits are {MAX_SLOPE_BUMPS} "
                              f"and {MAX_SLOPE_GRID_CELLS}")

    def observe(self, situation: list, swing_radps: float, yaw_deg: float, putt: PuttPath,
                guess: HillGuess | ElevationMap | None = None) -> None:
        """Add one putt's path to the model; `guess`, of a green not putted on yet, is the model's prior mean."""
        path, times_s = np.asarray(putt.xy_m, float), np.asarray(putt.times_s, float)
        if situation != self.situation:
            self._start(situation, path[0], putt.hole_xy_m, putt.stimp_ft, guess)
        kinematics = path_kinematics(times_s, path, putt.quats_wxyz, putt.hole_xy_m, ball_radius_m=putt.ball_radius_m)
        if kinematics.skid_end is None:
            return
        self.field.add(kinematics)
        self.field.solve()
        skid_end = path[kinematics.skid_end]
        index = kinematics.skid_end
        velocity = (path[index + 1] - path[index - 1]) / (times_s[index + 1] - times_s[index - 1])
        offset = skid_end - path[0]
        self.launches.add(Launch(swing_radps, yaw_deg, float(np.hypot(*offset)),
                                 float(wrap_deg(bearing_deg(offset) - yaw_deg)), float(np.hypot(*velocity)),
                                 float(wrap_deg(bearing_deg(velocity) - yaw_deg))))
        self.launches_here += 1

    def modelled_misses(self, log_swing, yaw) -> tuple[np.ndarray, np.ndarray]:
        """The modelled hole approach (strength, side), in metres, of the commands (log swing, yaw)
        (arrays of one shape): the launch map's launches (this green's, once it has some) rolled on
        the fitted slope field."""
        start, hole, _ = self.frame
        launches = self.launches.latest(self.launches_here) if self.launches_here else self.launches
        positions, velocities = launches.predict(np.exp(log_swing), yaw, start)
        return modelled_approach(self.field, positions, velocities, start_xy=start, hole_xy=hole,
                               aim_past_hole_m=self.aim_past_hole_m, step_s=self.config.step_s,
                               max_time_s=self.config.max_time_s)

    def _cost(self, log_swing, yaw, target: Target, origin) -> np.ndarray:
        strength, side = self.modelled_misses(log_swing, yaw)
        c = self.config
        goal, (low, high), tolerances = target.goal, target.window_m, target.tolerances_m
        outside = np.clip(strength - goal[0] - high, 0.0, None) + np.clip(strength - goal[0] - low, None, 0.0)
        off_centre = (strength - goal[0] - 0.5 * (low + high)) / (0.5 * (high - low))
        return ((outside / tolerances[0]) ** 2 + CENTRE_WEIGHT * np.minimum(off_centre**2, 1.0)
                + ((side - goal[1]) / tolerances[1]) ** 2
                + NEARNESS_WEIGHT * (((log_swing - origin[0]) / c.swing_span) ** 2
                                     + ((yaw - origin[1]) / c.yaw_span_deg) ** 2))

    def _clip(self, log_swing, yaw):
        return (np.clip(log_swing, *(math.log(v) for v in self.swing_limits)), np.clip(yaw, *self.yaw_limits))

    def _search(self, centre, spans, points, target: Target, origin):
        """The grid's best candidate (log swing, yaw) and its cost."""
        log_swing, yaw = self._clip(centre[0] + np.linspace(-spans[0], spans[0], points[0]),
                                    centre[1] + np.linspace(-spans[1], spans[1], points[1]))
        grid_s, grid_y = (g.ravel() for g in np.meshgrid(log_swing, yaw, indexing="ij"))
        cost = self._cost(grid_s, grid_y, target, origin)
        best = int(np.argmin(cost))
        return (float(grid_s[best]), float(grid_y[best])), float(cost[best])

    def _newton(self, point, cost, steps, target: Target, origin):
        """Newton steps on the modelled hole approach from `point`, with the model's Jacobian by
        finite differences (a tenth of the fine grid's steps); each kept only if it lowers the
        cost. While the strength is inside the target's window only the side is solved for, along
        the yaw; outside it both, for the window's nearer edge."""
        goal, (low, high) = target.goal, target.window_m
        for _ in range(NEWTON_STEPS):
            delta = (0.1 * steps[0], 0.1 * steps[1])
            log_swing = np.array([point[0], point[0] + delta[0], point[0]])
            yaw = np.array([point[1], point[1], point[1] + delta[1]])
            strength, side = self.modelled_misses(log_swing, yaw)
            target_strength = float(np.clip(strength[0], goal[0] + low, goal[0] + high))
            if target_strength == strength[0]:
                slope = (side[2] - side[0]) / delta[1]
                if abs(slope) < 1e-12:
                    break
                step = np.array([0.0, (goal[1] - side[0]) / slope])
            else:
                misses = np.stack([strength, side])  # (2, 3)
                jacobian = (misses[:, 1:] - misses[:, :1]) / np.array(delta)
                if abs(np.linalg.det(jacobian)) < 1e-12:
                    break
                step = np.linalg.solve(jacobian, np.array([target_strength, goal[1]]) - misses[:, 0])
            step = np.clip(step, [-s for s in steps], steps)
            candidate = self._clip(np.array([point[0] + step[0]]), np.array([point[1] + step[1]]))
            new_cost = float(self._cost(*candidate, target, origin)[0])
            if new_cost >= cost:
                break
            point, cost = (float(candidate[0][0]), float(candidate[1][0])), new_cost
        return point, cost

    def _refined_search(self, origin, target: Target):
        """The coarse grid around `origin`, a fine grid one coarse step around its best, then
        Newton steps: the best (log swing, yaw) for `target` and its cost."""
        c = self.config
        best, _ = self._search(origin, (c.swing_span, c.yaw_span_deg), c.coarse_points, target, origin)
        steps = (2 * c.swing_span / (c.coarse_points[0] - 1), 2 * c.yaw_span_deg / (c.coarse_points[1] - 1))
        best, cost = self._search(best, steps, c.fine_points, target, origin)
        fine_steps = (2 * steps[0] / (c.fine_points[0] - 1), 2 * steps[1] / (c.fine_points[1] - 1))
        return self._newton(best, cost, fine_steps, target, origin)

    def plan(self, swing_radps: float, yaw_deg: float, putt: PuttPath) -> tuple[float, float] | None:
        """The next (swing, yaw) after the putt (swing_radps, yaw_deg) that went along `putt`, or
        None when the model has no path yet, no good candidate, or only the last command again."""
        if self.field is None or not self.launches.launches:
            return None
        c = self.config
        start, hole, _ = self.frame
        origin = (math.log(swing_radps), yaw_deg)
        nearest, velocity = path_pass(putt.times_s, putt.xy_m, hole)
        strength, side = hole_approach(nearest[None, :], velocity[None, :], start_xy=start, hole_xy=hole,
                                       decel_mps2=self.field.decel_mps2, aim_past_hole_m=self.aim_past_hole_m)
        observed = np.array([strength[0], side[0]])
        self.passes.append([origin[0], yaw_deg, float(strength[0]), float(side[0]), float(np.hypot(*velocity))])
        held = self._hold(origin)
        if held is not None:
            return held
        goal = np.zeros(2)
        if c.bias_correction:
            modelled = np.array([float(m[0]) for m in self.modelled_misses(np.array([origin[0]]),
                                                                             np.array([origin[1]]))])
            goal = modelled - observed
            if np.any(np.abs(goal) > BIAS_LIMITS_M):
                return None
        best, cost = self._refined_search(origin, Target(goal))
        if cost > c.accept_cost:  # no slow pass: the fast target, if it reaches beyond the slow window
            fast_high_m = FAST_SPEED_MPS**2 / (2.0 * self.field.decel_mps2) - self.aim_past_hole_m
            if fast_high_m > STRENGTH_WINDOW_M[1]:
                fast = Target(goal, (STRENGTH_WINDOW_M[0], fast_high_m), (TOLERANCES_M[0], FAST_SIDE_M))
                best, cost = self._refined_search(origin, fast)
        if cost > c.accept_cost or (abs(best[0] - origin[0]) < 1e-6 and abs(best[1] - origin[1]) < 1e-4):
            return None
        return math.exp(best[0]), best[1]

    def first_putt(self, situation: list, swing_radps: float, yaw_deg: float, *, start_xy, hole_xy, stimp_ft: float,
                   guess: HillGuess | ElevationMap) -> tuple[float, float] | None:
        """The first putt on a green with no path yet, planned with the putter's calibration and the
        launches of earlier greens on the guessed green (`_prior`). None on a green already
        putted on, or without any launch."""
        if situation == self.situation or not self.launches.launches:
            return None
        start, hole = np.asarray(start_xy, float), np.asarray(hole_xy, float)
        self._check_model_size(np.abs(hole - start) + 2 * self.config.margin_m)  # this green's model, refused early
        kept = self.frame, self.field, self.launches_here
        self.frame = (start.tolist(), hole.tolist(), float(stimp_ft))
        self.field = self._prior(start, hole, stimp_ft, guess)
        self.launches_here = 0
        try:
            best, cost = self._refined_search((math.log(swing_radps), yaw_deg), Target(np.zeros(2)))
        finally:
            self.frame, self.field, self.launches_here = kept
        return None if cost > self.config.accept_cost else (math.exp(best[0]), best[1])

    def _hold(self, origin):
        """held_command for the passes so far, with the model's side slope at the last command."""
        def model_slope() -> float:
            _, modelled = self.modelled_misses(np.full(2, origin[0]),
                                               origin[1] + np.array([-1.0, 1.0]) * HOLD_SPREAD_DEG)
            return (modelled[1] - modelled[0]) / (2 * HOLD_SPREAD_DEG)

        return held_command(self.passes, origin, model_slope=model_slope, yaw_limits=self.yaw_limits)

    def state(self) -> dict:
        """JSON-ready values plus the slope fit's normal equations as arrays (persistence format)."""
        field = self.field.state() if self.field is not None else {"normal": np.zeros((0, 0)), "rhs": np.zeros(0),
                                                                      "samples": 0}
        survey = self.guess if isinstance(self.guess, ElevationMap) else None
        return {"situation": self.situation, "frame": self.frame,
                "guess": dataclasses.astuple(self.guess) if isinstance(self.guess, HillGuess) else None,
                "survey": None if survey is None else [*survey.origin_m, survey.cell_m],
                "survey_heights_m": np.zeros((0, 0)) if survey is None else survey.heights_m,
                "launches": self.launches.state(), "launches_here": self.launches_here,
                "passes": self.passes, "samples": field["samples"], "normal": field["normal"], "rhs": field["rhs"]}

    def load_state(self, state: dict) -> None:
        """`state` from `state()`; one that does not fit raises ValueError."""
        persistence.check_json("planner", state, {
            "situation": Nullable([float]), "frame": Nullable(((float, float), (float, float), float)),
            "guess": Nullable((float, float)), "survey": Nullable((float, float, float)),
            "survey_heights_m": object, "launches": [(float,) * len(dataclasses.fields(Launch))],
            "launches_here": int, "passes": [[float]], "samples": int, "normal": object, "rhs": object},
            optional=("guess", "survey", "survey_heights_m", "launches_here"))  # saved before: none, none on its green
        self.situation, self.frame, self.field, self.guess = None, None, None, None
        self.launches = LaunchMap()
        self.launches.load_state(state["launches"])  # the putter's: its calibration, and what earlier greens showed
        self.launches_here = 0
        if state["frame"] is not None:
            start, hole, stimp = state["frame"]
            self._start(state["situation"], start, hole, stimp, self._saved_guess(state))
            self.launches_here = min(max(state.get("launches_here", 0), 0), len(self.launches.launches))
            n = len(self.field.rhs)
            if np.shape(state["normal"]) != (n, n) or np.shape(state["rhs"]) != (n,):
                raise ValueError(f"planner: the slope fit's normal equations must have shapes {(n, n)} and {(n,)}, "
                                 f"got {np.shape(state['normal'])} and {np.shape(state['rhs'])}")
            self.field.load_state({key: state[key] for key in ("normal", "rhs", "samples")})
            self.passes = [list(map(float, p)) for p in state["passes"]]

    @staticmethod
    def _saved_guess(state: dict) -> HillGuess | ElevationMap | None:
        """The guess in a `state()`: a survey, the states' hill, or none."""
        if state.get("survey") is not None:
            *origin, cell_m = state["survey"]
            return ElevationMap(np.asarray(state.get("survey_heights_m"), float), tuple(origin), cell_m)
        return None if state.get("guess") is None else HillGuess(*state["guess"])


def holds(passed) -> bool:
    """A pass [log swing, yaw, strength, side, speed] faster than the strength window (a slower
    one is the planner's) but slow enough to drop, centred, that went by within HOLD_SIDE_M."""
    _, _, strength, side, speed = passed
    return strength > STRENGTH_WINDOW_M[1] and speed <= HOLD_SPEED_MPS and abs(side) <= HOLD_SIDE_M


def held_command(passes, origin, *, model_slope, yaw_limits) -> tuple[float, float] | None:
    """After the last of `passes` ([log swing, yaw, strength, side, speed] per putt), made with
    `origin` (log swing, yaw), when it `holds`: the same swing, re-aimed within HOLD_STEP_DEG and
    `yaw_limits`. When the held passes at this swing lie on both sides of the hole, to where the line
    between the nearest on either side crosses it (regula falsi: re-aimed from one pass along a line
    through all of them, the putt can land where the pass stays off on the other side, and every re-aim
    after it the same). Otherwise from the held pass nearest the hole along the side's slope b. b is
    `model_slope()` (m per degree of yaw, the model's) unless the held passes spread over
    HOLD_SPREAD_DEG of yaw and agree with its sign: then it is the slope of the line through them.
    From their centroid, a line that does not quite fit near the hole re-aims each putt by less than
    the last, and the passes creep towards the hole a centimetre a putt. The swing is nudged up
    by HOLD_BUMP after HOLD_TRIES held putts at it, or when the last one, re-aimed, fell short.
    Returns (swing rad/s, yaw deg), or None when the last putt does not hold."""
    last = passes[-1]
    same = [p for p in passes if abs(p[0] - origin[0]) < 1e-6 and holds(p)]
    if holds(last) and len(same) < HOLD_TRIES:
        swing = origin[0]
    elif holds(last) or (last[2] < STRENGTH_WINDOW_M[0] and same):
        swing = origin[0] + HOLD_BUMP
    else:
        return None
    same = np.array(same)
    yaws, sides = same[:, 1], same[:, 3]
    slope = model_slope()
    if np.ptp(yaws) >= HOLD_SPREAD_DEG:
        measured = np.polyfit(yaws, sides, 1)[0]
        if measured * slope > 0:
            slope = measured
    if abs(slope) < 1e-6:
        return None
    left, right = sides > 0, sides < 0
    if left.any() and right.any():  # the held passes straddle the hole: between the nearest on either side
        a, b = (int(np.flatnonzero(side)[np.argmin(np.abs(sides[side]))]) for side in (left, right))
        yaw = yaws[a] + (yaws[b] - yaws[a]) * sides[a] / (sides[a] - sides[b])
    else:
        nearest = int(np.argmin(np.abs(sides)))
        yaw = yaws[nearest] - sides[nearest] / slope
    yaw = float(np.clip(np.clip(yaw, origin[1] - HOLD_STEP_DEG, origin[1] + HOLD_STEP_DEG), *yaw_limits))
    if swing == origin[0] and abs(yaw - origin[1]) < 1e-4:
        return None
    return math.exp(swing), yaw
