"""The tangent plane the roll touches away from the cup (putter.world.contact_plane, putter.world.sim)."""

import math

import numpy as np
import pytest

from controllers.conventions import bearing_deg
from putter.world.contact_plane import TangentPlane
from putter.world.scene import SceneSettings
from putter.world.sim import PuttSimulator
from tests.conftest import flat_green


def quat_rotate(q, v):
    w, u = q[0], np.asarray(q[1:])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_surface_and_placement_on_a_tilted_plane_hand_worked():
    """h = 0.02 x + 0.01 y + 0.5: bilinear interpolation is exact, and the plane's +z turns onto
    n = (-0.02, -0.01, 1) / sqrt(1.0005)."""
    x_m, y_m = np.linspace(0.0, 2.0, 21), np.linspace(0.0, 3.0, 31)
    heights = 0.02 * x_m[None, :] + 0.01 * y_m[:, None] + 0.5
    plane = TangentPlane(heights, x_m, y_m)
    assert plane.surface(1.234, 2.345) == pytest.approx((0.02 * 1.234 + 0.01 * 2.345 + 0.5, 0.02, 0.01))
    position, quat = np.zeros(3), np.zeros(4)
    plane.place(position, quat, 1.234, 2.345)
    assert position == pytest.approx([1.234, 2.345, 0.02 * 1.234 + 0.01 * 2.345 + 0.5])
    assert np.linalg.norm(quat) == pytest.approx(1.0)
    assert quat_rotate(quat, np.array([0.0, 0.0, 1.0])) == pytest.approx(np.array([-0.02, -0.01, 1.0]) / math.sqrt(1.0005))


def test_surface_follows_a_curved_green_between_vertices():
    """On h = 0.1 x^2 (cells of 1 cm), height and slope between vertices are within a cell's error."""
    x_m, y_m = np.linspace(0.0, 1.0, 101), np.linspace(0.0, 1.0, 101)
    plane = TangentPlane(np.broadcast_to(0.1 * x_m[None, :] ** 2, (101, 101)).copy(), x_m, y_m)
    height, slope_x, slope_y = plane.surface(0.503, 0.5)
    assert height == pytest.approx(0.1 * 0.503**2, abs=1e-5)
    assert slope_x == pytest.approx(0.2 * 0.503, abs=1e-4)
    assert slope_y == pytest.approx(0.0, abs=1e-12)


def test_the_roll_uses_the_plane_away_from_the_cup_and_the_heightfield_near_it():
    sim = PuttSimulator(flat_green(), settings=SceneSettings(plane_physics="mujoco"))
    assert sim.scene.plane is not None  # the default roll contact
    hx, hy = sim.green.hole_m
    far = sim.release((hx + 1.0, hy - 0.5), (0.0, 1.2))
    beside = sim.release((hx + 0.06, hy - 0.5), (0.0, 1.2))  # through the cup zone, clear of the rim
    assert far.step_counts["roll"] == 0 and far.step_counts["plane"] > 0
    assert beside.step_counts["roll"] > 0 and beside.step_counts["plane"] > 0
    # Crossing into the heightfield and out again barely turns the ball (0.3 mm), and brakes it by
    # 0.5 % of the roll at most: at the same friction the heightfield rolls ~1 % less far than the
    # plane (each contact has its own stimp table), and the plane's softer contact (its 10 ms steps
    # make MuJoCo stretch the time constant to 20 ms) sets the ball ~0.1 mm deeper. Here the ball
    # rolls 2 mm less far.
    roll_m = far.final_position_m[1] - (hy - 0.5)
    assert beside.final_position_m[0] == pytest.approx(hx + 0.06, abs=1e-3)
    assert beside.final_position_m[1] - (hy - 0.5) == pytest.approx(roll_m, rel=0.005)


def test_plane_steps_are_close_to_a_fine_reference_on_a_hill():
    """A 3.9 m putt over single_hill's hill, stepped as the scene does (RK4, 10 ms), rests within
    5 cm of the same roll stepped at 0.25 ms (measured: 1.1 cm)."""
    from putter.world.greens import load_green, resolve_green

    green = load_green(resolve_green("single_hill"))
    bearing = bearing_deg(np.subtract(green.hole_m, green.start_m))
    fine = SceneSettings(plane_physics="mujoco", plane_integrator="RK4", plane_timestep_s=0.00025)
    ends = [PuttSimulator(green, settings=settings).putt(2.35, bearing).final_position_m
            for settings in (SceneSettings(plane_physics="mujoco"), fine)]
    assert np.hypot(*(ends[1][:2] - green.start_m)) > 3.5
    assert np.hypot(*(ends[0] - ends[1])[:2]) < 0.05


def test_unknown_roll_contact_is_refused():
    with pytest.raises(ValueError, match="roll_contact"):
        SceneSettings(roll_contact="mesh")


def test_the_skid_steps_with_its_own_integrator_when_given():
    """The skid steps with the plane's integrator unless `skid_integrator` names another (the
    roll's settings can then differ from the skid's, which needs RK4: docs/RESULTS.md)."""
    import mujoco

    green = flat_green()
    integrators = {}
    for skid in (None, "RK4"):
        sim = PuttSimulator(green, settings=SceneSettings(plane_integrator="implicitfast", plane_timestep_s=0.002,
                                                          skid_integrator=skid))
        sim.scene.enter(sim.model, "skid")
        integrators[skid] = sim.model.opt.integrator
        sim.scene.enter(sim.model, "plane")
        assert sim.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert integrators == {None: mujoco.mjtIntegrator.mjINT_IMPLICITFAST, "RK4": mujoco.mjtIntegrator.mjINT_RK4}
