"""Physics checked against physical facts: stimpmeter, cup capture, straight rolls, the arm, the strike,
the skid, the roll on inclines and the break across a side slope."""

import mujoco
import numpy as np
import pytest

from controllers.conventions import stimp_decel_mps2, wrap_deg
from putter.world.probes import (SIDE_SLOPE_RELEASE_M, arrive_at_cup, back_edge_throw_m, capture_speed_mps,
                                 chord_capture_mps, fine_launch_slopes, flat_green, free_fall_capture_mps,
                                 free_head_launch_ratio, incline_rolls_m, rolling_sphere_rolls_m,
                                 rolling_sphere_side_roll_m, side_slope_roll, skid_friction, straight_roll_drift_m,
                                 strike_effective_mass_kg, strike_restitution, watch_roll, widest_drop_offset_m)
from putter.world.rules import BALL_MASS_KG, BALL_RADIUS_M, CUP_RADIUS_M, FOOT_M, STIMP_LAUNCH_SPEED_MPS
from putter.world.scene import ROLL_CONTACTS, SceneSettings
from putter.world.sim import PuttSimulator, StopReason

STIMP_RELEASE_M = (2.5, 0.5)


def test_the_ball_is_a_regulation_ball(short_flat_sim):
    """Rules of Golf: at most 45.93 g and at least 42.67 mm across; the MJCF's ball is both limits."""
    model, ball = short_flat_sim.model, short_flat_sim.scene.ball_geom
    assert model.geom_size[ball][0] == pytest.approx(BALL_RADIUS_M)
    assert model.body_mass[model.geom_bodyid[ball]] == pytest.approx(BALL_MASS_KG)


@pytest.mark.parametrize("roll_contact", ROLL_CONTACTS)
@pytest.mark.parametrize("stimp_ft", [7.0, 8.5, 10.0, 11.5, 13.0])
def test_stimpmeter_roll_matches_the_green_speed(stimp_ft, roll_contact):
    """A ball released rolling at 1.83 m/s on flat ground rolls `stimp_ft` feet, within 3 %, on
    either roll contact (each has its own calibration table)."""
    sim = PuttSimulator(flat_green(stimp_ft=stimp_ft, hole_m=(4.5, 6.5)), settings=SceneSettings(roll_contact=roll_contact))
    result = sim.release(STIMP_RELEASE_M, (0.0, STIMP_LAUNCH_SPEED_MPS))
    assert result.stop_reason is StopReason.AT_REST
    rolled_ft = np.hypot(*(result.final_position_m[:2] - STIMP_RELEASE_M)) / FOOT_M
    assert rolled_ft == pytest.approx(stimp_ft, rel=0.03)


def test_centred_ball_drops_up_to_a_real_capture_speed(short_flat_sim):
    """Holmes (1991): a real cup captures a centred ball up to about 1.63 m/s; measured 1.775."""
    assert 1.60 <= capture_speed_mps(short_flat_sim, 0.0) <= 1.85


@pytest.fixture(scope="module")
def straight_up_cup(short_flat_sim):
    """(capture speed 0.5 R off centre, widest slow line) straight up the green."""
    return capture_speed_mps(short_flat_sim, 0.5 * CUP_RADIUS_M), widest_drop_offset_m(short_flat_sim, 0.35)


@pytest.mark.parametrize("bearing", [7.0, 45.0, 77.0])
def test_the_cup_is_round(short_flat_sim, straight_up_cup, bearing):
    """From any approach bearing, on or off the rim polygon's symmetries, the capture speed half a
    radius off centre and the widest line a slow ball drops on are those straight up the green
    (measured within 10 mm/s and 0.1 mm). The centred capture speed varies more, 1.745-1.805 m/s
    over 18 bearings: its edge is a band where a ball thrown up by the far wall falls back in or
    not (RESULTS)."""
    up = straight_up_cup
    assert capture_speed_mps(short_flat_sim, 0.5 * CUP_RADIUS_M, bearing) == pytest.approx(up[0], abs=0.02)
    assert widest_drop_offset_m(short_flat_sim, 0.35, bearing) == pytest.approx(up[1], abs=0.0005)


def test_off_centre_balls_drop_only_at_lower_speeds(short_flat_sim):
    centred = capture_speed_mps(short_flat_sim, 0.0)
    half = capture_speed_mps(short_flat_sim, 0.5 * CUP_RADIUS_M)
    edge = capture_speed_mps(short_flat_sim, 0.8 * CUP_RADIUS_M)
    assert 0.0 < edge < half < centred  # 0.0: not even the slowest release drops


