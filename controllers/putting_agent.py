"""The integrated FQL + ANFIS putting agent (thesis §3.2, Fig. 3.2.8; THESIS.md §5).

Two decomposed parts, each an FQL over 45 rules whose global action (the *decision*) goes
into an ANFIS whose output is the motor command:

* strength: FQL over (s1 distance, s2 grass, s3 hill height) -> ANFIS -> swing velocity (rad/s);
* direction: FQL over (s4 direction, s5 hill location, s3 hill height) -> ANFIS -> yaw (deg).

(The thesis calls s3 the hill's "inclination" and measures it as its height; the code calls it
hill_height.)

Decision units (our reading; the thesis gives none): with "relative" singletons a rule's local
actions sit around its own word centre, so the strength decision is an intended roll distance
in metres (distance word centre x multiplier) and the direction decision a bearing in degrees
(direction word centre + offset). With "absolute" singletons the local actions are the
decision values themselves; without an ANFIS the decision *is* the command (thesis Table 4).

After each putt the agent learns from the task's feedback (controllers.feedback.PuttFeedback):
the FQL from its part's reward (Eq. 2.10), and the ANFIS online (RLS + GD, Eq. 3.3-3.5) toward
a desired command estimated from the observed miss (MissCorrector): v_d = v sqrt(d_goal / d_rolled)
(roll distance ~ speed^2) and theta_d = theta - bearing miss, the thesis's reading; or a secant
step on the last two putts, optionally kept inside the bracket of the newest short and long
commands ("bracketed").
The miss is read where the ball stopped or from its path (preset `miss_from`, see part_misses).
With a `[planner]` in the preset (beyond the thesis, controllers.roll_planner), the desired
(swing, yaw) of both parts is planned on a slope model fitted from the ball paths seen so far,
and the per-part correction is the fallback when the planner has nothing good; on a new green
it plans the first putt's commands too (RollPlanner.first_putt). With a `[perception]` too, the
green's guess is a depth camera's elevation map (`perceive`, controllers.elevation_map), not the
hill the five states give.
The ANFIS works in normalised units: its input is the decision scaled from the preset's
input_range to [0, 1] (plus any `context` states, each scaled from its range), its output the
command scaled from the actuator range to [0, 1], so that its GD rates do not depend on units.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from controllers import persistence
from controllers.persistence import Nullable
from controllers.anfis import ANFIS
from controllers.fql import FuzzyQLearner
from controllers.feedback import PuttFeedback
from controllers.fuzzy import RuleBase
from controllers.numpy_floats import numpy_clip
from controllers.conventions import (CORRIDOR_HALF_WIDTH_M, DECIMETRES_PER_M, FAST_STIMP_FT, HILL_HEIGHT_UNIT_M,
                                     SLOW_STIMP_FT, STATE_NAMES, wrap_deg)
from controllers.elevation_map import ElevationMap
from controllers.presets import PartConfig, Preset
from controllers.roll_planner import HillGuess, RollPlanner

DISTANCE_DM = ("distance", [3.0, 23.3, 44.6, 65.3, 86.0], ["VeryShort", "Short", "Normal", "Long", "VeryLong"])
GRASS = ("grass", [0.0, 0.5, 1.0], ["Fast", "Normal", "Slow"])
HILL_HEIGHT = ("hill_height", [0.0, 0.5, 1.0], ["Flat", "LittleHigh", "High"])
DIRECTION_DEG = ("direction", [0.0, 45.0, 90.0, 135.0, 180.0], ["MostRight", "Right", "Middle", "Left", "MostLeft"])
HILL_LOCATION = ("hill_location", [-1.0, 0.0, 1.0], ["Left", "Middle", "Right"])

# Which observed states (indices into s1..s5) each part's rules read, in rule-base order.
PART_STATES = {"strength": (0, 1, 2), "direction": (3, 4, 2)}
STATE_INDEX = {name: i for i, name in enumerate(STATE_NAMES)}  # an ANFIS context name -> index into s1..s5
PART_VARIABLES = {"strength": (DISTANCE_DM, GRASS, HILL_HEIGHT), "direction": (DIRECTION_DEG, HILL_LOCATION, HILL_HEIGHT)}
MIN_ROLL_FRACTION = 0.05
TURNED_BACK_M = 0.05  # a ball whose furthest reach is this far beyond where it ended had turned back
STATE_VERSION = 1
FULL_TURN_DEG = 360.0


@dataclasses.dataclass(frozen=True)
class PartDecision:
    """What one part decided for a putt, for logging and for the learning step."""

    decision: float
    global_q: float
    command: float
    truth_values: np.ndarray


class AgentPart:
    """One decomposed part: an FQL whose decision feeds an optional ANFIS (Fig. 3.2.8)."""

    def __init__(self, name: str, config: PartConfig, fql_config, command_limits: tuple[float, float]):
        self.name = name
        self.command_limits = (float(command_limits[0]), float(command_limits[1]))
        # The yaw is a heading: on an actuator that turns a full circle every heading has a command in range.
        self._heading = name == "direction" and self.command_limits[1] - self.command_limits[0] >= FULL_TURN_DEG
        rule_base = RuleBase(PART_VARIABLES[name])
        self.fql = FuzzyQLearner(rule_base, self._local_actions(rule_base, config),
                                 learning_rate=fql_config.learning_rate, discount=fql_config.discount,
                                 epsilon=fql_config.epsilon, epsilon_decay=fql_config.epsilon_decay,
                                 trace_decay=fql_config.trace_decay)
        self.anfis = None
        if config.anfis is not None:
            a = config.anfis
            self._decision_low, self._decision_span = a.input_range[0], a.input_range[1] - a.input_range[0]
            self._command_low = self.command_limits[0]
            self._command_span = self.command_limits[1] - self.command_limits[0]
            self._covariance_reset = a.covariance_reset
            self._context_index = [STATE_INDEX[c] for c in a.context]
            self._context_low = np.array([low for low, _ in a.context_ranges])
            self._context_span = np.array([high - low for low, high in a.context_ranges])
            n_inputs = 1 + len(a.context)
            self.anfis = ANFIS(n_inputs, [a.words] + [a.context_words] * len(a.context), [(0.0, 1.0)] * n_inputs,
                               learning_rate=a.learning_rate, forgetting=a.forgetting, s0=a.s0, mode=a.mode)
            self._last_input: np.ndarray | None = None  # the ANFIS input of the last act, learned on next
            self._last_raw = 0.0  # the ANFIS output of the last act, before the actuator's limits
            # The prior y = k x + m, rewritten for normalised input and output; flat in the context.
            slope = a.prior_slope * self._decision_span / self._command_span
            self.anfis.init_linear([slope] + [0.0] * len(a.context),
                                   (a.prior_slope * self._decision_low + a.prior_intercept - self._command_low)
                                   / self._command_span)
        self._state_index = list(PART_STATES[name])
        self.last_decision: PartDecision | None = None

    def _local_actions(self, rule_base: RuleBase, config: PartConfig) -> np.ndarray:
        singletons = np.asarray(config.singletons, dtype=float)
        if config.singleton_mode == "absolute":
            return np.tile(singletons, (rule_base.n_rules, 1))
        centres = rule_base.partitions[0].centres[rule_base.rule_words[:, 0]]  # the rule's first-input word
        if self.name == "strength":
            return (centres / DECIMETRES_PER_M)[:, None] * singletons[None, :]  # decimetres -> metres, times multiplier
        return centres[:, None] + singletons[None, :]

    def part_states(self, states: np.ndarray) -> np.ndarray:
        return states[self._state_index]

    def in_range(self, command: float) -> float:
        """The actuator command for `command`: a heading outside the yaw's limits becomes the same heading
        inside them (-200 deg -> 160 deg on a -180..180 deg yaw); anything else is clipped to the limits."""
        low, high = self.command_limits
        if self._heading and not low <= command <= high:
            return float(low + (command - low) % FULL_TURN_DEG)
        return numpy_clip(float(command), low, high)

    def _anfis_input(self, decision: float, states: np.ndarray) -> np.ndarray:
        """The decision and the context states, each scaled from its range to [0, 1]."""
        scaled = numpy_clip(float((decision - self._decision_low) / self._decision_span), 0.0, 1.0)
        if not self._context_index:
            return np.array([scaled])
        context = (states[self._context_index] - self._context_low) / self._context_span
        return np.concatenate([[scaled], np.clip(context, 0.0, 1.0)])

    def _anfis_target(self, desired_command: float) -> float:
        """What the ANFIS learns toward, in command units. A heading's map runs on past the yaw's
        limits: its target is the desired heading's turn nearest its last output (-190 deg after an
        output of -175 deg, though the servo plays 170 deg), so that it never has to jump across its
        whole range at the seam. Anything else: the desired command clipped to the limits."""
        if not self._heading:
            return self.in_range(desired_command)
        if abs(desired_command - self._last_raw) <= FULL_TURN_DEG / 2:  # already the nearest turn (the usual case)
            return desired_command
        return self._last_raw + wrap_deg(desired_command - self._last_raw)

    def act(self, states: np.ndarray, rng: np.random.Generator, *, explore: bool = True) -> PartDecision:
        decision, info = self.fql.act(self.part_states(states), rng, explore=explore)
        if self.anfis is None:
            raw = float(decision)
        else:
            self._last_input = self._anfis_input(decision, states)
            raw = self._command_low + self._command_span * float(self.anfis.predict(self._last_input))
        self._last_raw = raw
        command = self.in_range(raw)
        self.last_decision = PartDecision(float(decision), float(info["q"]), command, info["alpha_norm"])
        return self.last_decision

    def learn(self, reward: float, states: np.ndarray, terminal: bool, desired_command: float) -> None:
        """FQL TD step on the part's reward (Eq. 2.10); ANFIS online step toward the desired command."""
        self.fql.update(reward, self.part_states(states), terminal)
        if self.anfis is not None:
            target = (self._anfis_target(desired_command) - self._command_low) / self._command_span
            if self._covariance_reset:
                self.anfis.reset_covariance()
            self.anfis.partial_fit(self._last_input, target)

    def state_dict(self) -> dict:
        state = {f"fql.{k}": v for k, v in self.fql.state_dict().items()}
        if self.anfis is not None:
            state.update({f"anfis.{k}": v for k, v in self.anfis.state_dict().items()})
        return state

    def load_state_dict(self, state: dict) -> None:
        self.fql.load_state_dict({k[4:]: v for k, v in state.items() if k.startswith("fql.")})
        if self.anfis is not None:
            self.anfis.load_state_dict({k[6:]: v for k, v in state.items() if k.startswith("anfis.")})


