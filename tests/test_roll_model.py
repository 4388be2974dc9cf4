"""The green model fitted from ball paths, and the planner on it (controllers.roll_model, roll_planner)."""

import math

import numpy as np
import pytest

from controllers.conventions import stimp_decel_mps2
from controllers.roll_model import (HillPrior, Launch, LaunchMap, SlopeField, angular_velocities, hole_approach,
                                    modelled_approach, path_kinematics)

G_ROLL = 5.0 / 7.0 * 9.81  # a solid ball rolling on a slope accelerates at 5/7 g sin(angle)


RADIUS_M = 0.02135


def quat_multiply(a, b):
    w1, v1, w2, v2 = a[0], a[1:], b[0], b[1:]
    return np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]


def rolled_path(start, velocity, gradient_of, decel, *, skid_s=0.0, sample_s=0.01, step_s=1e-4, time_s=4.0):
    """A ball path obeying a = -gradient(p) - c v/|v|, sampled every `sample_s` like PuttSimulator's
    (the first sample at rest on the start): first `skid_s` of sliding without spin under 3.9 m/s²
    of braking, then rolling (ω = ẑ × v / r). Returns times, positions and orientations."""
    p, v, q = np.array(start, float), np.array(velocity, float), np.array([1.0, 0.0, 0.0, 0.0])
    times, points, quats = [0.0], [p.copy()], [q.copy()]
    t, next_sample = 0.0, sample_s
    while t < time_s and np.hypot(*v) > 0.02:
        skidding = t < skid_s
        v = v - step_s * (gradient_of(p) + (3.9 if skidding else decel) * v / np.hypot(*v))
        p = p + step_s * v
        omega = np.zeros(3) if skidding else np.array([-v[1], v[0], 0.0]) / RADIUS_M
        half_angle = 0.5 * np.linalg.norm(omega) * step_s
        if half_angle > 0:
            axis = omega / np.linalg.norm(omega)
            q = quat_multiply(np.r_[np.cos(half_angle), np.sin(half_angle) * axis], q)
        t += step_s
        if t >= next_sample - 1e-12:
            times.append(t)
            points.append(p.copy())
            quats.append(q.copy())
            next_sample += sample_s
    return np.array(times), np.array(points), np.array(quats)


def test_stimp_decel_is_the_stimpmeter_definition():
    # 1.83 m/s stops after 10 ft = 3.048 m: c = v² / 2d = 0.549 m/s² (RESULTS: stimp 10, 0.549)
    assert stimp_decel_mps2(10.0) == pytest.approx(1.83**2 / (2 * 3.048))
    assert stimp_decel_mps2(10.0) == pytest.approx(0.549, abs=1e-3)


def test_a_plane_slope_is_recovered_from_one_path():
    """Along one path a slope along the travel and the rolling resistance look alike, so the fit
    leans on the stimp's c (the prior, as in the presets); the slope then comes out right."""
    slope = np.array([0.02, -0.03])  # rise over run
    gradient = G_ROLL * slope
    times, path, quats = rolled_path((1.0, 1.0), (0.3, 1.8), lambda p: gradient, 0.5, skid_s=0.15)
    kinematics = path_kinematics(times, path, quats, hole_xy=(9.0, 9.0), ball_radius_m=RADIUS_M)
    assert kinematics.skid_end is not None and 0.12 <= kinematics.skid_end_time_s <= 0.2
    field = SlopeField((0.0, 0.0), (3.0, 6.0), spacing_m=0.4, ridge=1e-2, smoothing=1.0, decel_prior_mps2=0.5,
                       decel_prior_weight=10.0)
    field.add(kinematics)
    field.solve()
    assert field.decel_mps2 == pytest.approx(0.5, rel=0.02)
    assert field.samples > 100
    on_path = kinematics.positions_m[::20]
    np.testing.assert_allclose(field.gradient(on_path), np.tile(gradient, (len(on_path), 1)), atol=0.02)


