"""The integrated putting agent and its presets, without MuJoCo."""

import dataclasses
import tomllib

import numpy as np
import pytest

from controllers.feedback import PuttFeedback
from controllers.elevation_map import ElevationMap
from controllers.presets import PRESETS_DIR, ANFISConfig, PartConfig, PresetError, load_preset
from controllers.putting_agent import MissCorrector, PuttingAgent, part_misses

LIMITS = {"strength": (0.1, 5.0), "direction": (-180.0, 180.0)}
TABLE3_STATE = np.array([51.4, 0.5, 0.195, 122.85, -0.61])  # THESIS.md §1


def feedback(states, *, rewards, putt_length_m, rest_along_m, rest_bearing_miss_deg, path_along_m=None,
             path_bearing_miss_deg=None, stop_reason="at_rest"):
    """A putt's feedback as putter.task makes it, without a path; its path's miss is the resting one unless given."""
    return PuttFeedback(states=np.asarray(states, float), rewards=rewards, stop_reason=stop_reason,
                        putt_length_m=putt_length_m, rest_along_m=rest_along_m,
                        rest_bearing_miss_deg=rest_bearing_miss_deg,
                        path_along_m=rest_along_m if path_along_m is None else path_along_m,
                        path_bearing_miss_deg=rest_bearing_miss_deg if path_bearing_miss_deg is None
                        else path_bearing_miss_deg)


def agent(name="thesis_2x2_3words", seed=0):
    return PuttingAgent(load_preset(name), np.random.default_rng(seed), command_limits=LIMITS)


@pytest.mark.parametrize("name", sorted(p.stem for p in PRESETS_DIR.glob("*.toml")))
def test_every_bundled_preset_loads_and_acts(name):
    player = agent(name)
    if player.preset.perception is not None:  # a camera's map: here a flat green around the 5.1 m putt
        player.perceive(ElevationMap(np.zeros((161, 161)), (-8.0, -8.0), 0.1))
    decisions = player.act(TABLE3_STATE)
    assert set(decisions) == {"strength", "direction"}
    for part, decision in decisions.items():
        assert LIMITS[part][0] <= decision.command <= LIMITS[part][1]
        assert decision.truth_values.shape == (45,)
        assert decision.truth_values.sum() == pytest.approx(1.0)


