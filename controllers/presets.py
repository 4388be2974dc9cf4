"""Agent presets: TOML files that name every hyper-parameter of the putting agent.

A preset is a bundled name (`controllers/presets/NAME.toml`) or a path. Unknown keys,
missing keys and wrong types are errors that name the file and the field.

    name = "thesis_2x2_3words"
    description = "..."
    [fql]        learning_rate, discount, epsilon, epsilon_decay, trace_decay
    [reward]     dead_zone, saturation, bearing_scale_deg         (RewardShape, which putter.task.rewards reads)
    [strength]   singletons, singleton_mode, correction_gain, max_correction, correction, aim_past_hole_m, miss_from,
                 bracket_tolerance
    [direction]  the same
    [*.anfis]    (absent: the decision is the command) words, learning_rate, forgetting, s0, mode, input_range,
                 prior_slope, prior_intercept, covariance_reset, context, context_ranges, context_words
    [planner]    (absent: none) spacing_m, ridge, smoothing, decel_prior_weight, margin_m, step_s, max_time_s, swing_span,
                 yaw_span_deg, coarse_points, fine_points, accept_cost, bias_correction, putter_launches
    [perception] (absent: the five states alone; needs a [planner]) cell_m, noise_m, fit_spacing_m
"""

from __future__ import annotations

import dataclasses
import math
from importlib.resources import files
from pathlib import Path

from controllers.anfis import MODES as ANFIS_MODES
from controllers.conventions import STATE_NAMES
from controllers.toml_file import TomlFileError, read_toml

PRESETS_DIR = Path(str(files("controllers") / "presets"))  # package data, beside this module once installed
MAX_WORDS = 25  # bells per ANFIS input at most (the rules, and RLS's covariance, grow as its power)
# Rules of one ANFIS at most (words x context_words ** len(context)): with 6 inputs, RLS's covariance
# over all parameters ("lse") is then at most 2242^2 floats, 40 MB (the bundled presets have 3 to 12).
MAX_ANFIS_RULES = 256
MAX_PLANNER_CANDIDATES = 10_000  # putts modelled per candidate grid (the tuned preset: 357 and 81)
MAX_PLANNER_STEPS = 10_000  # time steps of one modelled roll, max_time_s / step_s (tuned: 600)
MAX_PUTTER_LAUNCHES = 64  # rows of a planner's putter calibration (tuned: 4)
# The finest survey cell: on the largest green (40 x 10 m, putter.world.greens.MAX_SIDE_M) its map is
# 4001 x 1001 heights, 32 MB, and its gradient grid twice that.
MIN_SURVEY_CELL_M = 0.01
PARTS = ("strength", "direction")
SINGLETON_MODES = ("absolute", "relative")
CORRECTIONS = ("proportional", "secant", "bracketed")
MISS_SOURCES = ("rest", "path")


class PresetError(ValueError):
    """A bad preset; message: "<path>: <field>: <problem>"."""


def _within(low: float | None = None, high: float | None = None, *, low_open: bool = False, default=dataclasses.MISSING):
    """A dataclass field whose numbers must lie in [low, high] (low excluded if `low_open`; None: no bound)."""
    return dataclasses.field(default=default, metadata={"range": (low, high, low_open)})


def _range_problem(value, bounds) -> str | None:
    low, high, low_open = bounds
    inside = (low is None or (value > low if low_open else value >= low)) and (high is None or value <= high)
    if inside:
        return None
    left = "(" if low_open else "["
    return (f"must lie in {left}{'-inf' if low is None else f'{low:g}'}, {'inf' if high is None else f'{high:g}'}]"
            f", got {value!r}")


@dataclasses.dataclass(frozen=True)
class FQLConfig:
    learning_rate: float = _within(0.0, 1.0, low_open=True)
    discount: float = _within(0.0, 1.0)
    epsilon: float = _within(0.0, 1.0)
    epsilon_decay: float = _within(0.0, 1.0, low_open=True)
    trace_decay: float = _within(0.0, 1.0)


@dataclasses.dataclass(frozen=True)
class RewardShape:
    """The corners of the reward's miss trapezoid (thesis Fig. 4.4), in units of the normalised
    miss e in [-1, 1], and the bearing miss that reads as e = 1. The task computes the reward with
    them (putter.task.rewards); a preset names them in its [reward] table, all three required there. The
    defaults are the thesis's."""

    dead_zone: float = _within(0.0, 1.0, default=0.02)
    saturation: float = _within(0.0, 1.0, low_open=True, default=0.5)
    bearing_scale_deg: float = _within(0.0, low_open=True, default=30.0)

    def __post_init__(self):
        for field in dataclasses.fields(self):
            problem = _range_problem(getattr(self, field.name), field.metadata["range"])
            if problem:
                raise ValueError(f"{field.name}: {problem}")
        if not self.dead_zone < self.saturation:
            raise ValueError(f"dead_zone: must be below saturation ({self.saturation:g}), got {self.dead_zone:g}")