def test_the_slope_model_keeps_its_guess_where_no_path_has_been():
    """A path rolled on the guessed hill itself: the fit around the guess (its base) leaves the guess
    alone, so 1.2 m across the hill from the path, where no sample is, the model still has the
    hill's slope; the same path fitted without a guess says nothing there (a flat extrapolation)."""
    guess = HillPrior((-1.0, -1.0), (4.0, 6.0), height_m=0.1, centre_m=(1.6, 2.5), sigma_m=1.0, decel_mps2=0.5)
    times, path, quats = rolled_path((1.0, 0.0), (0.0, 2.2), lambda p: guess.gradient(p[None])[0], 0.5,
                                     skid_s=0.15)
    kinematics = path_kinematics(times, path, quats, hole_xy=(9.0, 9.0), ball_radius_m=RADIUS_M)
    settings = dict(spacing_m=0.4, ridge=1e-2, smoothing=1.0, decel_prior_mps2=0.5, decel_prior_weight=10.0)
    fields = {"guessed": SlopeField((-1.0, -1.0), (4.0, 6.0), base=guess, **settings),
              "none": SlopeField((-1.0, -1.0), (4.0, 6.0), **settings)}
    across = np.array([[2.2, 2.5], [2.2, 3.0]])  # beyond the hill's top, 1.2 m right of the path
    slope = guess.gradient(across)
    assert np.all(np.hypot(*slope.T) > 0.2)  # 0.1 m over 1 m: a real slope there
    for field in fields.values():
        field.add(kinematics)
        field.solve()
        np.testing.assert_allclose(field.gradient(kinematics.positions_m[::20]),
                                   guess.gradient(kinematics.positions_m[::20]), atol=0.05)
    np.testing.assert_allclose(fields["guessed"].gradient(across), slope, atol=0.02)
    assert np.all(np.hypot(*(fields["none"].gradient(across) - slope).T) > 0.1)


def test_skid_samples_are_left_out_of_the_fit():
    times, path, quats = rolled_path((1.0, 1.0), (0.0, 2.0), lambda p: np.zeros(2), 0.5, skid_s=0.3)
    kinematics = path_kinematics(times, path, quats, hole_xy=(9.0, 9.0), ball_radius_m=RADIUS_M)
    assert 0.28 <= kinematics.skid_end_time_s <= 0.32  # where the spin catches up
    braking = -np.einsum("ij,ij->i", kinematics.accelerations_mps2, kinematics.velocities_mps) / np.hypot(
        *kinematics.velocities_mps.T)
    np.testing.assert_allclose(braking, 0.5, atol=0.01)  # none of the 3.9 m/s² of the skid


def test_angular_velocity_from_orientations():
    times = np.arange(5) * 0.01
    angles = 3.0 * times  # 3 rad/s about the x axis
    quats = np.stack([np.cos(angles / 2), np.sin(angles / 2), 0 * angles, 0 * angles], axis=-1)
    np.testing.assert_allclose(angular_velocities(times, quats)[1:-1], [[3.0, 0.0, 0.0]] * 3, atol=1e-9)


def test_hole_approach_hand_worked():
    reading = {"start_xy": (0.0, 0.0), "hole_xy": (0.0, 4.0), "decel_mps2": 0.5, "aim_past_hole_m": 0.4}
    # stopped 1 m short on the line: strength -1 - 0.4, side 0
    strength, side = hole_approach([[0.0, 3.0]], [[0.0, 0.0]], **reading)
    assert strength[0] == pytest.approx(-1.4) and side[0] == pytest.approx(0.0)
    # passing 0.1 m right of the hole at 1 m/s: 1² / (2 · 0.5) - 0 - 0.4 = 0.6 left over; the hole is 0.1 m left
    strength, side = hole_approach([[0.1, 4.0]], [[0.0, 1.0]], **reading)
    assert strength[0] == pytest.approx(0.6) and side[0] == pytest.approx(0.1)


def test_modelled_roll_on_flat_ground_stops_at_v2_over_2c():
    field = SlopeField((-1.0, -1.0), (1.0, 6.0), spacing_m=0.4, ridge=1e-2, smoothing=1.0, decel_prior_mps2=0.5,
                       decel_prior_weight=1.0)
    field.solve()  # no paths: flat, with the prior's c
    # A ball at 2 m/s rolls 2² / (2 · 0.5) = 4 m: aimed at a hole 3.6 m ahead it passes with 0.4 m to go.
    strength, side = modelled_approach(field, [[0.0, 0.0]], [[0.0, 2.0]], start_xy=(0.0, 0.0), hole_xy=(0.0, 3.6),
                                       aim_past_hole_m=0.4, step_s=0.005, max_time_s=10.0)
    assert strength[0] == pytest.approx(0.0, abs=0.02) and side[0] == pytest.approx(0.0, abs=1e-9)