@pytest.mark.parametrize("path", sorted(PRESETS_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_every_bundled_preset_names_every_parameter_that_applies_to_it(path):
    """No bundled preset leans on a default: aim_past_hole_m is the strength part's, bracket_tolerance
    the bracketed correction's, and the context fields apply to an ANFIS with context inputs."""
    table = tomllib.loads(path.read_text())
    for name in ("strength", "direction"):
        part = table[name]
        wanted = {f.name for f in dataclasses.fields(PartConfig)} - {"anfis"}
        wanted -= {"aim_past_hole_m"} if name == "direction" else set()
        wanted -= set() if part["correction"] == "bracketed" else {"bracket_tolerance"}
        assert wanted <= set(part), f"{name}: {sorted(wanted - set(part))}"
        if "anfis" in part:
            wanted = {f.name for f in dataclasses.fields(ANFISConfig)}
            wanted -= set() if part["anfis"].get("context") else {"context", "context_ranges", "context_words"}
            assert wanted <= set(part["anfis"]), f"{name}.anfis: {sorted(wanted - set(part['anfis']))}"


def test_one_by_one_decisions_are_the_observed_distance_and_direction():
    """With one singleton at each rule's own word centre, the strong partition gives back the state."""
    decisions = agent("thesis_1x1").act(TABLE3_STATE)
    assert decisions["strength"].decision == pytest.approx(5.14)  # 51.4 dm in metres
    assert decisions["direction"].decision == pytest.approx(122.85)
    # The ANFIS starts as the preset's prior: swing = 0.2 rad/s per metre + 0.75; yaw = decision.
    assert decisions["strength"].command == pytest.approx(0.2 * 5.14 + 0.75, rel=1e-6)
    assert decisions["direction"].command == pytest.approx(122.85, rel=1e-6)


def test_fql_alone_commands_are_its_singletons_mixed():
    decisions = agent("thesis_fql30").act(TABLE3_STATE)
    preset = load_preset("thesis_fql30")
    assert min(preset.strength.singletons) <= decisions["strength"].command <= max(preset.strength.singletons)
    assert decisions["strength"].command == decisions["strength"].decision


def test_part_misses():
    # A 4 m putt that rolled 1 m: strength miss log(1/4); 10 deg left.
    misses = part_misses(stop_reason="at_rest", putt_length_m=4.0, rolled_along_m=1.0, miss_bearing_deg=10.0,
                         aim_past_hole_m=0.0)
    assert misses == {"strength": pytest.approx(np.log(0.25)), "direction": 10.0}
    # Off the side of the green, short: nothing about strength.
    misses = part_misses(stop_reason="off_green", putt_length_m=4.0, rolled_along_m=2.0, miss_bearing_deg=30.0,
                         aim_past_hole_m=0.4)
    assert misses["strength"] is None
    # ...unless it had turned back first (reached 2 m, ended at 0.5 m): its reach was measured on the green.
    misses = part_misses(stop_reason="off_green", putt_length_m=4.0, rolled_along_m=2.0, miss_bearing_deg=30.0,
                         aim_past_hole_m=0.0, rested_along_m=0.5)
    assert misses["strength"] == pytest.approx(np.log(0.5))
    # A ball sent backwards off the green never turned back: its reach is the start.
    assert part_misses(stop_reason="off_green", putt_length_m=4.0, rolled_along_m=0.0, miss_bearing_deg=170.0,
                       aim_past_hole_m=0.0, rested_along_m=-1.0)["strength"] is None
    assert part_misses(stop_reason="holed", putt_length_m=4.0, rolled_along_m=4.0, miss_bearing_deg=0.0,
                       aim_past_hole_m=0.4) == {"strength": 0.0, "direction": 0.0}


def test_proportional_correction_is_the_thesis_reading():
    preset = load_preset("thesis_2x2_3words")
    strength = MissCorrector(preset.strength, nominal_slope=2.0, max_step=np.log1p(preset.strength.max_correction))
    # Rolled 1 m of 4 m: v_d = v sqrt(4/1) = 2 v, clipped to a factor 1.5.
    assert np.exp(strength.desired([0], np.log(1.0), np.log(0.25))) == pytest.approx(1.5)
    # Rolled 3.24 m of 4 m: v_d = v sqrt(4/3.24) = v / 0.9.
    assert np.exp(strength.desired([0], np.log(0.9), np.log(3.24 / 4))) == pytest.approx(1.0)
    direction = MissCorrector(preset.direction, nominal_slope=1.0, max_step=20.0)
    assert direction.desired([0], 100.0, 5.0) == pytest.approx(95.0)  # ball 5 deg left: aim 5 deg right
    assert direction.desired([0], 100.0, None) == 100.0


def test_secant_correction_measures_the_slope():
    preset = load_preset("tuned")
    direction = MissCorrector(preset.direction, nominal_slope=1.0, max_step=20.0)
    # A hill triples the effect of the aim: e = 3 (u - 100).
    assert direction.desired([1], 104.0, 12.0) == pytest.approx(92.0)  # first putt: nominal slope 1
    assert direction.desired([1], 92.0, -24.0) == pytest.approx(100.0)  # secant slope 3 lands on the root
    # A new situation forgets the old slope.
    assert direction.desired([2], 104.0, 12.0) == pytest.approx(92.0)


def watershed_miss_deg(aim_deg: float) -> float:
    """A hill splits the balls: aimed below 48 deg they run off 25 deg right, above it 25 deg left."""
    return -25.0 if aim_deg < 48.0 else 25.0


@pytest.mark.parametrize("correction", ["secant", "bracketed"])
def test_bracketed_correction_closes_in_on_a_jump_that_the_secant_circles(correction):
    config = dataclasses.replace(load_preset("tuned").direction, correction=correction)
    direction = MissCorrector(config, nominal_slope=1.0, max_step=20.0)
    aims = [40.0]
    for _ in range(12):
        aims.append(direction.desired([1], aims[-1], watershed_miss_deg(aims[-1])))
    if correction == "secant":
        assert min(abs(a - 48.0) for a in aims[4:]) > 1.0  # it keeps jumping across
    else:
        # 40 -> 60 (nominal step, clipped) -> 50 (secant inside [40, 60]) -> then bisections of the bracket
        assert aims[:5] == pytest.approx([40.0, 60.0, 50.0, 45.0, 47.5])
        assert abs(aims[11] - 48.0) < 0.02
        # Closed down to 0.02 deg (1e-3 of the 20 deg step) the bracket holds a jump, not a root: let go.
        assert direction.bracket[1:] == [None, None] and abs(aims[12] - 48.0) == pytest.approx(20.0, abs=0.02)


def test_bracket_drops_a_side_the_newest_putt_contradicts():
    config = dataclasses.replace(load_preset("tuned").direction, correction="bracketed")
    direction = MissCorrector(config, nominal_slope=1.0, max_step=20.0)
    direction.desired([1], 40.0, -5.0)
    direction.desired([1], 50.0, 5.0)
    assert direction.bracket[1:] == [[40.0, -5.0, 0.0], [50.0, 5.0, 0.0]]
    direction.desired([1], 52.0, -1.0)  # the ground moved: short at 52, beyond the old long side
    assert direction.bracket[1:] == [[52.0, -1.0, 0.0], None]
    direction.desired([2], 45.0, 1.0)  # a new situation starts a new bracket
    assert direction.bracket[1:] == [None, [45.0, 1.0, 0.0]]


def test_bracket_drops_a_side_measured_with_another_swing():
    config = dataclasses.replace(load_preset("tuned").direction, correction="bracketed", bracket_tolerance=0.02)
    direction = MissCorrector(config, nominal_slope=1.0, max_step=20.0)
    direction.desired([1], 40.0, -5.0, other=np.log(2.0))
    direction.desired([1], 50.0, 5.0, other=np.log(2.02))  # 1 % faster: the short side holds
    assert [side[0] for side in direction.bracket[1:]] == [40.0, 50.0]
    direction.desired([1], 46.0, 1.0, other=np.log(2.2))  # 10 % faster: the break moved, both old sides go
    assert direction.bracket[1:] == [None, [46.0, 1.0, pytest.approx(np.log(2.2))]]


@pytest.mark.parametrize("miss_from, expected_swing", [("rest", 1.5), ("path", 1.0 * np.sqrt(4.0 / 3.24))])
def test_miss_from_picks_where_the_miss_is_read(tmp_path, miss_from, expected_swing):
    """A ball that reached 3.24 m of a 4 m putt and rolled back to 1 m: "rest" reads a putt 4x short
    (clipped to a 1.5x faster swing); "path" reads its reach."""
    text = (PRESETS_DIR / "thesis_1x1.toml").read_text()
    text = text.replace('miss_from = "path"', f'miss_from = "{miss_from}"')
    (tmp_path / "p.toml").write_text(text)
    learner = PuttingAgent(load_preset(tmp_path / "p.toml"), np.random.default_rng(0), command_limits=LIMITS)
    assert learner.preset.strength.miss_from == learner.preset.direction.miss_from == miss_from
    swing = learner.act(TABLE3_STATE)["strength"].command
    desired = learner.learn(feedback(TABLE3_STATE, rewards={"strength": -1.0, "direction": -1.0},
                                     putt_length_m=4.0, rest_along_m=1.0, rest_bearing_miss_deg=10.0,
                                     path_along_m=3.24, path_bearing_miss_deg=2.0))
    assert desired["strength"] == pytest.approx(swing * expected_swing)
    aim = learner.parts["direction"].last_decision.command
    assert desired["direction"] == pytest.approx(aim - (10.0 if miss_from == "rest" else 2.0))


def test_a_heading_past_the_yaw_limit_is_the_same_heading_inside_it():
    parts = agent().parts
    assert [parts["direction"].in_range(yaw) for yaw in (-200.0, 190.0, 180.0, -180.0, 37.5, 555.0)] == \
        [160.0, -170.0, 180.0, -180.0, 37.5, -165.0]
    assert parts["strength"].in_range(7.0) == 5.0 and parts["strength"].in_range(-1.0) == 0.1  # swing: clipped
    half_turn = PuttingAgent(load_preset("thesis_1x1"), np.random.default_rng(0),
                             command_limits={"strength": (0.1, 5.0), "direction": (-90.0, 90.0)})
    assert half_turn.parts["direction"].in_range(-100.0) == -90.0  # a yaw that cannot turn round is clipped


def test_a_correction_across_the_yaw_seam_turns_the_putter_the_right_way():
    """Hole at 175 deg; the ball went 15 deg right of it, so aim 15 deg left: 190 deg, which the
    -180..180 deg yaw reaches as -170 deg. Clipping it to 180 deg would have turned the putter
    only 5 deg, and a putter at the limit would never turn again (seeds 44, 175 and 200 of
    Table 6 stayed at -180 deg for 1000 putts)."""
    learner = agent("thesis_1x1")
    state = TABLE3_STATE.copy()
    state[3] = 175.0
    assert learner.act(state)["direction"].command == pytest.approx(175.0)
    desired = learner.learn(feedback(state, rewards={"strength": -1.0, "direction": -1.0},
                                     putt_length_m=4.0, rest_along_m=4.2, rest_bearing_miss_deg=-15.0))
    assert desired["direction"] == pytest.approx(-170.0)
    assert learner.act(state, explore=False)["direction"].command == pytest.approx(-170.0, abs=0.5)


@pytest.mark.parametrize("name", ["thesis_1x1", "thesis_2x2_3words"])
def test_the_yaw_map_runs_on_across_the_seam(name):
    """The hole at 175 deg. For 60 putts the ball goes where it is aimed, and the ANFIS settles
    there (its RLS gain shrinks as it does). Then the ground bends every ball 40 deg right: holing
    takes a yaw of 215 deg, which the servo plays as -145 deg. The ANFIS's map runs on past 180 deg
    (its target is the desired heading's turn nearest its output), so the aim walks across the
    seam. A target at the far end of the map's range (-165 deg for 195) was averaged with those
    beside the near end, and the aim stalled by the seam: at 157 deg here for thesis_2x2_3words,
    and for 935 putts on Fig. 4.8's seed 46."""
    learner = agent(name)
    state = TABLE3_STATE.copy()
    state[3] = 175.0
    for putt in range(300):
        yaw = learner.act(state, explore=False)["direction"].command
        bend_deg = 0.0 if putt < 60 else 40.0
        miss = (yaw - bend_deg - 175.0 + 180.0) % 360.0 - 180.0
        learner.learn(feedback(state, rewards={"strength": -1.0, "direction": -1.0},
                               putt_length_m=4.0, rest_along_m=4.2, rest_bearing_miss_deg=miss))
    assert learner.act(state, explore=False)["direction"].command == pytest.approx(-145.0, abs=2.0)


def test_context_inputs_let_one_map_hold_two_greens():
    """`general` feeds grass and hill to the strength ANFIS: it starts as the flat prior everywhere,
    and what it learns on a slow green moves the command on a fast green much less."""
    learner = agent("general")
    assert learner.parts["strength"].anfis.n_inputs == 3 and learner.parts["direction"].anfis.n_inputs == 3
    slow, fast = TABLE3_STATE.copy(), TABLE3_STATE.copy()
    slow[1], fast[1] = 1.0, 0.0  # s2: slow grass, fast grass
    prior = 0.2 * 5.14 + 0.75
    assert learner.act(fast)["strength"].command == pytest.approx(prior, rel=1e-6)
    swing = learner.act(slow)["strength"].command
    assert swing == pytest.approx(prior, rel=1e-6)
    for _ in range(3):  # the slow green needs a harder swing: it rolled half the putt each time
        learner.learn(feedback(slow, rewards={"strength": -0.5, "direction": 0.0}, putt_length_m=5.14,
                               rest_along_m=0.5 * (5.14 + 0.4), rest_bearing_miss_deg=0.0))
        swing = learner.act(slow)["strength"].command
    on_fast = learner.act(fast)["strength"].command
    assert swing > 1.5 * prior
    assert abs(on_fast - prior) < 0.5 * (swing - prior)


def test_corrector_memory_must_hold_previous_and_bracket():
    corrector = MissCorrector(load_preset("tuned").direction, nominal_slope=1.0, max_step=20.0)
    with pytest.raises(ValueError, match="correctors"):
        corrector.load_state([[1.0], 92.0, -24.0])  # a bare [situation, u, e]: no bracket
    corrector.load_state({"previous": [[1.0], 92.0, -24.0], "bracket": None})
    assert corrector.state() == {"previous": [[1.0], 92.0, -24.0], "bracket": None}


@pytest.mark.parametrize("name", ["thesis_2x2_3words", "tuned"])
def test_save_and_load_restore_decisions_exactly(tmp_path, name):
    """Learned q, ANFIS, corrector memory (tuned: its brackets) and random state survive a file round trip."""
    trained = agent(name, seed=3)
    for putt in range(5):
        trained.act(TABLE3_STATE)
        trained.learn(feedback(TABLE3_STATE, rewards={"strength": -0.3, "direction": -0.6},
                               putt_length_m=5.14, rest_along_m=4.0 + 0.1 * putt, rest_bearing_miss_deg=3.0 - putt))
    trained.save(tmp_path / "learned.npz")
    restored = agent(name, seed=99)
    restored.load(tmp_path / "learned.npz")
    assert [c.state() for c in restored.correctors.values()] == [c.state() for c in trained.correctors.values()]
    for _ in range(5):
        a, b = trained.act(TABLE3_STATE), restored.act(TABLE3_STATE)
        assert {k: (d.decision, d.command) for k, d in a.items()} == {k: (d.decision, d.command) for k, d in b.items()}
        for learner in (trained, restored):
            learner.learn(feedback(TABLE3_STATE, rewards={"strength": -0.1, "direction": -0.2},
                                   putt_length_m=5.14, rest_along_m=5.0, rest_bearing_miss_deg=1.0))


def test_learned_file_for_another_preset_is_refused(tmp_path):
    agent("thesis_2x2_3words").save(tmp_path / "learned.npz")
    with pytest.raises(ValueError, match="learned with preset 'thesis_2x2_3words', not 'thesis_2x2_5words'"):
        agent("thesis_2x2_5words").load(tmp_path / "learned.npz")
    with pytest.raises(ValueError, match="does not fit preset"):  # allowed another preset, but not other shapes
        agent("thesis_2x2_5words").load(tmp_path / "learned.npz", any_preset=True)


BASE = (PRESETS_DIR / "thesis_2x2_3words.toml").read_text()


@pytest.mark.parametrize("edit, field", [
    (lambda s: s.replace("epsilon = 0.01", "epsilon = 0.01\nepsilonn = 0.2"), "fql.epsilonn"),
    (lambda s: s.replace("learning_rate = 0.1   # beta", 'learning_rate = "fast"   # beta'), "fql.learning_rate"),
    (lambda s: s.replace('singleton_mode = "relative"   # multipliers', 'singleton_mode = "weird"   # multipliers'),
     "strength.singleton_mode"),
    (lambda s: s.replace("dead_zone = 0.02\n", ""), "reward.dead_zone"),
    (lambda s: s.replace("words = 3", "words = 3.5", 1), "strength.anfis.words"),
    (lambda s: s + "\n[strength", "toml"),
    (lambda s: s.replace("input_range = [0.2, 10.0]", 'input_range = [0.2, 10.0]\ncontext = ["stimp"]'),
     "strength.anfis.context"),
    (lambda s: s.replace("input_range = [0.2, 10.0]", 'input_range = [0.2, 10.0]\ncontext = ["grass"]'),
     "strength.anfis.context_ranges"),
    (lambda s: s.replace("input_range = [0.2, 10.0]", 'input_range = [0.2, 10.0]\ncontext = ["grass"]\n'
                                                      'context_ranges = [[1.0, 0.0]]'),
     "strength.anfis.context_ranges"),
    (lambda s: s.replace("[strength]\n", '[strength]\nbracket_tolerance = "loose"\n'), "strength.bracket_tolerance"),
    # values out of range, each named with its bounds
    (lambda s: s.replace("discount = 1.0", "discount = 2.0"), "fql.discount: must lie in [0, 1], got 2.0"),
    (lambda s: s.replace("epsilon = 0.01", "epsilon = -1.0"), "fql.epsilon: must lie in [0, 1]"),
    (lambda s: s.replace("learning_rate = 0.1   # beta", "learning_rate = nan   # beta"),
     "fql.learning_rate: must be finite, got nan"),
    (lambda s: s.replace("forgetting = 0.98", "forgetting = 1.5", 1), "strength.anfis.forgetting: must lie in (0, 1]"),
    (lambda s: s.replace("words = 3", "words = 0", 1), "strength.anfis.words: must lie in [1, 25], got 0"),
    (lambda s: s.replace("words = 3", "words = 100000", 1), "strength.anfis.words: must lie in [1, 25]"),
    (lambda s: s.replace("s0 = 10000.0", "s0 = -1.0", 1), "strength.anfis.s0: must lie in (0, inf]"),
    (lambda s: s.replace("saturation = 0.5", "saturation = 0.01"), "reward.dead_zone: must be below saturation"),
    (lambda s: s.replace("saturation = 0.5", "saturation = 1.5"), "reward.saturation: must lie in (0, 1], got 1.5"),
    (lambda s: s.replace("bearing_scale_deg = 30.0", "bearing_scale_deg = 0.0"), "reward.bearing_scale_deg"),
    (lambda s: s.replace("max_correction = 0.5 ", "max_correction = -0.5 "), "strength.max_correction"),
    (lambda s: s.replace("input_range = [0.2, 10.0]", "input_range = [10.0, 0.2]"),
     "strength.anfis.input_range: needs low < high"),
    (lambda s: s.replace("singletons = [0.8, 1.2]", "singletons = [-1.0, 1.2]"), "strength.singletons: must all be > 0"),
    (lambda s: s.replace("singletons = [0.8, 1.2]", "singletons = [nan, 1.2]"), "strength.singletons: expected"),
])
def test_bad_preset_names_the_file_and_the_field(tmp_path, edit, field):
    path = tmp_path / "bad.toml"
    path.write_text(edit(BASE))
    with pytest.raises(PresetError) as error:
        load_preset(path)
    message = str(error.value)
    assert message.startswith(f"{path}: {field}") and "\n" not in message


def test_missing_preset_file():
    with pytest.raises(PresetError, match="no_such_preset: preset: neither a bundled preset"):
        load_preset("no_such_preset")
