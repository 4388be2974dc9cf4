"""The compiled tangent-plane roll with MuJoCo's plane physics (putter/world/_plane_roll.c, roll_plane) against
the Python loop it replaces."""

import ctypes
import dataclasses

import numpy as np
import pytest

from controllers.conventions import bearing_deg
from conftest import flat_green
from putter.world import plane_roll
from putter.lab.experiments.runs import random_green_for
from putter.world.greens import load_green, resolve_green
from putter.world.scene import SceneSettings
from putter.world.sim import PuttSimulator, SimulationError, StopReason

needs_kernel = pytest.mark.skipif(plane_roll.KERNEL is None, reason="putter.world._plane_roll was not built")
MUJOCO_PLANE = SceneSettings(plane_physics="mujoco")


@pytest.fixture(scope="module")
def short_flat_sim():
    return PuttSimulator(flat_green(), settings=MUJOCO_PLANE)


def _bearing_deg(green) -> float:
    return bearing_deg(np.subtract(green.hole_m, green.start_m))


def _assert_same(compiled, python):
    for field in dataclasses.fields(compiled):
        a, b = getattr(compiled, field.name), getattr(python, field.name)
        if isinstance(a, np.ndarray):
            assert a.shape == b.shape and a.tobytes() == b.tobytes(), field.name  # bit for bit
        else:
            assert a == b, field.name


def test_the_kernel_is_built():
    """`pip install -e .` compiles it (setup.py); without it every putt rolls in Python."""
    assert plane_roll.KERNEL is not None


@needs_kernel
@pytest.mark.parametrize("green_name, swings", [
    ("random_41", (1.0, 1.6, 2.2, 3.5)),  # a hill: rests short, long, and off the far edge
    ("two_hills_curved", (1.2, 1.8, 3.0)),  # a curved outline: the on-green mask
])
def test_compiled_roll_is_bit_identical_to_the_python_loop(green_name, swings):
    green = random_green_for(41) if green_name == "random_41" else load_green(resolve_green(green_name))
    compiled = PuttSimulator(green, result_cache_size=0, settings=MUJOCO_PLANE)
    python = PuttSimulator(green, result_cache_size=0, compiled_roll=False, settings=MUJOCO_PLANE)
    assert compiled.roll.compiled and not python.roll.compiled
    reasons = set()
    for swing in swings:
        for offset_deg in (-3.0, 0.0, 3.0):
            command = (swing, _bearing_deg(green) + offset_deg)
            a, b = compiled.putt(*command), python.putt(*command)
            _assert_same(a, b)
            assert a.step_counts["plane"] > 0
            reasons.add(a.stop_reason)
    assert {StopReason.AT_REST, StopReason.OFF_GREEN} <= reasons


@needs_kernel
def test_the_kernel_steps_the_skid_and_the_roll_away_from_the_cup(short_flat_sim, monkeypatch):
    """Away from the cup zone no sample is stepped in Python: the skid's samples run in the kernel too,
    one at a time, with the skid's steps and timestep."""
    from putter.world.roll import Roll

    python_samples, step_sample = [], Roll.step_sample

    def counted(roll, steps):
        python_samples.append(roll._clear_of_the_cup_zone())  # a sample the Python loop steps: where?
        step_sample(roll, steps)

    monkeypatch.setattr(Roll, "step_sample", counted)
    result = short_flat_sim.putt(2.0, 0.0)  # across the green, far from the hole
    assert result.step_counts["skid"] > 0 and result.step_counts["plane"] > 0
    assert result.step_counts["skid"] % short_flat_sim.roll.skid_steps == 0
    assert not any(python_samples)
    assert result.step_counts["skid"] * short_flat_sim.scene.skid_timestep_s > 0.05  # a skid of a tenth of a second


@needs_kernel
def test_a_holed_putt_crosses_the_cup_zone_the_same_way(short_flat_sim):
    python = PuttSimulator(short_flat_sim.green, compiled_roll=False, settings=MUJOCO_PLANE)
    a, b = short_flat_sim.putt(1.1, 90.0), python.putt(1.1, 90.0)
    assert a.stop_reason is StopReason.HOLED
    assert a.step_counts["plane"] > 0 and a.step_counts["roll"] > 0  # the plane, then the cup on the heightfield
    _assert_same(a, b)


@pytest.mark.parametrize("compiled", [pytest.param(True, marks=needs_kernel), False])
def test_full_sample_arrays_grow_and_lose_nothing(short_flat_sim, compiled):
    """The kernel stops when the samples' arrays are full, and the Python loop's take() finds
    them full; they grow and the roll goes on."""
    command = (1.6, 92.0)
    expected = short_flat_sim.putt(*command)
    result = PuttSimulator(short_flat_sim.green, compiled_roll=compiled, sample_capacity=8,
                           settings=MUJOCO_PLANE).putt(*command)
    assert len(result.times_s) > 8 * 16
    _assert_same(result, expected)


@needs_kernel
def test_a_warning_in_the_kernel_raises_the_simulation_error(monkeypatch):
    stops = []
    run = plane_roll.CompiledPlaneRoll.run
    monkeypatch.setattr(plane_roll.CompiledPlaneRoll, "run",
                        lambda self, *args, **kwargs: stops.append(run(self, *args, **kwargs)) or stops[-1])
    sim = PuttSimulator(flat_green(), settings=MUJOCO_PLANE)
    sim.model.opt.gravity[:] = [0.0, 0.0, -1e12]  # the ball's acceleration overflows on the plane
    with pytest.raises(SimulationError, match="diverged"):
        sim.release((1.0, 5.0), (0.0, 0.3))  # far from the hole: on the plane, in the kernel
    assert stops[-1][0] is plane_roll.Stop.WARNED
    assert sim.scene.model.geom_contype[sim.scene.plane_geom] == 0  # switched back to the heightfield


@needs_kernel
def test_a_kernel_built_from_other_structs_is_refused(monkeypatch):
    class LongerParams(ctypes.Structure):
        _fields_ = [*plane_roll._Params._fields_, ("extra", ctypes.c_double)]
    monkeypatch.setattr(plane_roll, "_Params", LongerParams)
    with pytest.raises(ImportError, match="rebuild it with pip install -e ."):
        plane_roll._load()