def test_launch_map_is_affine_in_the_swing():
    launches = LaunchMap()
    for swing in (1.0, 2.0):
        launches.add(Launch(swing, 90.0, 0.1 * swing**2, 0.0, 1.3 * swing + 0.01, 0.5))
    positions, velocities = launches.predict(np.array([1.5]), np.array([80.0]), (1.0, 1.0))
    assert np.hypot(*velocities[0]) == pytest.approx(1.3 * 1.5 + 0.01)
    assert math.degrees(math.atan2(velocities[0, 1], velocities[0, 0])) == pytest.approx(80.5)
    np.testing.assert_allclose(positions[0], (1.0 + 0.225 * math.cos(math.radians(80)),
                                              1.0 + 0.225 * math.sin(math.radians(80))))


@pytest.fixture
def planner():
    from controllers.presets import load_preset
    from controllers.roll_planner import RollPlanner

    return RollPlanner(load_preset("tuned").planner, swing_limits=(0.1, 10.0), yaw_limits=(-45.0, 225.0),
                       aim_past_hole_m=0.4)


def held(passes, origin):
    """The held command after `passes` on a model whose pass moves 0.5 m to the right per degree of yaw."""
    from controllers.roll_planner import held_command

    return held_command(passes, origin, model_slope=lambda: -0.5, yaw_limits=(-45.0, 225.0))


def test_a_held_pass_keeps_its_swing_and_re_aims_on_the_models_slope():
    passes = [[0.8, 100.0, 1.0, 0.1, 1.3]]  # log swing, yaw, strength, side (m), speed (m/s)
    swing, yaw = held(passes, (0.8, 100.0))
    assert swing == pytest.approx(math.exp(0.8)) and yaw == pytest.approx(100.2)  # 100 - 0.1 / -0.5


def test_held_passes_at_one_swing_measure_the_slope_when_it_agrees_in_sign():
    passes = [[0.8, 100.0, 1.0, 0.1, 1.3], [0.8, 100.2, 1.0, -0.3, 1.3]]  # -2 m/deg
    assert held(passes, (0.8, 100.2))[1] == pytest.approx(100.1 - (-0.1) / -2.0)
    passes[1][3] = 0.3  # +1 m/deg, against the model: its -0.5 is kept, from the pass nearest the hole
    passes.append([0.8, 100.1, 1.0, 0.2, 1.3])
    assert held(passes, (0.8, 100.1))[1] == pytest.approx(100.0 - 0.1 / -0.5)


def test_a_held_pass_is_re_aimed_from_the_pass_nearest_the_hole():
    """Seed 506's held passes at 1.4 m/s (0.29 m hill): two wide ones, then three creeping towards the
    hole. The line through all of them (-1.19 m/deg) does not quite fit near the hole: from the
    passes' centroid it re-aims to 93.475, 0.005 deg past the last (each pass there pulls the centroid
    back, and the next four putts crept 6, 4, 3, 2 cm off the centre). Without a pass on the hole's
    other side, it re-aims from the nearest pass along that line, 0.03 deg on, to where its side of
    4 cm is gone; with the wide pass on the other side it re-aims between the two nearest on either side."""
    yaws, sides = [92.89, 93.79, 93.43, 93.45, 93.47], [0.66, -0.44, 0.09, 0.06, 0.04]
    passes = [[0.8, yaw, 1.5, side, 1.4] for yaw, side in zip(yaws, sides)]
    slope = np.polyfit(yaws, sides, 1)[0]
    assert slope == pytest.approx(-1.195, abs=1e-3)
    assert np.mean(yaws) - np.mean(sides) / slope == pytest.approx(93.475, abs=1e-3)  # the centroid's re-aim
    one_side = [p for p in passes if p[3] > 0]
    one_side_slope = np.polyfit(yaws[:1] + yaws[2:], sides[:1] + sides[2:], 1)[0]
    assert held(one_side, (0.8, 93.47))[1] == pytest.approx(93.47 - 0.04 / one_side_slope)
    assert held(passes, (0.8, 93.47))[1] == pytest.approx(93.47 + 0.32 * 0.04 / 0.48) == pytest.approx(93.4967,
                                                                                                       abs=1e-4)