@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.5])
def test_capture_follows_the_chord_near_the_centre(short_flat_sim, fraction):
    """Out to half the radius the capture speed follows the chord model, 1.63 m/s (Holmes) times
    the chord's share of the diameter, sqrt(1 - (b/R)^2), within 10 % (measured +8.9, +3.3, -0.5 %)."""
    chord = 1.63 * np.sqrt(1.0 - fraction**2)
    assert capture_speed_mps(short_flat_sim, fraction * CUP_RADIUS_M) == pytest.approx(chord, rel=0.10)


def test_a_slow_ball_drops_on_any_line_inside_the_rim(short_flat_sim):
    """A ball at walking pace (0.35 m/s) drops whenever its centre passes inside the 54 mm rim, less
    the last millimetre where it rides the edge (measured 53.2 mm)."""
    assert widest_drop_offset_m(short_flat_sim, 0.35) >= 0.052
    assert arrive_at_cup(short_flat_sim, 0.35, 0.9 * CUP_RADIUS_M).holed


@pytest.mark.parametrize("cell_m", [0.05, 0.1])
def test_a_coarse_grid_keeps_the_regulation_cup(cell_m):
    """The cup does not depend on the heightfield's cell: at 5 and 10 cm (measured 1.765 and 1.745 m/s
    centred, and the widest slow line 53.2 mm at both)."""
    sim = PuttSimulator(flat_green(), settings=SceneSettings(cell_m=cell_m))
    assert 1.60 <= capture_speed_mps(sim, 0.0) <= 1.85
    assert arrive_at_cup(sim, 0.35, 0.9 * CUP_RADIUS_M).holed
    assert not arrive_at_cup(sim, 2.5, 0.0).holed


@pytest.mark.parametrize("speed_mps", [2.0, 3.0])
@pytest.mark.parametrize("offset_m", [0.0, 0.5 * CUP_RADIUS_M])
def test_fast_ball_skips_or_lips_out(short_flat_sim, offset_m, speed_mps):
    """Above the capture speed (and the fuzzy band above it, up to 1.83 m/s) no ball drops."""
    result = arrive_at_cup(short_flat_sim, speed_mps, offset_m)
    assert not result.holed
    assert result.final_position_m[1] > short_flat_sim.green.hole_m[1] + CUP_RADIUS_M


@pytest.mark.parametrize("fraction, speed_mps", [(0.8, 0.8), (0.8, 1.2), (0.9, 1.0)])
def test_a_lip_out_rides_the_rim(short_flat_sim, fraction, speed_mps):
    """A ball that catches the side of the rim above its capture speed rolls round the edge and
    out, turned towards the cup, its centre rising less than a millimetre (measured 0.1-0.4 mm);
    only a ball that meets the far wall is thrown up."""
    result = arrive_at_cup(short_flat_sim, speed_mps, fraction * CUP_RADIUS_M)
    assert not result.holed
    assert result.ball_positions_m[:, 2].max() - (short_flat_sim.scene.rim_height_m + BALL_RADIUS_M) < 0.001
    assert result.final_position_m[0] < short_flat_sim.green.hole_m[0] + fraction * CUP_RADIUS_M - 0.005


def test_the_capture_references_by_hand():
    """Penner's centred free fall (2R - r) sqrt(g / 2r) = 0.086665 m x 15.163 /s = 1.314 m/s; the chord
    model is Holmes's 1.63 m/s at the centre and 1.63 x 0.6 at b = 0.8 R; a ball slower than
    (2R - r) sqrt(g / 2r) meets the far edge below its centre and is not thrown."""
    assert free_fall_capture_mps(0.0) == pytest.approx(1.3141, abs=1e-4)
    assert chord_capture_mps(0.0) == 1.63 and chord_capture_mps(0.8 * CUP_RADIUS_M) == pytest.approx(0.978)
    assert np.isnan(free_fall_capture_mps(0.7 * CUP_RADIUS_M))
    assert back_edge_throw_m(1.3) == 0.0 < back_edge_throw_m(2.5)


def test_ball_in_the_cup_stays_there(short_flat_sim):
    sim = short_flat_sim
    assert arrive_at_cup(sim, 0.6, 0.0).holed
    mujoco.mj_step(sim.model, sim.data, 2000)  # the putt stops at the drop; step on for 2 s
    ball = sim.data.qpos[sim.scene.ball_qpos][:3]
    assert np.hypot(*(ball[:2] - np.asarray(sim.green.hole_m))) < CUP_RADIUS_M
    assert ball[2] < sim.scene.rim_height_m - 0.05