class MissCorrector:
    """Estimates one part's desired command from the miss of the putt it just played.

    The part's command u (strength: log swing speed; direction: yaw in degrees) should drive its
    miss e (strength: log(d_rolled / d_goal); direction: the bearing miss) to 0; e rises with u.
    "proportional" assumes the nominal response de/du (2 for strength, as roll distance grows with
    speed squared; 1 for direction): u_d = u - gain e / slope, the thesis's reading. "secant"
    measures the slope from the last two putts of the same situation, falling back to the nominal
    one when that measurement is not informative. "bracketed" is the secant kept inside the
    bracket of the newest short (e < 0) and long (e > 0) commands: a secant step that leaves the
    bracket is replaced by its middle (a safeguarded secant). Where a hill splits the balls left
    and right the miss jumps across 0, and the plain secant then cycles around the jump. A
    bracket's side holds only while the other part's command (`other`) stays within the preset's
    bracket_tolerance of the one it was measured with.
    """

    SLOPE_RANGE = (0.2, 20.0)  # a measured slope outside these multiples of the nominal one is not trusted
    BRACKET_TOLERANCE = 1e-3  # a bracket narrower than this share of max_step is let go (no root left in it)

    def __init__(self, config: PartConfig, *, nominal_slope: float, max_step: float):
        self.config = config
        self.nominal_slope = nominal_slope
        self.max_step = max_step
        self.previous: list | None = None  # [situation, u, e] of the last informative putt
        self.bracket: list | None = None  # [situation, short, long]: [u, e, other] each, or None

    def _slope(self, situation: list, u: float, e: float) -> float:
        if self.config.correction == "proportional" or self.previous is None or self.previous[0] != situation:
            return self.nominal_slope
        _, u_prev, e_prev = self.previous
        if abs(u - u_prev) < 1e-9:
            return self.nominal_slope
        measured = (e - e_prev) / (u - u_prev)
        low, high = (k * self.nominal_slope for k in self.SLOPE_RANGE)
        return measured if low <= measured <= high else self.nominal_slope

    def _update_bracket(self, situation: list, u: float, e: float, other: float) -> tuple[list | None, list | None]:
        """Put (u, e) on its side of the bracket. A side measured with another `other` command, or
        one that the newest point contradicts (the ground moved), is dropped; a bracket closed down
        to BRACKET_TOLERANCE holds a jump, not a root, and is let go."""
        other = float(other)
        sides = [None, None] if self.bracket is None or self.bracket[0] != situation else self.bracket[1:]
        short, long = (None if side is None or abs(side[2] - other) > self.config.bracket_tolerance else side
                       for side in sides)
        if e < 0:
            short = [u, e, other]
            long = None if long is not None and long[0] <= u else long
        else:
            long = [u, e, other]
            short = None if short is not None and short[0] >= u else short
        if short is not None and long is not None and long[0] - short[0] < self.BRACKET_TOLERANCE * self.max_step:
            short = long = None
        self.bracket = [situation, short, long]
        return short, long

    def desired(self, situation: list, u: float, e: float | None, other: float = 0.0) -> float:
        """Desired u; e None means this putt says nothing about this part, so u is kept. `other`:
        the other part's command of the same putt (for "bracketed")."""
        if e is None:
            return u
        step = self.config.correction_gain * e / self._slope(situation, u, e)
        self.previous = [situation, u, e]
        proposal = u - numpy_clip(float(step), -self.max_step, self.max_step)
        if self.config.correction != "bracketed" or e == 0.0:
            return proposal
        short, long = self._update_bracket(situation, u, e, other)
        if short is None or long is None:
            return proposal
        return proposal if short[0] < proposal < long[0] else 0.5 * (short[0] + long[0])

    def state(self) -> dict:
        return {"previous": self.previous, "bracket": self.bracket}

    def load_state(self, state) -> None:
        """`state` from `state()`; one that does not fit raises ValueError."""
        side = Nullable((float, float, float))  # [u, e, other]
        persistence.check_json("correctors", state, {"previous": Nullable(([float], float, float)),
                                                     "bracket": Nullable(([float], side, side))})
        self.previous, self.bracket = state["previous"], state["bracket"]