def test_held_passes_either_side_of_the_hole_are_re_aimed_between_the_nearest_two():
    """A ridge's held passes (validation green 30000 + 95, 6.1 m): a wide one at 62.351 deg (+0.647 m), one
    at 62.975 (+0.061 m), then one at 63.040 (-0.087 m). Re-aimed from the nearest pass along the line
    through all three (-1.02 m/deg) the putt goes to 63.035, where the pass stays 7 cm off, and so does
    each of the five re-aims after it; between the two nearest passes either side of the hole
    it goes to 62.975 + 0.065 x 0.061 / 0.148 = 63.0017 deg."""
    passes = [[0.8, yaw, 1.5, side, 1.3] for yaw, side in ((62.351, 0.647), (62.975, 0.061), (63.0397, -0.087))]
    assert held(passes, (0.8, 63.0397))[1] == pytest.approx(62.975 + 0.0647 * 0.061 / 0.148) == pytest.approx(
        63.0017, abs=1e-4)


def test_a_held_swing_that_falls_short_is_nudged_up():
    passes = [[0.8, 100.0, 1.0, 0.1, 1.3], [0.8, 100.2, -1.0, 2.0, 0.0]]
    swing, yaw = held(passes, (0.8, 100.2))
    assert swing == pytest.approx(math.exp(0.805)) and yaw == pytest.approx(100.2)
    passes = [[0.8, 100.0 + 0.1 * k, 1.0, 0.1 - 0.02 * k, 1.3] for k in range(8)]  # 8 tries
    assert held(passes, (0.8, 100.7))[0] == pytest.approx(math.exp(0.805))


@pytest.mark.parametrize("passed", [[0.8, 100.0, 1.0, 0.01, 1.7],  # too fast to drop
                                    [0.8, 100.0, 1.0, 1.2, 1.0],  # too far off
                                    [0.8, 100.0, -0.5, 0.01, 0.1],  # short of the hole
                                    [0.8, 100.0, 0.3, 0.01, 0.9]])  # in the window: the planner's
def test_passes_that_could_not_drop_are_not_held(passed):
    assert held([passed], (0.8, 100.0)) is None


def test_hill_prior_gradient_hand_worked():
    """One sigma east of a 0.1 m hill's top: dH/dx = -(5/7 g h) e^(-1/2) / sigma, dH/dy = 0."""
    prior = HillPrior((-3, -3), (3, 3), height_m=0.1, centre_m=(0.0, 0.0), sigma_m=1.0, decel_mps2=0.5)
    gradient = prior.gradient([[1.0, 0.0], [0.0, 0.0]])
    assert gradient[0] == pytest.approx([-G_ROLL * 0.1 * math.exp(-0.5), 0.0])
    assert gradient[1] == pytest.approx([0.0, 0.0])


def test_hill_prior_from_rise_hand_worked():
    """Start and hole one sigma either side of the top: each stands at h e^(-1/2), so a rise of
    0.1 m above their baseline is a hill of 0.1 / (1 - e^(-1/2)) m; the cap stops a flat end-to-end."""
    geometry = dict(start_m=(-1.0, 0.0), hole_m=(1.0, 0.0), centre_m=(0.0, 0.0), sigma_m=1.0, decel_mps2=0.5)
    prior = HillPrior.from_rise((-3, -3), (3, 3), rise_m=0.1, **geometry)
    assert prior.height == pytest.approx(G_ROLL * 0.1 / (1.0 - math.exp(-0.5)))
    capped = HillPrior.from_rise((-3, -3), (3, 3), rise_m=0.5, max_height_m=1.0, **geometry)
    assert capped.height == pytest.approx(G_ROLL * 1.0)