@pytest.mark.parametrize("roll_contact, worst_drift_m", [("hfield", 0.020), ("tangent_plane", 0.001)])
def test_straight_rolls_on_flat_green_barely_drift(roll_contact, worst_drift_m):
    """Edge contacts between hfield prisms push a rolling ball sideways: keep it <= 20 mm over 3 m
    (the crossed twin halves it). The tangent plane has no edges: under 1 mm (0.0 measured)."""
    sim = PuttSimulator(flat_green(size_m=(8.0, 8.0), start_m=(4.0, 4.0), hole_m=(7.5, 7.5)),
                        settings=SceneSettings(roll_contact=roll_contact))
    drifts, rolls = zip(*(straight_roll_drift_m(sim, b) for b in np.arange(16) * 22.5))
    assert max(abs(d) for d in drifts) <= worst_drift_m
    assert np.ptp(rolls) < 0.03 * np.mean(rolls)


def test_launch_speed_is_linear_in_the_swing_command(short_flat_sim):
    swings = np.linspace(0.2, 4.0, 9)
    speeds = np.array([short_flat_sim.putt(w, 90.0).launch_speed_mps for w in swings])
    assert np.all(np.diff(speeds) > 0)
    slope, intercept = np.polyfit(swings, speeds, 1)
    residual = speeds - (slope * swings + intercept)
    r_squared = 1 - residual @ residual / np.sum((speeds - speeds.mean()) ** 2)
    assert r_squared >= 0.999


@pytest.mark.parametrize("direction_deg", [-150.0, -30.0, 0.0, 45.0, 90.0, 123.07, 179.0])
def test_launch_direction_follows_the_direction_motor(wide_flat_sim, direction_deg):
    result = wide_flat_sim.putt(1.0, direction_deg)
    error = wrap_deg(result.launch_direction_deg - direction_deg)
    assert abs(error) <= 0.05


# ---- the strike, the skid and the roll against their closed forms --------------------------------

STRIP = dict(size_m=(1.0, 20.0), start_m=(0.5, 1.0), hole_m=(0.5, 19.0))  # the cup out of the way
HOP_SWINGS_RADPS = (1.0, 1.5, 2.0, 3.0, 4.0)


@pytest.fixture(scope="module")
def strip_sim():
    return PuttSimulator(flat_green(**STRIP))


@pytest.fixture(scope="module")
def struck(strip_sim):
    """The roll after the stroke at each of HOP_SWINGS_RADPS (probes.watch_roll)."""
    return {w: watch_roll(strip_sim, swing_radps=w) for w in HOP_SWINGS_RADPS}


def test_the_head_strikes_as_a_free_body_with_the_faces_restitution(strip_sim, struck):
    """Ball over head speed is (1 + e) / (1 + m/M) for the head's effective mass M at the face and the
    contact's e = 0.80 (1.603), within 1 %; 1.55-1.75 at every swing. (At 0.5 rad/s and below the
    green's friction over the 1 ms contact takes a further 1-2 % of the slow ball's speed.)"""
    assert strike_restitution(strip_sim.model) == pytest.approx(0.80, abs=0.01)
    assert 0.33 <= strike_effective_mass_kg(strip_sim) <= 0.37  # a putter head's mass
    expected = free_head_launch_ratio(strip_sim)
    for watched in struck.values():
        assert watched["launch_mps"] / watched["head_speed_mps"] == pytest.approx(expected, rel=0.01)
    for swing in (0.2, 5.0):
        result = strip_sim.putt(swing, 90.0)
        assert 1.55 <= result.launch_speed_mps / result.head_speed_mps <= 1.75
        assert result.head_speed_mps == pytest.approx(swing * 0.8, rel=0.01)  # the face, 0.8 m below the hinge


@pytest.mark.parametrize("swing_radps", [1.0, 2.5, 3.3, 4.0])
def test_launch_grows_smoothly_with_the_swing_at_a_fine_scale(strip_sim, swing_radps):
    """Swings 0.1 % apart launch the ball at speeds that rise at the coarse fit's slope (1.27 m/s per
    rad/s), within 25 % (measured 1.19-1.27): each contact starts at the start of a strike step. With
    the contact left to begin anywhere on the step grid, these slopes ranged from -28 to +26."""
    slopes = fine_launch_slopes(strip_sim, around_radps=swing_radps, bearing=90.0)
    assert slopes.min() > 0.75 * 1.27 and slopes.max() < 1.25 * 1.27, (slopes.min(), slopes.max())


def test_a_struck_ball_hops_at_most_two_millimetres(struck):
    """Real putts hop a millimetre or two at most; measured up to 1.2 mm at 4 rad/s."""
    for swing, watched in struck.items():
        assert watched["rise_m"].max() <= 0.002, swing