def part_misses(*, stop_reason: str, putt_length_m: float, rolled_along_m: float, miss_bearing_deg: float,
                aim_past_hole_m: float, rested_along_m: float | None = None) -> dict[str, float | None]:
    """Each part's miss e (see MissCorrector); None where the putt is not informative for a part.

    `rolled_along_m` is the ball's reach along the start->hole line (where it stopped, or the
    furthest point of its path); `rested_along_m` where it stopped (the reach when not given).
    A holed putt has no miss. A ball that ran off the side of the green short of the hole says
    nothing about strength, unless it had turned back first: its reach, more than TURNED_BACK_M
    beyond where it ended, was then measured on the green. The strength goal is the putt length
    plus aim_past_hole_m.
    """
    if stop_reason == "holed":
        return {"strength": 0.0, "direction": 0.0}
    rolled = max(rolled_along_m, MIN_ROLL_FRACTION * putt_length_m)
    turned_back = rested_along_m is not None and rolled_along_m - rested_along_m > TURNED_BACK_M \
        and rolled_along_m > MIN_ROLL_FRACTION * putt_length_m
    informative = stop_reason != "off_green" or rolled > putt_length_m or turned_back
    strength = float(np.log(rolled / (putt_length_m + aim_past_hole_m))) if informative else None
    return {"strength": strength, "direction": float(miss_bearing_deg)}