def test_hill_prior_from_rise_recovers_the_hill_that_observe_measured():
    """A short putt across the flank of a wide round hill: s3 (the rise above the start-hole
    baseline) is a fifth of the hill's height, and the prior built from s3 and s5 gets the height
    back within 10 %, where taking s3 as the height would be 5x too low."""
    from putter.world.green_maker import hill_heights
    from putter.world.greens import Green
    from putter.task.observations import observe

    height_m, sigma_m, start, hole = 0.2, 1.05, np.array([2.5, 2.0]), np.array([2.5, 3.2])
    centre = np.array([2.9, 2.6])  # 0.4 m right of the line's middle
    x_m, y_m = np.linspace(0.0, 5.0, 501), np.linspace(0.0, 7.0, 701)
    heights = hill_heights(x_m[None, :], y_m[:, None], height_m=height_m, centre_m=centre,
                           covariance_m2=np.eye(2) * sigma_m**2)
    green = Green(name="flank", heights_m=heights, size_m=(5.0, 7.0), start_m=tuple(start), hole_m=tuple(hole),
                  stimp_ft=10.0)
    _, _, rise_m, _, right = observe(green)
    assert rise_m < 0.25 * height_m and right == pytest.approx(0.4, abs=0.05)
    prior = HillPrior.from_rise(start - 2, hole + 2, start_m=start, hole_m=hole, rise_m=rise_m,
                                centre_m=(start + hole) / 2 + np.array([right, 0.0]), sigma_m=sigma_m,
                                decel_mps2=0.5)
    assert prior.height / G_ROLL == pytest.approx(height_m, rel=0.1)


def test_no_first_putt_plan_without_launches_or_on_a_green_already_putted():
    import dataclasses

    from controllers.presets import load_preset
    from controllers.roll_planner import HillGuess, RollPlanner

    uncalibrated = dataclasses.replace(load_preset("tuned").planner, putter_launches=())
    planner = RollPlanner(uncalibrated, swing_limits=(0.1, 10.0), yaw_limits=(-45.0, 225.0), aim_past_hole_m=0.4)
    geometry = dict(start_xy=(0.0, 0.0), hole_xy=(0.0, 3.0), stimp_ft=10.0, guess=HillGuess(0.0, 0.0))
    assert planner.first_putt([30.0, 0.5, 0.0, 90.0, 0.0], 2.0, 90.0, **geometry) is None  # no launch yet
    planner.launches.add(Launch(2.0, 90.0, 0.2, 0.0, 1.2, 0.0))
    planner.situation = [30.0, 0.5, 0.0, 90.0, 0.0]
    assert planner.first_putt([30.0, 0.5, 0.0, 90.0, 0.0], 2.0, 90.0, **geometry) is None  # putted on


def test_the_launch_map_starts_from_the_putter_calibration_and_this_green_s_launches_replace_it(planner):
    """tuned's planner starts with the flat green's 4 calibration launches; a putt on this green whose
    skid ends slower than the calibration says (0.9 against 1.83 m/s at 2 rad/s: a strike uphill) is
    then the only launch the model rolls, and the calibration is kept for the next green."""
    from controllers.roll_planner import PuttPath

    assert len(planner.launches.launches) == 4 and planner.launches_here == 0
    calibrated_speed = planner.launches.predict(np.array([2.0]), np.array([90.0]), (0.0, 0.0))[1]
    assert np.hypot(*calibrated_speed[0]) == pytest.approx(1.83, abs=0.01)
    times, path, quats = rolled_path((0.0, 0.0), (0.0, 1.2), lambda p: np.zeros(2), 0.5, skid_s=0.1)
    planner.observe([30.0, 0.5, 0.0, 90.0, 0.0], 2.0, 90.0,
                    PuttPath(times, path, quats, (0.0, 3.0), 10.0, RADIUS_M))
    assert len(planner.launches.launches) == 5 and planner.launches_here == 1
    here = planner.launches.latest(1)
    assert here.launches == planner.launches.launches[-1:]
    launch_speed = np.hypot(*here.predict(np.array([2.0]), np.array([90.0]), (0.0, 0.0))[1][0])
    assert launch_speed < 0.9
    modelled = planner.modelled_misses(np.array([math.log(2.0)]), np.array([90.0]))
    expected = modelled_approach(planner.field, *here.predict(np.array([2.0]), np.array([90.0]), (0.0, 0.0)),
                                 start_xy=(0.0, 0.0), hole_xy=(0.0, 3.0), aim_past_hole_m=0.4,
                                 step_s=planner.config.step_s, max_time_s=planner.config.max_time_s)
    np.testing.assert_array_equal(np.ravel(modelled), np.ravel(expected))