def test_the_skid_is_a_sliding_sphere_s(struck):
    """A ball struck without spin slides with the friction mu_s = 0.4 on the green until its spin has
    caught up (measured 0.3995-0.4000: Coulomb's law on the normal impulse it got, since the strike
    launches it upward by 1.4-1.7 degrees and it presses on the green with less than its weight until it
    lands), and then rolls at (5 + 2 s) / 7 of its launch speed (s: its spin omega r / v at launch)."""
    for swing, watched in struck.items():
        skid, speeds = watched["skidding"], watched["speed_mps"]
        assert skid[0] and not skid[-1], swing
        assert watched["vertical_mps"][0] > 0.0, swing  # launched upward
        assert skid_friction(watched)["friction"] == pytest.approx(0.4, rel=0.01), swing
        end = int(np.argmin(skid))  # the first sample rolling
        spin = watched["spin_ratio"][0]
        assert speeds[end] == pytest.approx((5 + 2 * spin) / 7 * speeds[0], rel=0.01), swing


@pytest.mark.parametrize("stimp_ft", [7.0, 10.0, 13.0])
def test_a_steady_roll_does_not_slip(stimp_ft):
    """omega r / v within 0.5 % of 1 over a stimpmeter roll, once it has slowed by a fifth
    (measured 0.2-0.4 % above 1: the contact point lies inside the ball by half its 0.1-0.2 mm sink)."""
    sim = PuttSimulator(flat_green(stimp_ft=stimp_ft, **STRIP))
    watched = watch_roll(sim, release_mps=STIMP_LAUNCH_SPEED_MPS, min_speed_mps=0.2)
    steady = watched["spin_ratio"][watched["speed_mps"] < 0.8 * STIMP_LAUNCH_SPEED_MPS]
    assert not watched["skidding"].any()
    assert abs(steady.mean() - 1.0) <= 0.005


@pytest.mark.parametrize("slope", [0.01, 0.03])
def test_rolls_up_and_down_an_incline_as_a_rolling_sphere(slope):
    """5/7 g (sin a +- mu cos a) up and down, with mu from the flat's stimp deceleration, within 1 %."""
    up, down = incline_rolls_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS)
    expected = rolling_sphere_rolls_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS, flat_decel_mps2=stimp_decel_mps2(10.0))
    assert up == pytest.approx(expected[0], rel=0.01)
    assert down == pytest.approx(expected[1], rel=0.01)


def test_the_two_way_stimp_on_a_slope_reads_the_flat_stimp():
    """The USGA's reading on a slope, 2 up down / (up + down), is the green's stimp, within 1 %."""
    up, down = incline_rolls_m(0.02, speed_mps=STIMP_LAUNCH_SPEED_MPS)
    assert 2 * up * down / (up + down) / FOOT_M == pytest.approx(10.0, rel=0.01)


@pytest.mark.parametrize("slope, stimp_ft", [(0.01, 10.0), (0.02, 10.0), (0.03, 10.0), (0.03, 7.0), (0.03, 13.0)])
def test_breaks_across_a_side_slope_as_a_rolling_sphere(slope, stimp_ft):
    """Released in pure roll at 1.83 m/s level across a plane of `slope`, the ball stops where the
    point-mass rolling sphere's integration stops, its break downhill and its roll along the
    release each within 1 % (measured within 0.45 % and 0.03 %); mu from the flat's stimp
    deceleration, as for the inclines."""
    result = side_slope_roll(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS, stimp_ft=stimp_ft)
    assert result.stop_reason is StopReason.AT_REST
    along, downhill = (result.final_position_m[:2] - SIDE_SLOPE_RELEASE_M) * (1.0, -1.0)
    expected = rolling_sphere_side_roll_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS,
                                          flat_decel_mps2=stimp_decel_mps2(stimp_ft))
    assert downhill == pytest.approx(expected[1], rel=0.01)
    assert along == pytest.approx(expected[0], rel=0.01)


def test_the_side_slope_reference_by_hand():
    """On the flat the integration is the straight stimp roll, v^2 / 2a; across a slope it breaks
    downhill, more on a steeper slope, and a point on its path is where the path's time puts it."""
    flat = rolling_sphere_side_roll_m(0.0, speed_mps=STIMP_LAUNCH_SPEED_MPS, flat_decel_mps2=stimp_decel_mps2(10.0))
    assert flat[0] == pytest.approx(10.0 * FOOT_M, rel=1e-6) and flat[1] == 0.0
    breaks = [rolling_sphere_side_roll_m(s, speed_mps=1.0, flat_decel_mps2=0.5)[1] for s in (0.01, 0.02)]
    assert 0.0 < breaks[0] < breaks[1]
    on_path = rolling_sphere_side_roll_m(0.0, speed_mps=1.0, flat_decel_mps2=0.5, times_s=[1.0, 5.0])
    np.testing.assert_allclose(on_path, [[0.75, 0.0], [1.0, 0.0]], atol=1e-6)  # v t - a t^2 / 2, then the stop