@dataclasses.dataclass(frozen=True)
class ANFISConfig:
    words: int = _within(1, MAX_WORDS)
    learning_rate: float = _within(0.0, low_open=True)
    forgetting: float = _within(0.0, 1.0, low_open=True)
    s0: float = _within(0.0, low_open=True)
    mode: str
    input_range: tuple[float, float]
    prior_slope: float
    prior_intercept: float
    # Reset RLS's covariance to s0 I before every update: each step then moves the output at the
    # current decision onto its target (no averaging over past targets, and no wind-up).
    covariance_reset: bool = False
    # Observed states fed to the ANFIS beside the decision (names from STATE_NAMES), each scaled
    # from its range to [0, 1] and split by `context_words` bells, so that one command map can hold
    # different greens (the thesis's ANFIS reads the decision alone).
    context: tuple[str, ...] = ()
    context_ranges: tuple[tuple[float, float], ...] = ()
    context_words: int = _within(1, MAX_WORDS, default=2)


@dataclasses.dataclass(frozen=True)
class PartConfig:
    """One decomposed part. `singleton_mode` "relative": each rule's singletons are offsets around
    its own word centre (strength: multipliers of the distance word in metres; direction: degrees
    added to the direction word). "absolute": the singletons are the decision values themselves.
    `correction_gain` and `max_correction` shape the desired command estimated from a miss
    (controllers.putting_agent.MissCorrector): strength as a factor of at most
    1 + max_correction either way, direction as at most max_correction degrees. Strength only:
    `aim_past_hole_m` makes the desired roll end that far past the hole ("never up, never in").
    `bracket_tolerance` (correction "bracketed"): see the field.
    `miss_from` "rest": the miss is read where the ball stopped (THESIS.md §4); "path": from its
    whole path, the furthest reach along the line (strength) and the bearing where it passed
    nearest the hole (direction), so that a ball rolling back down a hill is not read as a
    putt that went sideways or barely left the start."""

    singletons: tuple[float, ...]
    singleton_mode: str
    correction_gain: float = _within(0.0, low_open=True)
    max_correction: float = _within(0.0, low_open=True)
    anfis: ANFISConfig | None = None
    correction: str = "proportional"
    aim_past_hole_m: float = _within(0.0, default=0.0)
    miss_from: str = "rest"
    # correction = "bracketed" only: a bracket's side is kept while the other part's command stays
    # within this of the one it was measured with (strength part: degrees of yaw; direction part:
    # the swing speed's relative change), as the other command moves where this part's root is.
    bracket_tolerance: float = _within(0.0, default=0.0)


@dataclasses.dataclass(frozen=True)
class PlannerConfig:
    """The model-based planner of the next putt (controllers.roll_planner): the slope model's bump
    spacing, ridge, smoothing and weight of the stimp's rolling-resistance prior, how far beyond the start
    and hole it reaches, the modelled roll's step and time limit, and the candidate grids (the
    coarse one spans ±swing_span of log swing and ±yaw_span_deg; the fine one a coarse step), and the
    putter's calibration: launches measured on a flat green, each [swing_radps, skid_m,
    skid_bearing_offset_deg, speed_mps, velocity_offset_deg] (roll_model.Launch without its yaw;
    scripts/calibrate_putter.py measures them), which the launch map starts from."""

    spacing_m: float = _within(0.0, low_open=True)
    ridge: float = _within(0.0)
    smoothing: float = _within(0.0)
    decel_prior_weight: float = _within(0.0)
    margin_m: float = _within(0.0)
    step_s: float = _within(0.0, 1.0, low_open=True)
    max_time_s: float = _within(0.0, low_open=True)
    swing_span: float = _within(0.0, low_open=True)
    yaw_span_deg: float = _within(0.0, 180.0, low_open=True)
    coarse_points: tuple[int, int]
    fine_points: tuple[int, int]
    accept_cost: float = _within(0.0)
    bias_correction: bool
    putter_launches: tuple[tuple[float, float, float, float, float], ...] = ()


