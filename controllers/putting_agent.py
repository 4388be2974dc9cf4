"""The integrated FQL + ANFIS putting agent (thesis §3.2, Fig. 3.2.8; THESIS.md §5).

Two decomposed parts, each an FQL over 45 rules whose global action (the *decision*) goes
into an ANFIS whose output is the motor command:

* strength: FQL over (s1 distance, s2 grass, s3 inclination) -> ANFIS -> swing velocity (rad/s);
* direction: FQL over (s4 direction, s5 hill location, s3 inclination) -> ANFIS -> yaw (deg).

Decision units (our reading; the thesis gives none): with "relative" singletons a rule's local
actions sit around its own word centre, so the strength decision is an intended roll distance
in metres (distance word centre x multiplier) and the direction decision a bearing in degrees
(direction word centre + offset). With "absolute" singletons the local actions are the
decision values themselves; without an ANFIS the decision *is* the command (thesis Table 4).

After each putt the FQL learns from its part's reward (Eq. 2.10), and the ANFIS learns online
(RLS + GD, Eq. 3.3-3.5) toward a desired command estimated from the observed miss:
v_d = v sqrt(d_goal / d_rolled) (roll distance ~ speed^2) and theta_d = theta - bearing miss.
The ANFIS works in normalised units: its input is the decision scaled from the preset's
input_range to [0, 1], its output the command scaled from the actuator range to [0, 1], so
that its GD rates do not depend on the units of either.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from controllers import persistence
from controllers.anfis import ANFIS
from controllers.fql import FuzzyQLearner
from controllers.fuzzy import RuleBase
from controllers.presets import PartConfig, Preset

DISTANCE_DM = ("distance", [3.0, 23.3, 44.6, 65.3, 86.0], ["VeryShort", "Short", "Normal", "Long", "VeryLong"])
GRASS = ("grass", [0.0, 0.5, 1.0], ["Fast", "Normal", "Slow"])
INCLINATION = ("inclination", [0.0, 0.5, 1.0], ["Flat", "LittleHigh", "High"])
DIRECTION_DEG = ("direction", [0.0, 45.0, 90.0, 135.0, 180.0], ["MostRight", "Right", "Middle", "Left", "MostLeft"])
HILL_LOCATION = ("hill_location", [-1.0, 0.0, 1.0], ["Left", "Middle", "Right"])

# Which observed states (indices into s1..s5) each part's rules read, in rule-base order.
PART_STATES = {"strength": (0, 1, 2), "direction": (3, 4, 2)}
PART_VARIABLES = {"strength": (DISTANCE_DM, GRASS, INCLINATION), "direction": (DIRECTION_DEG, HILL_LOCATION, INCLINATION)}
MIN_ROLL_FRACTION = 0.05
STATE_VERSION = 1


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
            self.anfis = ANFIS(1, a.words, [(0.0, 1.0)], learning_rate=a.learning_rate,
                               forgetting=a.forgetting, s0=a.s0, mode=a.mode)
            # The prior y = k x + m, rewritten for normalised input and output.
            self.anfis.init_linear(a.prior_slope * self._decision_span / self._command_span,
                                   (a.prior_slope * self._decision_low + a.prior_intercept - self._command_low)
                                   / self._command_span)
        self._state_index = list(PART_STATES[name])
        self._last: PartDecision | None = None

    def _local_actions(self, rule_base: RuleBase, config: PartConfig) -> np.ndarray:
        singletons = np.asarray(config.singletons, dtype=float)
        if config.singleton_mode == "absolute":
            return np.tile(singletons, (rule_base.n_rules, 1))
        centres = rule_base.partitions[0].centres[rule_base.rule_words[:, 0]]  # the rule's first-input word
        if self.name == "strength":
            return (centres / 10.0)[:, None] * singletons[None, :]  # decimetres -> metres, times multiplier
        return centres[:, None] + singletons[None, :]

    def part_states(self, states: np.ndarray) -> np.ndarray:
        return states[self._state_index]

    def _anfis_input(self, decision: float) -> list[float]:
        return [float(np.clip((decision - self._decision_low) / self._decision_span, 0.0, 1.0))]

    def act(self, states: np.ndarray, rng: np.random.Generator, *, explore: bool = True) -> PartDecision:
        decision, info = self.fql.act(self.part_states(states), rng, explore=explore)
        if self.anfis is None:
            raw = float(decision)
        else:
            raw = self._command_low + self._command_span * float(self.anfis.predict(self._anfis_input(decision)))
        command = float(np.clip(raw, *self.command_limits))
        self._last = PartDecision(float(decision), float(info["q"]), command, info["alpha_norm"])
        return self._last

    def learn(self, reward: float, states: np.ndarray, terminal: bool, desired_command: float) -> None:
        """FQL TD step on the part's reward (Eq. 2.10); ANFIS online step toward the desired command."""
        self.fql.update(reward, self.part_states(states), terminal)
        if self.anfis is not None:
            target = (float(np.clip(desired_command, *self.command_limits)) - self._command_low) / self._command_span
            self.anfis.partial_fit(self._anfis_input(self._last.decision), target)

    def state_dict(self) -> dict:
        state = {f"fql.{k}": v for k, v in self.fql.state_dict().items()}
        if self.anfis is not None:
            state.update({f"anfis.{k}": v for k, v in self.anfis.state_dict().items()})
        return state

    def load_state_dict(self, state: dict) -> None:
        self.fql.load_state_dict({k[4:]: v for k, v in state.items() if k.startswith("fql.")})
        if self.anfis is not None:
            self.anfis.load_state_dict({k[6:]: v for k, v in state.items() if k.startswith("anfis.")})