def hill_guess(states) -> HillGuess:
    """The hill as the observed states s1..s5 give it: s3's rise and s5's offset to the right, in metres."""
    return HillGuess(rise_m=float(states[2]) * HILL_HEIGHT_UNIT_M, right_m=float(states[4]) * CORRIDOR_HALF_WIDTH_M)


class PuttingAgent:
    """The integrated agent. `command_limits` holds each part's actuator range (swing rad/s, yaw deg)."""

    KIND = "PuttingAgent"

    def __init__(self, preset: Preset, rng: np.random.Generator, *,
                 command_limits: dict[str, tuple[float, float]]):
        self.preset = preset
        self.rng = rng
        self.parts = {name: AgentPart(name, getattr(preset, name), preset.fql, command_limits[name])
                      for name in ("strength", "direction")}
        self.correctors = {
            "strength": MissCorrector(preset.strength, nominal_slope=2.0,
                                      max_step=float(np.log1p(preset.strength.max_correction))),
            "direction": MissCorrector(preset.direction, nominal_slope=1.0, max_step=preset.direction.max_correction),
        }
        self.planner = None if preset.planner is None else RollPlanner(
            preset.planner, swing_limits=command_limits["strength"], yaw_limits=command_limits["direction"],
            aim_past_hole_m=preset.strength.aim_past_hole_m, source=preset.source or preset.name,
            survey_fit_spacing_m=0.0 if preset.perception is None else preset.perception.fit_spacing_m)
        self.survey: ElevationMap | None = None  # the green's, with a [perception]: given by `perceive`

    def perceive(self, survey: ElevationMap) -> None:
        """The elevation map of the green about to be putted on (a preset with a [perception]): the
        planner plans on it instead of the hill the states give."""
        self.survey = survey

    def _guess(self, states) -> HillGuess | ElevationMap:
        """What the planner takes the green to be: the survey with a [perception], else the states' hill."""
        if self.preset.perception is None:
            return hill_guess(states)
        if self.survey is None:
            raise RuntimeError(f"preset {self.preset.name!r} has a [perception]: perceive(survey) comes before "
                               f"the first putt on a green")
        return self.survey

    def act(self, states, *, explore: bool = True) -> dict[str, PartDecision]:
        """Each part's decision and motor command for observed states s1..s5. With a planner, the
        first putt on a green not yet putted on takes the planner's `first_putt` commands instead
        (planned on a hill guessed from s1..s5, or on the survey), when it has one."""
        states = np.asarray(states, dtype=float)
        decisions = {name: part.act(states, self.rng, explore=explore) for name, part in self.parts.items()}
        if self.planner is not None:
            distance_dm, grass, _, direction_deg, _ = states
            bearing, distance_m = np.radians(direction_deg), distance_dm / DECIMETRES_PER_M
            first = self.planner.first_putt(
                states.tolist(), decisions["strength"].command, decisions["direction"].command, start_xy=(0.0, 0.0),
                hole_xy=(distance_m * np.cos(bearing), distance_m * np.sin(bearing)),
                stimp_ft=FAST_STIMP_FT + grass * (SLOW_STIMP_FT - FAST_STIMP_FT),
                guess=self._guess(states))
            for name, command in zip(("strength", "direction"), first or ()):
                part = self.parts[name]
                part.last_decision = dataclasses.replace(part.last_decision, command=float(command))
                decisions[name] = part.last_decision
        return decisions

    def learn(self, feedback: PuttFeedback) -> dict[str, float]:
        """Update every part after a putt from its feedback; returns the desired commands it learned toward.

        Each part reads its miss where its preset's `miss_from` says (where the ball stopped, or
        its path). With a planner and the putt's path, the planner's (swing, yaw) replaces the
        per-part desired commands when it has one."""
        states = np.asarray(feedback.states, dtype=float)
        situation = states.tolist()
        misses = part_misses(stop_reason=feedback.stop_reason, putt_length_m=feedback.putt_length_m,
                             rolled_along_m=feedback.along_m(self.preset.strength.miss_from),
                             miss_bearing_deg=feedback.bearing_miss_deg(self.preset.direction.miss_from),
                             aim_past_hole_m=self.preset.strength.aim_past_hole_m,
                             rested_along_m=feedback.rest_along_m)
        swing, yaw = (self.parts[name].last_decision.command for name in ("strength", "direction"))
        desired = {
            "strength": float(np.exp(self.correctors["strength"].desired(situation, np.log(swing),
                                                                         misses["strength"], other=yaw))),
            "direction": self.correctors["direction"].desired(situation, yaw, misses["direction"],
                                                              other=float(np.log(swing))),
        }
        if self.planner is not None and feedback.path is not None and not feedback.holed:
            self.planner.observe(situation, swing, yaw, feedback.path, guess=self._guess(states))
            planned = self.planner.plan(swing, yaw, feedback.path)
            if planned is not None:
                desired = {"strength": planned[0], "direction": planned[1]}
        desired = {name: self.parts[name].in_range(command) for name, command in desired.items()}
        for name, part in self.parts.items():
            part.learn(feedback.rewards[name], states, feedback.holed, desired[name])
        return desired

    def end_episode(self) -> None:
        for part in self.parts.values():
            part.fql.end_episode()

    # -- persistence (controllers.persistence: plain arrays + JSON, never pickle) ---------------
    def state_dict(self) -> dict:
        state = {"version": STATE_VERSION, "preset": json.dumps(self.preset.to_dict()),
                 "rng_state": json.dumps(self.rng.bit_generator.state),
                 "correctors": json.dumps({name: c.state() for name, c in self.correctors.items()})}
        if self.planner is not None:
            planner = self.planner.state()
            state["planner"] = json.dumps({k: v for k, v in planner.items() if not isinstance(v, np.ndarray)})
            state.update({f"planner.{k}": v for k, v in planner.items() if isinstance(v, np.ndarray)})
        for name, part in self.parts.items():
            state.update({f"{name}.{k}": v for k, v in part.state_dict().items()})
        return state

    def load_state_dict(self, state: dict) -> None:
        if state.get("version") != STATE_VERSION:
            raise ValueError(f"agent state version {state.get('version')!r}; this code reads {STATE_VERSION}")
        parts = tuple(f"{name}." for name in self.parts)
        for key, value in self.state_dict().items():  # the parts' JSON values: of the types this agent's have
            if key.startswith(parts) and not isinstance(value, np.ndarray) and key in state:
                persistence.check_json(key, state[key], persistence.schema_of(value))
        for name, part in self.parts.items():
            prefix = f"{name}."
            try:
                part.load_state_dict({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})
            except (KeyError, ValueError) as error:
                raise ValueError(f"learned {name} part does not fit preset {self.preset.name!r}: {error}") from None
        rng_state = json.loads(state["rng_state"])
        persistence.check_json("rng_state", rng_state, dict)
        self.rng.bit_generator.state = rng_state
        correctors = json.loads(state["correctors"])
        persistence.check_json("correctors", correctors, {name: object for name in self.correctors})
        for name, corrector_state in correctors.items():
            self.correctors[name].load_state(corrector_state)
        if self.planner is not None:
            planner = json.loads(state["planner"])
            planner.update({k[len("planner."):]: v for k, v in state.items() if k.startswith("planner.")})
            self.planner.load_state(planner)

    def save(self, path) -> None:
        persistence.save_state(path, self.state_dict(), kind=self.KIND)

    def load(self, path, *, any_preset: bool = False) -> None:
        """Load what `save` wrote: q-values, ANFIS parameters, the correctors' and the planner's memory,
        and the random state. A file that is not one, or does not fit this preset's shapes, raises
        persistence.LearnedFileError naming it; one learned with another preset (any field but its
        path) raises persistence.PresetMismatchError unless `any_preset`."""
        state = persistence.load_state(path, kind=self.KIND)
        if not any_preset:
            persistence.check_preset(path, state.get("preset"), self.preset.to_dict())
        persistence.restore_from(path, self.load_state_dict, state)
