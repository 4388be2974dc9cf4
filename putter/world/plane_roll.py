"""The driver of the roll and the skid on the tangent plane in C (putter/world/_plane_roll.c), for
putter.world.roll.Roll.

Away from the cup, a putt's time is its skid and its roll on the tangent plane: one RK4 step per
10 ms sample rolling, twenty at the skid timestep skidding, each with the plane placed before it,
a trajectory sample and the stop checks after it. In Python that loop costs as much again as
MuJoCo's steps. The C kernel runs the same loop, bit for bit: rolling, for as many samples as the
ball stays clear of the cup zone; skidding, one sample at a time, as the skid's end is read from
MuJoCo's contacts in Python (Roll.slipping). It hands back why it stopped; the Python loop
(putter.world.roll) takes the samples near the cup and the heightfield roll, and all of them where
the kernel was not built. With the rolling sphere (putter/world/rolling_sphere.py) the kernel's
roll_sphere runs that module's substeps instead of mj_step, skid and roll alike, bit for bit.

`pip install -e .` builds the kernel (setup.py, optional: without a C compiler the install goes
on, `KERNEL` is None, and the simulator rolls in Python: the same results, more slowly). Limits: the plane's grids, the green's mask and the hole are handed over when the
simulator is built; an mju_error inside the kernel's mj_step ends the process, where the
bindings would raise; no Python MuJoCo callbacks may be installed (ctypes releases the GIL for the
call, and MuJoCo would call them without it).
"""

from __future__ import annotations

import ctypes
import enum
import glob
import importlib.util
import os

import mujoco
import numpy as np

_D, _I64, _P = ctypes.c_double, ctypes.c_int64, ctypes.c_void_p
SAMPLE_STEPS = 10  # one trajectory sample (and stop check) per 10 template steps: 10 ms of simulated time


class Stop(enum.IntEnum):
    """Why the kernel returned (its enum)."""

    ZONE = 1  # the ball could reach the cup zone in the next sample: that sample is on the heightfields
    FULL = 2  # the samples' arrays are full
    WARNED = 3  # MuJoCo warned in the last sample's steps (not recorded)
    BAD_STATE = 4  # one of the roll's SimulationError checks fails on the state left (recorded or not)
    HOLED = 5
    OFF_GREEN = 6
    AT_REST = 7
    TIMEOUT = 8
    SAMPLED = 9  # the samples asked for are taken (a skid's one sample)


class _Params(ctypes.Structure):
    _fields_ = [("grid", _P * 3), ("ncols", _I64), ("last_row", _I64), ("last_col", _I64),
                ("x0", _D), ("y0", _D), ("cell_x", _D), ("cell_y", _D),
                ("mask", _P), ("mask_cols", _I64), ("mask_scale_x", _D), ("mask_scale_y", _D),
                ("size_x", _D), ("size_y", _D),
                ("hole_x", _D), ("hole_y", _D), ("zone_m", _D), ("cup_radius_m", _D), ("drop_z", _D),
                ("floor_m", _D), ("rest_speed_mps", _D), ("time_limit_s", _D),
                ("rest_samples", _I64), ("sample_steps", _I64), ("plane_steps", _I64), ("sample_limit", _I64),
                ("timestep_s", _D), ("plane_timestep_s", _D)]


class SphereParams(ctypes.Structure):
    """The rolling sphere's constants (putter.world.rolling_sphere), the kernel's `Sphere`."""

    _fields_ = [("gravity", _D), ("radius", _D), ("skid_mu", _D), ("roll_resistance", _D),
                ("timestep_s", _D), ("roll_timestep_s", _D), ("substeps", _I64), ("roll_substeps", _I64)]


class _State(ctypes.Structure):
    _fields_ = [("step", _P), ("model", _P), ("data", _P),
                ("qpos", _P), ("qvel", _P), ("mocap_pos", _P), ("mocap_quat", _P),
                ("warnings", _P), ("warning_stride", _I64), ("nwarnings", _I64),
                ("arm_pos", _P), ("arm_quat", _P),
                ("times", _P), ("ball", _P), ("arm_pos_out", _P), ("arm_quat_out", _P), ("capacity", _I64)]