def test_a_planner_state_saved_without_a_guess_or_this_green_s_launches_still_loads(planner):
    """The state of a planner saved before the guess and the green's own launches were kept: no
    guess (the model fits around nothing) and no launch counted as this green's."""
    from controllers.roll_planner import HillGuess, PuttPath

    times, path, quats = rolled_path((0.0, 0.0), (0.0, 1.5), lambda p: np.zeros(2), 0.5, skid_s=0.1)
    planner.observe([30.0, 0.5, 0.02, 90.0, 0.3], 2.0, 90.0, PuttPath(times, path, quats, (0.0, 3.0), 10.0, RADIUS_M),
                    guess=HillGuess(0.02, 0.3))
    state = planner.state()
    assert state["guess"] == (0.02, 0.3) and state["launches_here"] == 1
    planner.load_state(state)
    assert planner.guess == HillGuess(0.02, 0.3) and planner.field.base is not None and planner.launches_here == 1
    old = {key: value for key, value in state.items() if key not in ("guess", "launches_here")}
    planner.load_state(old)
    assert planner.guess is None and planner.field.base is None and planner.launches_here == 0


def test_with_no_slow_pass_the_planner_plans_a_fast_centred_one(monkeypatch):
    """A crest just before the hole (a synthetic model): a swing below e^0.7 stops short (1 m),
    and every one that clears it passes 1.2 m or more beyond the aim, past the slow window's 0.6 m.
    The planner then plans for the fast target: a pass within FAST_SIDE_M of the centre and at most
    FAST_SPEED_MPS (1.4 m/s, 1.56 m of roll beyond the aim at c = 0.5 m/s²). Without the fast
    target it has no plan."""
    import types

    from controllers import roll_planner
    from controllers.presets import load_preset
    from controllers.roll_model import Launch
    from controllers.roll_planner import PuttPath, RollPlanner

    def misses(log_swing, yaw):
        log_swing, yaw = np.asarray(log_swing, float), np.asarray(yaw, float)
        return np.where(log_swing < 0.7, -1.0, 1.2 + 4.0 * (log_swing - 0.7)), -0.5 * (yaw - 100.0)

    class CrestPlanner(RollPlanner):
        def modelled_misses(self, log_swing, yaw):
            return misses(log_swing, yaw)

    planner = CrestPlanner(load_preset("tuned").planner, swing_limits=(0.1, 10.0), yaw_limits=(-45.0, 225.0),
                           aim_past_hole_m=0.4)
    planner.field, planner.frame = types.SimpleNamespace(decel_mps2=0.5), ([0.0, 0.0], [0.0, 3.0], 10.0)
    planner.launches.add(Launch(2.0, 90.0, 0.2, 0.0, 1.2, 0.0))
    # the last putt: straight through the hole at 1.6 m/s (too fast to hold), where the model says
    # so too (strength 1.6² / 2c - 0.4 = 2.16 m at log swing 0.94, side 0 at yaw 100): no bias
    times = np.arange(0.0, 3.0, 0.01)
    path = PuttPath(times_s=times, xy_m=np.stack([np.zeros_like(times), 1.6 * times], axis=1),
                    quats_wxyz=np.tile([1.0, 0.0, 0.0, 0.0], (len(times), 1)), hole_xy_m=(0.0, 3.0),
                    stimp_ft=10.0, ball_radius_m=RADIUS_M)
    swing, yaw = planner.plan(math.exp(0.94), 100.0, path)
    assert 0.7 <= math.log(swing) <= 0.7 + (1.56 - 1.2) / 4.0  # cleared the crest, inside the fast window
    assert abs(misses(math.log(swing), yaw)[1]) <= roll_planner.FAST_SIDE_M
    monkeypatch.setattr(roll_planner, "FAST_SPEED_MPS", 1.0)  # 0.6 m beyond the aim: no wider window
    planner.passes.clear()
    assert planner.plan(math.exp(0.94), 100.0, path) is None
