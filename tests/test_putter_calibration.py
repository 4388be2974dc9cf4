"""The putter's calibration (putter.lab.putter_calibration): the bundled `tuned` preset holds what the
simulator measures, and it is physically the flat green's."""

import numpy as np
import pytest

from controllers.conventions import stimp_decel_mps2
from controllers.presets import load_preset
from putter.lab.putter_calibration import CALIBRATION_SWINGS_RADPS, calibrate_putter
from putter.lab.training import make_agent, make_env
from tests.conftest import flat_green


@pytest.fixture(scope="module")
def calibration():
    preset = load_preset("tuned")
    return calibrate_putter(preset.planner, aim_past_hole_m=preset.strength.aim_past_hole_m)


def test_the_tuned_preset_holds_the_simulator_s_calibration(calibration):
    """What scripts/calibrate_putter.py prints is what tuned.toml says: rerun it when the putter, the
    strike or the stimp calibration changes. The swings, skids and speeds agree within 0.1 %, the
    bearing offsets (physically 0; 1e-5 to 4e-4 deg, as MuJoCo 4.0.1 and 4.1.0 round) within 0.01 deg."""
    preset = load_preset("tuned")
    stored, measured = np.array(preset.planner.putter_launches), np.array(calibration.launches)
    np.testing.assert_allclose(stored[:, [0, 1, 3]], measured[:, [0, 1, 3]], rtol=1e-3)
    np.testing.assert_allclose(stored[:, [2, 4]], measured[:, [2, 4]], atol=0.01)
    assert (preset.strength.anfis.prior_slope, preset.strength.anfis.prior_intercept) == pytest.approx(
        calibration.prior, abs=1e-3)


def test_the_calibration_is_the_flat_green_s_physics(calibration):
    """On the flat green (stimp 10) a launch rolls its skid plus v² / 2c, c the stimp's 0.549 m/s²:
    the launches' flat rolls are the measured roll per swing² (0.86 m) within 3 %; the launch speed
    is proportional to the swing (the strike's restitution, 0.92 m/s per rad/s within 2 %), and the
    skid keeps the yaw's bearing within 0.01°."""
    c = stimp_decel_mps2(10.0)
    launches = np.array(calibration.launches)
    swings, skid, skid_offset, speed, velocity_offset = launches.T
    assert list(swings) == list(CALIBRATION_SWINGS_RADPS)
    np.testing.assert_allclose(skid + speed**2 / (2 * c), calibration.roll_per_swing2_m * swings**2, rtol=0.03)
    assert calibration.roll_per_swing2_m == pytest.approx(0.862, abs=0.01)
    np.testing.assert_allclose(speed / swings, np.mean(speed / swings), rtol=0.02)
    assert np.all(np.abs(skid_offset) < 0.01) and np.all(np.abs(velocity_offset) < 0.01)


def test_a_fresh_tuned_agent_holes_a_flat_green_s_first_putt():
    """Calibrated, the first putt on a flat green is planned on it (the guess from the states is flat)
    and drops; the flat-green line of the strength prior alone also reaches past the hole."""
    preset = load_preset("tuned")
    for start, hole, stimp in (((2.5, 1.0), (2.0, 4.5), 10.0), ((1.5, 1.0), (3.5, 5.5), 8.0)):
        env = make_env(flat_green(start_m=start, hole_m=hole, stimp_ft=stimp), preset, max_putts=1)
        agent = make_agent(preset, env.simulator, 0)
        decisions = agent.act(env.reset().observation["states"])
        assert env.simulator.putt(decisions["strength"].command, decisions["direction"].command).holed
    slope, intercept = preset.strength.anfis.prior_slope, preset.strength.anfis.prior_intercept
    simulator = make_env(flat_green(start_m=(2.5, 1.0), hole_m=(2.0, 4.5), stimp_ft=10.0), preset,
                         max_putts=1).simulator
    length_m = float(np.hypot(0.5, 3.5))
    hole_bearing_deg = float(np.degrees(np.arctan2(3.5, -0.5)))
    result = simulator.putt(slope * length_m + intercept, hole_bearing_deg + 20.0)  # beside the hole
    rolled_m = float(np.hypot(*(result.final_position_m[:2] - np.array([2.5, 1.0]))))
    assert rolled_m == pytest.approx(length_m + preset.strength.aim_past_hole_m, rel=0.05)