def _address(array: np.ndarray, dtype=np.float64) -> int:
    """Where `array`'s data starts, for the kernel, which reads it as contiguous `dtype`."""
    if array.dtype != dtype or not array.flags.c_contiguous:
        raise ValueError(f"the plane roll needs contiguous {np.dtype(dtype)} arrays, not {array.dtype} "
                         f"with strides {array.strides}")
    return array.__array_interface__["data"][0]


def _load():
    """(roll_plane, roll_sphere, the address of mj_step), or None when the kernel was not built."""
    spec = importlib.util.find_spec("putter.world._plane_roll")
    libraries = glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so*"))
    if spec is None or spec.origin is None or not libraries:
        return None
    kernel = ctypes.CDLL(spec.origin)
    for name, twin in (("params_size", _Params), ("state_size", _State), ("sphere_size", SphereParams)):
        size = getattr(kernel, name)
        size.restype = ctypes.c_int64
        if size() != ctypes.sizeof(twin):
            raise ImportError(f"{spec.origin}: built from another putter/world/_plane_roll.c ({name} {size()} bytes, "
                              f"not {ctypes.sizeof(twin)}); rebuild it with pip install -e .")
    roll = kernel.roll_plane
    roll.argtypes = [ctypes.POINTER(_Params), ctypes.POINTER(_State), ctypes.POINTER(_I64),
                     ctypes.POINTER(_I64), ctypes.POINTER(_D)]
    roll.restype = ctypes.c_int
    sphere = kernel.roll_sphere
    sphere.argtypes = [ctypes.POINTER(_Params), ctypes.POINTER(SphereParams), ctypes.POINTER(_State), _P,
                       ctypes.POINTER(_I64), ctypes.POINTER(_I64), ctypes.POINTER(_I64), ctypes.POINTER(_D)]
    sphere.restype = ctypes.c_int
    # the library MuJoCo's bindings loaded: dlopen hands back the same one
    return roll, sphere, ctypes.cast(ctypes.CDLL(libraries[0]).mj_step, ctypes.c_void_p).value


KERNEL = _load()