@dataclasses.dataclass(frozen=True)
class PerceptionConfig:
    """Beyond the five states: the green surveyed by a depth camera before the first putt on it
    (putter.task.perception), a map of heights every `cell_m` with Gaussian noise of `noise_m` per
    cell, through which the planner fits a smooth surface of Gaussian bumps `fit_spacing_m` apart and
    plans on it (controllers.elevation_map.MappedGreen)."""

    cell_m: float = _within(MIN_SURVEY_CELL_M, 1.0)
    noise_m: float = _within(0.0, 0.05)
    fit_spacing_m: float = _within(0.0, 2.0)

    def __post_init__(self):
        for field in dataclasses.fields(self):  # checked here too, for what builds one outside a preset (putter.gym)
            problem = _range_problem(getattr(self, field.name), field.metadata["range"])
            if problem:
                raise ValueError(f"{field.name}: {problem}")
        if 0.0 < self.fit_spacing_m < self.cell_m:  # more bumps than cells: an ill-posed fit, and its matrices grow
            raise ValueError(f"fit_spacing_m: must be 0 (no fit) or at least cell_m ({self.cell_m:g}), "
                             f"got {self.fit_spacing_m:g}")


@dataclasses.dataclass(frozen=True)
class Preset:
    name: str
    description: str
    fql: FQLConfig
    reward: RewardShape
    strength: PartConfig
    direction: PartConfig
    planner: PlannerConfig | None = None
    perception: PerceptionConfig | None = None
    source: str = ""

    def to_dict(self) -> dict:
        """The resolved preset, JSON/TOML-ready."""
        return dataclasses.asdict(self)


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _take(table: dict, cls, where: str, prefix: str, converters: dict | None = None, *, all_required: bool = False):
    """Build dataclass `cls` from `table`, checking for unknown, missing and mistyped fields (with
    `all_required`, a field with a default is required too); a ValueError of `cls` itself (a check
    across its fields) becomes a PresetError naming the file."""
    converters = converters or {}
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise PresetError(f"{where}: {prefix}{unknown[0]}: unknown key (expected one of {', '.join(fields)})")
    values = {}
    for name, field in fields.items():
        if name not in table:
            if field.default is not dataclasses.MISSING and not all_required:
                continue
            raise PresetError(f"{where}: {prefix}{name}: missing")
        value = table[name]
        if name in converters:
            values[name] = converters[name](value, f"{prefix}{name}")
        elif field.type == "float" and _number(value):
            if not math.isfinite(value):
                raise PresetError(f"{where}: {prefix}{name}: must be finite, got {value!r}")
            values[name] = float(value)
        elif field.type == "int" and isinstance(value, int) and not isinstance(value, bool):
            values[name] = value
        elif field.type == "bool" and isinstance(value, bool):
            values[name] = value
        elif field.type == "str" and isinstance(value, str):
            values[name] = value
        else:
            raise PresetError(f"{where}: {prefix}{name}: expected {field.type}, got {type(value).__name__} {value!r}")
        problem = "range" in field.metadata and _range_problem(values[name], field.metadata["range"])
        if problem:
            raise PresetError(f"{where}: {prefix}{name}: {problem}")
    try:
        return cls(**values)
    except ValueError as error:
        raise PresetError(f"{where}: {prefix}{error}") from None


def read_table(path: Path) -> dict:
    """The TOML file's table; PresetError names the file."""
    try:
        return read_toml(path)
    except TomlFileError as error:
        raise PresetError(f"{path}: {error}") from None


def load_table(path: Path, cls):
    """A TOML file as dataclass `cls`, with the presets' checks (unknown, missing, mistyped and out-of-range
    fields): PresetError names the file and the field."""
    return _take(read_table(path), cls, str(path), "")


