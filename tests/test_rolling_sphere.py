"""The rolling sphere away from the cup (putter/world/rolling_sphere.py): hand-worked substeps, the C kernel
bit for bit against the Python twin, and no MuJoCo steps where it rolls."""

import dataclasses
import math

import numpy as np
import pytest

from conftest import flat_green
from controllers.conventions import bearing_deg
from putter.lab.experiments.runs import random_green_for
from putter.world import plane_roll, rolling_sphere
from putter.world.greens import load_green, resolve_green
from putter.world.probes import sloped_green, watch_roll
from putter.world.rolling_sphere import Mode
from putter.world.sim import PuttSimulator, StopReason

needs_kernel = pytest.mark.skipif(plane_roll.KERNEL is None, reason="putter.world._plane_roll was not built")
G, R, MU = 9.81, 0.021335, 0.4


def _params(resistance=0.08):
    return plane_roll.SphereParams(gravity=G, radius=R, skid_mu=MU, roll_resistance=resistance)


def _flat(x, y):
    return 0.0, 0.0, 0.0


def _ball(v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0), z=R):
    return [1.0, 2.0, z, 1.0, 0.0, 0.0, 0.0, *v, *w]


def test_a_skid_substep_is_coulomb_friction_on_a_sliding_sphere():
    """On the flat, a ball sliding at 1 m/s without spin: v loses mu g dt, and w gains 5/2 mu g dt / r
    about the axis it rolls on (I = 2/5 m r^2)."""
    dt, b = 0.0005, _ball(v=(1.0, 0.0, 0.0))
    assert rolling_sphere.substep(_flat, _params(), b, Mode.SKID, dt) is Mode.SKID
    assert b[rolling_sphere.VX] == pytest.approx(1.0 - MU * G * dt, rel=1e-12)
    assert b[rolling_sphere.WY] == pytest.approx(2.5 * MU * G * dt / R, rel=1e-12)
    assert b[rolling_sphere.PX] == pytest.approx(1.0 + dt - 0.5 * MU * G * dt * dt, rel=1e-12)


def test_a_skid_ends_rolling_at_five_sevenths_of_its_speed():
    """A sphere launched sliding without spin rolls from 5/7 of its speed on, after (2/7) v0 / (mu g)."""
    b, mode, t = _ball(v=(2.0, 0.0, 0.0)), Mode.SKID, 0.0
    while mode is Mode.SKID:
        mode = rolling_sphere.substep(_flat, _params(resistance=0.0), b, mode, 0.0005)
        t += 0.0005
    assert mode is Mode.ROLL
    assert b[rolling_sphere.VX] == pytest.approx(5 / 7 * 2.0, rel=1e-9)
    assert b[rolling_sphere.WY] * R == pytest.approx(b[rolling_sphere.VX], rel=1e-12)  # rolling: w r = v
    assert t == pytest.approx(2 / 7 * 2.0 / (MU * G), abs=0.0005)


def test_a_landing_takes_mu_of_the_normal_impulse_off_the_slip():
    """Coming down at 0.1 m/s while sliding at 1 m/s: the normal speed is lost, and the slip loses
    mu x 0.1 m/s of the ball's speed; the ball skids on."""
    b = _ball(v=(1.0, 0.0, -0.1), z=R + 1e-6)
    mode = rolling_sphere.substep(_flat, _params(), b, Mode.FLIGHT, 1e-4)
    assert mode is Mode.SKID
    vz_landing = -0.1 - G * 1e-4
    assert b[rolling_sphere.VZ] == 0.0 and b[rolling_sphere.PZ] == R
    assert b[rolling_sphere.VX] == pytest.approx(1.0 + MU * vz_landing, rel=1e-12)
    assert b[rolling_sphere.WY] == pytest.approx(-2.5 * MU * vz_landing / R, rel=1e-12)


def test_a_rolling_ball_brakes_at_five_sevenths_of_its_resistance_and_stops():
    """v' = -5/7 (mu_r / r) g on the flat; it stops, and stays."""
    dt, resistance, b = 0.0005, 0.08, _ball(v=(0.3, 0.0, 0.0), w=(0.0, 0.3 / R, 0.0))
    rolling_sphere.substep(_flat, _params(resistance), b, Mode.ROLL, dt)
    assert b[rolling_sphere.VX] == pytest.approx(0.3 - 5 / 7 * resistance * G * dt, rel=1e-12)
    for _ in range(2000):
        rolling_sphere.substep(_flat, _params(resistance), b, Mode.ROLL, dt)
    assert b[rolling_sphere.VX] == 0.0 and b[rolling_sphere.PX] == pytest.approx(1.0 + 0.09 / (2 * 5 / 7 * resistance * G),
                                                                                 abs=1e-3)