class CompiledPlaneRoll:
    """The kernel bound to one roll (a `putter.world.roll.Roll` whose scene has a tangent plane): `run`
    rolls its ball on the plane from the current state."""

    def __init__(self, roll, *, sample_steps: int, cup_radius_m: float, drop_depth_m: float):
        if KERNEL is None:
            raise RuntimeError("putter.world._plane_roll was not built (pip install -e . needs a C compiler)")
        self._roll, self._sphere, mj_step = KERNEL
        self._scene, self._data = roll.scene, roll.data
        grids, (x0, y0), (cell_x, cell_y), (last_row, last_col) = roll.scene.plane.layout()
        mask, mask_scale, size = roll.on_green.layout()
        self._keep = [np.ascontiguousarray(g, float) for g in grids]  # the kernel reads these
        p = self._params = _Params()
        for k, grid in enumerate(self._keep):
            p.grid[k] = _address(grid)
        p.ncols, p.last_row, p.last_col = self._keep[0].shape[1], last_row, last_col
        p.x0, p.y0, p.cell_x, p.cell_y = x0, y0, cell_x, cell_y
        if mask is not None:
            self._keep.append(np.ascontiguousarray(mask, np.uint8))
            p.mask, p.mask_cols = _address(self._keep[-1], np.uint8), mask.shape[1]
            p.mask_scale_x, p.mask_scale_y = mask_scale
        p.size_x, p.size_y = size
        p.hole_x, p.hole_y = roll.hole_m
        p.cup_radius_m, p.sample_steps = cup_radius_m, sample_steps
        self._plane_steps = {"plane": roll.plane_steps, "skid": roll.skid_steps}
        self._drop_depth_m = drop_depth_m
        d = roll.data
        st = self._state = _State()
        st.step, st.model, st.data = mj_step, roll.scene.model._address, d._address
        st.qpos, st.qvel = _address(roll.ball_qpos), _address(roll.ball_qvel)
        st.mocap_pos, st.mocap_quat = _address(roll.plane_pos), _address(roll.plane_quat)
        warnings = d.warning.number
        if warnings.dtype != np.int32:
            raise ValueError(f"MjData.warning.number is {warnings.dtype}; the plane roll reads int32")
        st.warnings = warnings.__array_interface__["data"][0]  # a field of MjData's warning structs: strided
        st.warning_stride, st.nwarnings = warnings.strides[0] // warnings.itemsize, len(warnings)
        self._count, self._still, self._time = _I64(), _I64(), _D()

    def run(self, samples, *, phase: str, still: int, rest_speed_mps: float, time_limit_s: float,
            rest_samples: int) -> tuple[Stop, int]:
        """Roll (`phase` "plane") or skid ("skid": one sample, then Stop.SAMPLED) on the plane, the
        model switched onto it for that phase (Scene.enter), recording into `samples`
        (putter.world.roll.Samples), with `still` of the `rest_samples` that stop the roll at rest so
        far. Returns why it stopped and the samples at rest then."""
        p, st, s, d = self._params, self._state, self._scene, self._data
        self._read_settings(samples, rest_speed_mps=rest_speed_mps, time_limit_s=time_limit_s,
                            rest_samples=rest_samples)
        p.plane_timestep_s = s.plane_timestep_s if phase == "plane" else s.skid_timestep_s
        p.plane_steps = self._plane_steps[phase]
        ball_qpos = samples.sources[0]
        if _address(ball_qpos) != st.qpos:
            raise ValueError("the samples copy another ball's qpos than the one this kernel rolls")
        self._still.value, self._time.value = still, d.time
        while True:
            st.times, st.ball, st.arm_pos_out, st.arm_quat_out = (_address(a) for a in samples.buffers())
            st.capacity, self._count.value = samples.capacity, samples.count
            p.sample_limit = samples.count + 1 if phase == "skid" else np.iinfo(np.int64).max
            before = samples.count
            stop = Stop(self._roll(p, st, self._count, self._still, self._time))
            samples.count = self._count.value
            samples.steps[phase] += (samples.count - before) * p.plane_steps
            if stop is Stop.WARNED:
                return stop, self._still.value  # MuJoCo may have reset the data, and its time
            if self._time.value != d.time:
                raise RuntimeError(f"the plane roll's time {self._time.value!r} s is not MuJoCo's {d.time!r} s")
            if stop is not Stop.FULL:
                return stop, self._still.value
            samples.grow()

    def _read_settings(self, samples, *, rest_speed_mps: float, time_limit_s: float, rest_samples: int) -> None:
        """The scene's settings and the stop checks', read on every call as the Python loop does, and
        where the samples copy the arm from."""
        p, s = self._params, self._scene
        p.zone_m, p.floor_m, p.drop_z = s.cup_zone_radius_m, s.floor_height_m, s.rim_height_m - self._drop_depth_m
        p.timestep_s = s.timestep_s
        p.rest_speed_mps, p.time_limit_s, p.rest_samples = rest_speed_mps, time_limit_s, rest_samples
        _, arm_xpos, arm_xquat = samples.sources
        self._state.arm_pos, self._state.arm_quat = _address(arm_xpos), _address(arm_xquat)

    def run_sphere(self, samples, sphere: SphereParams, ball: list, mode: int, *, still: int, time_s: float,
                   rest_speed_mps: float, time_limit_s: float, rest_samples: int,
                   ) -> tuple[Stop, int, int, float]:
        """putter.world.rolling_sphere.roll_sphere in C: the sphere `ball` (13 floats, updated in place)
        in `mode` from `time_s`, into `samples`, until a stop. Returns why it
        stopped, the mode, the samples at rest so far and the time."""
        p, st = self._params, self._state
        self._read_settings(samples, rest_speed_mps=rest_speed_mps, time_limit_s=time_limit_s,
                            rest_samples=rest_samples)
        state = np.array(ball, float)
        mode_value = _I64(mode)
        self._still.value, self._time.value = still, time_s
        while True:
            st.times, st.ball, st.arm_pos_out, st.arm_quat_out = (_address(a) for a in samples.buffers())
            st.capacity, self._count.value = samples.capacity, samples.count
            stop = Stop(self._sphere(p, sphere, st, _address(state), mode_value, self._count, self._still,
                                     self._time))
            samples.count = self._count.value
            if stop is not Stop.FULL:
                ball[:] = state.tolist()
                return stop, mode_value.value, self._still.value, self._time.value
            samples.grow()