def load_preset(name_or_path: str | Path) -> Preset:
    """Load and validate a preset by bundled name or path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = PRESETS_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        bundled = ", ".join(sorted(p.stem for p in PRESETS_DIR.glob("*.toml")))
        raise PresetError(f"{name_or_path}: preset: neither a bundled preset ({bundled}) nor an existing .toml file")
    where = str(path)
    table = read_table(path)

    def numbers(value, field, *, count=None):
        if not isinstance(value, list) or not value or not all(_number(v) and math.isfinite(v) for v in value):
            raise PresetError(f"{where}: {field}: expected a non-empty list of finite numbers, got {value!r}")
        if count is not None and len(value) != count:
            raise PresetError(f"{where}: {field}: expected {count} numbers, got {len(value)}")
        return tuple(float(v) for v in value)

    def choice(options):
        def check(value, field):
            if value not in options:
                raise PresetError(f"{where}: {field}: expected one of {', '.join(options)}, got {value!r}")
            return value
        return check

    def table_of(cls, converters=None, *, all_required=False):
        def build(value, field):
            if not isinstance(value, dict):
                raise PresetError(f"{where}: {field}: expected a table")
            return _take(value, cls, where, f"{field}.", converters, all_required=all_required)
        return build

    def names(value, field):
        if not isinstance(value, list) or not all(v in STATE_NAMES for v in value) or len(set(value)) < len(value):
            raise PresetError(f"{where}: {field}: expected distinct state names from {', '.join(STATE_NAMES)}, "
                              f"got {value!r}")
        return tuple(value)

    def ranges(value, field):
        if not isinstance(value, list):
            raise PresetError(f"{where}: {field}: expected a list of [low, high] pairs, got {value!r}")
        pairs = tuple(numbers(v, f"{field}[{i}]", count=2) for i, v in enumerate(value))
        if any(low >= high for low, high in pairs):
            raise PresetError(f"{where}: {field}: every range needs low < high, got {value!r}")
        return pairs

    anfis = table_of(ANFISConfig, {"input_range": lambda v, f: numbers(v, f, count=2), "mode": choice(ANFIS_MODES),
                                   "context": names, "context_ranges": ranges})
    part = table_of(PartConfig, {"singletons": numbers, "singleton_mode": choice(SINGLETON_MODES),
                                 "correction": choice(CORRECTIONS), "miss_from": choice(MISS_SOURCES),
                                 "anfis": anfis})
    def counts(value, field):
        if not isinstance(value, list) or len(value) != 2 or not all(
                isinstance(v, int) and not isinstance(v, bool) and v >= 2 for v in value):
            raise PresetError(f"{where}: {field}: expected two integers >= 2, got {value!r}")
        return tuple(value)

    def launches(value, field):
        if not isinstance(value, list) or len(value) > MAX_PUTTER_LAUNCHES:
            raise PresetError(f"{where}: {field}: expected a list of at most {MAX_PUTTER_LAUNCHES} launches, "
                              f"got {value!r}"[:300])
        rows = tuple(numbers(row, f"{field}[{i}]", count=5) for i, row in enumerate(value))
        for i, (swing, skid, _, speed, _) in enumerate(rows):
            if not (swing > 0 and skid >= 0 and speed > 0):
                raise PresetError(f"{where}: {field}[{i}]: needs swing_radps > 0, skid_m >= 0 and speed_mps > 0, "
                                  f"got {list(rows[i])}")
        return rows

    planner = table_of(PlannerConfig, {"coarse_points": counts, "fine_points": counts, "putter_launches": launches})
    preset = _take(table, Preset, where, "",
                   {"fql": table_of(FQLConfig), "reward": table_of(RewardShape, all_required=True), "strength": part,
                    "direction": part, "planner": planner, "perception": table_of(PerceptionConfig)})
    if any(not value > 0 for value in preset.strength.singletons):  # multipliers, or swing speeds
        raise PresetError(f"{where}: strength.singletons: must all be > 0, got {list(preset.strength.singletons)}")
    for name in PARTS:
        a = getattr(preset, name).anfis
        if a is not None and not a.input_range[0] < a.input_range[1]:
            raise PresetError(f"{where}: {name}.anfis.input_range: needs low < high, got {list(a.input_range)}")
        if a is not None and len(a.context) != len(a.context_ranges):
            raise PresetError(f"{where}: {name}.anfis.context_ranges: expected one range per context state "
                              f"({len(a.context)}), got {len(a.context_ranges)}")
        if a is not None and anfis_rules(a) > MAX_ANFIS_RULES:
            raise PresetError(f"{where}: {name}.anfis.context_words: {a.words} words x {a.context_words} ** "
                              f"{len(a.context)} context words = {anfis_rules(a)} rules, more than {MAX_ANFIS_RULES} "
                              f"(RLS's covariance alone would take {_covariance_bytes(a) / 2**30:.3g} GiB)")
    if preset.planner is not None:
        _check_planner_work(preset.planner, where)
    elif preset.perception is not None:
        raise PresetError(f"{where}: perception: needs a [planner], which is what plans on the map")
    return dataclasses.replace(preset, source=where)


def anfis_rules(config: ANFISConfig) -> int:
    """The rule count of an ANFIS: every combination of one word per input."""
    return config.words * config.context_words ** len(config.context)


def _covariance_bytes(config: ANFISConfig) -> int:
    """RLS's covariance, float64, over the consequents (3 x the words too in mode "lse")."""
    inputs = 1 + len(config.context)
    size = anfis_rules(config) * (inputs + 1)
    if config.mode == "lse":
        size += 3 * (config.words + len(config.context) * config.context_words)
    return 8 * size**2


def _check_planner_work(planner: PlannerConfig, where: str) -> None:
    for field in ("coarse_points", "fine_points"):
        points = getattr(planner, field)
        if points[0] * points[1] > MAX_PLANNER_CANDIDATES:
            raise PresetError(f"{where}: planner.{field}: {points[0]} x {points[1]} candidates, more than "
                              f"{MAX_PLANNER_CANDIDATES}")
    steps = planner.max_time_s / planner.step_s
    if steps > MAX_PLANNER_STEPS:
        raise PresetError(f"{where}: planner.max_time_s: {planner.max_time_s:g} s in steps of {planner.step_s:g} s "
                          f"is {steps:.0f} steps, more than {MAX_PLANNER_STEPS}")