@pytest.mark.parametrize("slope, holds", [(0.05, True), (0.12, False)])
def test_a_ball_at_rest_holds_on_slopes_below_its_resistance(slope, holds):
    """A ball stopped on a slope stays while tan(slope) <= mu_r / r (8 % at stimp 10), else rolls down."""

    def incline(x, y):
        return slope * y, 0.0, slope

    b = _ball()
    b[rolling_sphere.PZ] = 2.0 * slope + R * math.sqrt(1 + slope * slope)
    for _ in range(200):
        rolling_sphere.substep(incline, _params(resistance=0.08), b, Mode.ROLL, 0.0005)
    if holds:
        assert b[rolling_sphere.PY] == 2.0
    else:  # down the slope at 5/7 g (sin a - mu_r / r cos a) for 0.1 s; y is cos a of the way along it
        cos = 1 / math.sqrt(1 + slope * slope)
        assert b[rolling_sphere.VY] == pytest.approx(-5 / 7 * G * (slope * cos - 0.08 * cos) * cos * 0.1, rel=1e-9)


def _assert_same(a, b):
    for field in dataclasses.fields(a):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape and x.tobytes() == y.tobytes(), field.name
        else:
            assert x == y or (x != x and y != y), field.name


@needs_kernel
@pytest.mark.parametrize("green_name, swings", [
    ("random_41", (1.0, 1.6, 2.2, 3.5)),  # a hill: rests short, long, and off the far edge
    ("two_hills_curved", (1.2, 1.8, 3.0)),  # a curved outline: the on-green mask
    ("short_flat", (1.05, 1.1, 2.5)),  # holed, and through the cup zone and out again
])
def test_the_kernel_is_bit_identical_to_the_python_twin(green_name, swings):
    green = {"random_41": lambda: random_green_for(41), "short_flat": flat_green,
             "two_hills_curved": lambda: load_green(resolve_green("two_hills_curved"))}[green_name]()
    compiled = PuttSimulator(green, result_cache_size=0)
    python = PuttSimulator(green, result_cache_size=0, compiled_roll=False, sample_capacity=8)
    reasons = set()
    for swing in swings:
        for offset_deg in (-3.0, 0.0, 3.0):
            command = (swing, bearing_deg(np.subtract(green.hole_m, green.start_m)) + offset_deg)
            a, b = compiled.putt(*command), python.putt(*command)
            _assert_same(a, b)
            reasons.add(a.stop_reason)
    assert len(reasons) >= 2


def test_away_from_the_cup_nothing_steps_mujoco_and_the_arm_holds(short_flat_sim):
    result = short_flat_sim.putt(2.0, 0.0)  # across the green, far from the hole
    counts = result.step_counts
    assert counts["stroke"] > 0 and counts["strike"] > 0
    assert counts["plane"] == counts["skid"] == counts["roll"] == 0
    after = result.times_s > result.times_s[0] + 0.5  # long after the strike
    assert after.sum() > 50
    assert np.ptp(result.arm_positions_m[after], axis=0).max() == 0.0
    assert result.stop_reason in (StopReason.AT_REST, StopReason.OFF_GREEN)


def test_a_struck_ball_flies_skids_and_rolls_as_a_sphere(short_flat_sim):
    """The strike launches the ball slightly upward: it flies for a few milliseconds, skids, and rolls
    from (5 + 2 s) / 7 of its speed on landing (s its spin ratio then), less what its landing took."""
    watched = watch_roll(short_flat_sim, swing_radps=2.0, bearing=0.0, window_s=1.0)
    skid, v = watched["skidding"], watched["speed_mps"]
    end = int(np.argmin(skid))
    assert skid[0] and 0.1 < watched["times_s"][end] < 0.25
    assert 0.70 < v[end] / v[0] < 5 / 7 + 0.002
    assert abs(watched["spin_ratio"][end + 1:].mean() - 1.0) < 1e-6
    assert watched["rise_m"].max() < 0.5e-3


def test_the_sphere_holds_a_ball_at_rest_on_a_slope_below_the_limit():
    sim = PuttSimulator(sloped_green(0.03))
    result = sim.release((1.5, 2.0), (0.0, 0.2))  # uphill, it stops, and stays
    assert result.stop_reason is StopReason.AT_REST
    assert np.ptp(result.ball_positions_m[-20:, 1]) == 0.0