def desired_commands(*, swing_radps: float, direction_deg: float, stop_reason: str, putt_length_m: float,
                     rolled_along_m: float, miss_bearing_deg: float, strength: PartConfig,
                     direction: PartConfig) -> dict[str, float]:
    """The commands that would have holed this putt, estimated from its miss (THESIS.md §4).

    Strength: v sqrt(d_goal / d_rolled), since roll distance grows as launch speed squared; a ball
    that ran off the side of the green short of the hole says nothing about strength. Direction:
    theta - bearing miss. Each correction is scaled by the part's gain and clipped to its maximum.
    """
    if stop_reason == "holed":
        return {"strength": swing_radps, "direction": direction_deg}
    rolled = max(rolled_along_m, MIN_ROLL_FRACTION * putt_length_m)
    informative = stop_reason != "off_green" or rolled > putt_length_m
    log_ratio = 0.5 * np.log(putt_length_m / rolled) if informative else 0.0
    limit = np.log1p(strength.max_correction)
    ratio = float(np.exp(np.clip(strength.correction_gain * log_ratio, -limit, limit)))
    turn = float(np.clip(direction.correction_gain * miss_bearing_deg, -direction.max_correction,
                         direction.max_correction))
    return {"strength": swing_radps * ratio, "direction": direction_deg - turn}


class PuttingAgent:
    """The integrated agent. `command_limits` holds each part's actuator range (swing rad/s, yaw deg)."""

    KIND = "PuttingAgent"

    def __init__(self, preset: Preset, rng: np.random.Generator, *,
                 command_limits: dict[str, tuple[float, float]]):
        self.preset = preset
        self.rng = rng
        self.parts = {name: AgentPart(name, getattr(preset, name), preset.fql, command_limits[name])
                      for name in ("strength", "direction")}

    def act(self, states, *, explore: bool = True) -> dict[str, PartDecision]:
        """Each part's decision and motor command for observed states s1..s5."""
        states = np.asarray(states, dtype=float)
        return {name: part.act(states, self.rng, explore=explore) for name, part in self.parts.items()}

    def learn(self, states, *, rewards: dict[str, float], stop_reason: str, putt_length_m: float,
              rolled_along_m: float, miss_bearing_deg: float) -> dict[str, float]:
        """Update every part after a putt; returns the desired commands it learned toward."""
        states = np.asarray(states, dtype=float)
        last = {name: part._last for name, part in self.parts.items()}
        desired = desired_commands(swing_radps=last["strength"].command, direction_deg=last["direction"].command,
                                   stop_reason=stop_reason, putt_length_m=putt_length_m,
                                   rolled_along_m=rolled_along_m, miss_bearing_deg=miss_bearing_deg,
                                   strength=self.preset.strength, direction=self.preset.direction)
        for name, part in self.parts.items():
            part.learn(rewards[name], states, stop_reason == "holed", desired[name])
        return desired

    def end_episode(self) -> None:
        for part in self.parts.values():
            part.fql.end_episode()

    # -- persistence (controllers.persistence: plain arrays + JSON, never pickle) ---------------
    def state_dict(self) -> dict:
        state = {"version": STATE_VERSION, "preset": json.dumps(self.preset.to_dict()),
                 "rng_state": json.dumps(self.rng.bit_generator.state)}
        for name, part in self.parts.items():
            state.update({f"{name}.{k}": v for k, v in part.state_dict().items()})
        return state

    def load_state_dict(self, state: dict) -> None:
        if state.get("version") != STATE_VERSION:
            raise ValueError(f"agent state version {state.get('version')!r}; this code reads {STATE_VERSION}")
        for name, part in self.parts.items():
            prefix = f"{name}."
            try:
                part.load_state_dict({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})
            except (KeyError, ValueError) as error:
                raise ValueError(f"learned {name} part does not fit preset {self.preset.name!r}: {error}") from None
        self.rng.bit_generator.state = json.loads(state["rng_state"])

    def save(self, path) -> None:
        persistence.save_state(path, self.state_dict(), kind=self.KIND)

    def load(self, path) -> None:
        """Load learned q-values, ANFIS parameters and the random state saved by `save`."""
        self.load_state_dict(persistence.load_state(path, kind=self.KIND))
