"""The ball's roll after the strike (or a release), a 10 ms trajectory sample at a time, until it
rests, drops into the cup, leaves the green, or the time limit passes.

Away from the cup the ball moves on the green's tangent plane, by one of two physics
(`SceneSettings.plane_physics`): the rolling sphere (putter/world/rolling_sphere.py, the default), or
MuJoCo's contact with a plane moved under the ball (putter/world/contact_plane.py). Near the cup,
MuJoCo steps it on the heightfields and the cup. Each has two implementations of its loop on the
plane, kept bit for bit the same:

* the Python loop (here `Roll.step_sample`, then `Roll.stop_after_sample`; the sphere's
  `rolling_sphere.roll_sphere`), and
* the C kernel in putter/world/_plane_roll.c, driven by putter/world/plane_roll.py, which runs the same
  loop for as many samples as the ball stays clear of the cup zone (with MuJoCo's plane, a skidding
  ball's one sample at a time, its slip checked here between them).

The Python loop stays as the production fallback rather than moving into the tests: the kernel
is an optional extension (setup.py), so an install without a C compiler still plays every putt,
with the same results, more slowly. It also takes the samples near the cup and every
heightfield sample, which the kernel does not. tests/test_plane_roll.py and tests/test_rolling_sphere.py
compare the two bit for bit, so a change to one that is not made to the other fails there.
"""

from __future__ import annotations

import enum
import math

import mujoco
import numpy as np

from putter.world import rolling_sphere
from putter.world.plane_roll import KERNEL, SAMPLE_STEPS, CompiledPlaneRoll, SphereParams, Stop
from putter.world.rules import BALL_DIAMETER_M, CUP_RADIUS_M
from putter.world.scene import PHASES
# The skid ends when the ball's contact point slips by less than this share of its speed, or by less than
# SKID_END_SLIP_MPS: the slip of a skidding ball falls at 7/2 mu_s g (14 m/s^2), so this is within a millisecond
# of its end.
SKID_END_SLIP_SHARE = 0.01
SKID_END_SLIP_MPS = 0.002
# The rolling ball's sliding friction. MuJoCo puts sliding and rolling friction in one elliptic cone, so a
# rolling ball, whose rolling friction always slides, also slips at its contact point, by about
# (5/7) (mu_r / (mu r))^2 of its speed: 2.7 % with the skid's mu = 0.4 at stimp 10. A rolling ball needs
# a friction force of only (5/7) mu_r / r + (2/7) sin(slope) of its weight (under 0.1 on any green), so
# this larger coefficient changes nothing else, and keeps the slip under 0.5 % (docs/RESULTS.md, "The skid
# and the roll").
ROLLING_GRIP = 2.0
# ...and the impratio it rolls with there. MuJoCo softens a contact's rolling friction as
# (sliding mu / rolling mu)^2 / impratio: at the template's impratio of 10 the grip would let a ball
# creep down a 1 % slope at 9 mm/s; at 100 it is 2.5 times softer than the template's 0.4 at 10,
# and a ball holds on slopes up to mu_r / r again. Firmer still (250) bounces the rolling ball on the
# plane by a few tenths of a millimetre, which kicks it sideways where it crosses onto the heightfields.
# Elsewhere the model rolls at the template's impratio.
ROLLING_IMPRATIO = 100.0


class StopReason(str, enum.Enum):
    AT_REST = "at_rest"
    HOLED = "holed"
    OFF_GREEN = "off_green"
    TIMEOUT = "timeout"


class SimulationError(RuntimeError):
    """MuJoCo warned or diverged during a putt."""


_KERNEL_STOPS = {Stop.HOLED: StopReason.HOLED, Stop.OFF_GREEN: StopReason.OFF_GREEN,
                 Stop.AT_REST: StopReason.AT_REST, Stop.TIMEOUT: StopReason.TIMEOUT}


def length(dx: float, dy: float) -> float:
    """|(dx, dy)| for the roll's checks, as putter/world/_plane_roll.c computes it: C's hypot and Python's
    math.hypot round differently in the last bit, a correctly rounded sqrt does not."""
    return math.sqrt(dx * dx + dy * dy)


def check_health(data: mujoco.MjData) -> None:
    """Raise SimulationError if MuJoCo warned. Its checks of non-finite or huge qpos, qvel and qacc
    (after which it resets the data) run at the start of each step, so a bad state left by the
    last step is caught by the roll's own finiteness checks."""
    if any(data.warning.number.tolist()):
        warned = [mujoco.mjtWarning(i).name for i, n in enumerate(data.warning.number) if n > 0]
        raise SimulationError(
            f"MuJoCo diverged at t={data.time:.3f} s (warnings: {', '.join(warned) or 'none'}; "
            f"qpos finite: {bool(np.isfinite(data.qpos).all())})")


class OnGreenMask:
    """`green.contains` precomputed on a grid of `cell_m` cells, for a cheap check in the putt loop
    (a green without an outline is its rectangle, and needs no grid)."""

    def __init__(self, green, cell_m: float):
        self._size = green.size_m
        self._mask, self._scale = None, (0.0, 0.0)
        if green.outline_m is not None:
            n_cols, n_rows = (int(round(extent / cell_m)) + 1 for extent in green.size_m)
            y, x = np.meshgrid(np.linspace(0, self._size[1], n_rows), np.linspace(0, self._size[0], n_cols),
                               indexing="ij")
            self._mask = np.asarray(green.contains(np.stack([x, y], axis=-1)))
            self._scale = ((n_cols - 1) / self._size[0], (n_rows - 1) / self._size[1])

    def layout(self) -> tuple[np.ndarray | None, tuple[float, float], tuple[float, float]]:
        """The grid (rows along y; None for a rectangle), the cells per metre (x, y) and the green's
        size (x, y): what putter/world/_plane_roll.c looks up as `__call__` does."""
        return self._mask, self._scale, self._size

    def __call__(self, x: float, y: float) -> bool:
        if not (0.0 <= x <= self._size[0] and 0.0 <= y <= self._size[1]):
            return False
        return self._mask is None or bool(self._mask[int(round(y * self._scale[1])), int(round(x * self._scale[0]))])


class Samples:
    """Trajectory samples of the ball and arm bodies, in arrays that grow as needed (the compiled
    plane roll writes its rows into them too). Each row copies `sources`: the data's time, the
    ball's qpos (7), and the arm bodies' positions (B, 3) and quaternions (B, 4)."""

    def __init__(self, data: mujoco.MjData, ball_qpos: np.ndarray, arm_xpos: np.ndarray, arm_xquat: np.ndarray,
                 *, capacity: int = 1024):
        self._data, self.sources = data, (ball_qpos, arm_xpos, arm_xquat)
        arm_bodies = len(arm_xpos)
        self._arrays = (np.empty(capacity), np.empty((capacity, 7)), np.empty((capacity, arm_bodies, 3)),
                        np.empty((capacity, arm_bodies, 4)))
        self.count = 0
        self.steps = dict.fromkeys(PHASES, 0)  # mj_step calls per phase
        self.take()

    @property
    def capacity(self) -> int:
        return len(self._arrays[0])

    def buffers(self) -> tuple[np.ndarray, ...]:
        """The rows' arrays: times, ball qpos (7), arm body positions and quaternions."""
        return self._arrays

    def grow(self) -> None:
        self._arrays = tuple(np.concatenate([a, np.empty_like(a)]) for a in self._arrays)

    def take(self) -> None:
        if self.count == self.capacity:
            self.grow()
        times, ball, arm_pos, arm_quat = self._arrays
        row = self.count
        times[row] = self._data.time
        ball[row], arm_pos[row], arm_quat[row] = self.sources
        self.count += 1

    def arrays(self) -> dict:
        times, ball, arm_pos, arm_quat = (a[: self.count].copy() for a in self._arrays)
        return {"times_s": times, "ball_positions_m": ball[:, :3], "ball_quats_wxyz": ball[:, 3:],
                "arm_positions_m": arm_pos, "arm_quats_wxyz": arm_quat, "step_counts": dict(self.steps)}


class Roll:
    """The roll of one scene's ball (a `putter.world.scene.Scene` and its MjData). With a tangent plane, a
    sample rolls on the plane while the ball cannot reach the cup zone within it, and on the
    heightfields otherwise; with `compiled` and the kernel built, the plane's samples roll in C. On the
    plane, the rolling sphere moves the ball (plane_physics "rolling_sphere"), or MuJoCo does: then,
    while the ball skids (`skidding`: from the strike until its contact point stops slipping) it
    steps on the plane at the scene's skid timestep (in C too, a sample at a time), with the friction
    of a skid (`set_skidding`).

    Args:
      scene, data: the scene and the data its putts step.
      on_green: the green's `OnGreenMask`.
      compiled: roll on the tangent plane with the C kernel when it was built (False: in Python).
    """

    def __init__(self, scene, data: mujoco.MjData, on_green: OnGreenMask, *, compiled: bool = True):
        self.scene, self.data, self.on_green = scene, data, on_green
        ball = scene.ball_geom
        self._friction = scene.model.geom_friction[ball]  # the ball's contacts' friction (it has priority)
        self._skid_sliding = float(self._friction[0])  # the template's sliding friction: the skid's
        self._impratio = float(scene.model.opt.impratio)  # the template's
        self._radius_m = float(scene.model.geom_size[ball][0])
        self.skidding = False
        self.hole_m = tuple(float(v) for v in scene.green.hole_m)
        # views into the data, read and written every step
        self.ball_qpos, self.ball_qvel = data.qpos[scene.ball_qpos], data.qvel[scene.ball_qvel]
        self.phase, self.on_plane = "roll", False  # how the model steps: "roll" on the heightfields, or
        # on the tangent plane "plane" or "skid" (Scene.enter)
        self.plane_pos = self.plane_quat = None
        self.plane_steps = self.skid_steps = 0  # plane steps per trajectory sample, rolling and skidding
        # heightfield steps per trajectory sample
        self.roll_steps = self._steps_per_sample(scene.roll_timestep_s, "cup_timestep_s")
        if scene.plane is not None:
            self.plane_pos, self.plane_quat = data.mocap_pos[scene.plane_mocap], data.mocap_quat[scene.plane_mocap]
            self.plane_steps = self._steps_per_sample(scene.plane_timestep_s, "plane_timestep_s")
            self.skid_steps = self._steps_per_sample(scene.skid_timestep_s, "skid_timestep_s")
        self._kernel = None
        if compiled and KERNEL is not None and scene.plane is not None:
            self._kernel = CompiledPlaneRoll(self, sample_steps=SAMPLE_STEPS, cup_radius_m=CUP_RADIUS_M,
                                             drop_depth_m=BALL_DIAMETER_M)
        # With plane_physics "rolling_sphere" the samples away from the cup are the sphere's
        # (putter.world.rolling_sphere): its constants, and its state while MuJoCo has not stepped since
        # (None: read it from MuJoCo's ball).
        self._sphere = self._sphere_ball = None
        self._sphere_mode = rolling_sphere.Mode.ROLL
        if scene.plane is not None and scene.plane_physics == "rolling_sphere":
            self._sphere = SphereParams(
                gravity=-float(scene.model.opt.gravity[2]), radius=self._radius_m, skid_mu=self._skid_sliding,
                timestep_s=scene.sphere_timestep_s, roll_timestep_s=scene.sphere_roll_timestep_s,
                substeps=self._steps_per_sample(scene.sphere_timestep_s, "sphere_timestep_s"),
                roll_substeps=self._steps_per_sample(scene.sphere_roll_timestep_s, "sphere_roll_timestep_s"))
            self._others_qvel = np.ones(scene.model.nv, bool)  # the dofs but the ball's: the arm, held meanwhile
            self._others_qvel[scene.ball_qvel] = False

    def _steps_per_sample(self, timestep_s: float, field: str) -> int:
        """How many steps of `timestep_s` make one trajectory sample; a ValueError naming the setting
        `field` unless a whole number."""
        sample_s = SAMPLE_STEPS * self.scene.timestep_s
        steps = sample_s / timestep_s
        if steps < 1 or abs(steps - round(steps)) > 1e-9:
            raise ValueError(f"{field}: {timestep_s:g} s does not divide the {sample_s:g} s trajectory sample")
        return int(round(steps))

    @property
    def compiled(self) -> bool:
        """Whether the samples on the tangent plane roll in the C kernel."""
        return self._kernel is not None

    def start(self) -> None:
        """Step the model as the roll on the heightfields does (Scene.enter "roll"), with the ball's
        friction of a skid if its contact point slips (`slipping`), else of a roll."""
        self.scene.enter(self.scene.model, "roll")
        self.phase, self.on_plane = "roll", False
        self._sphere_ball = None
        self.set_skidding(self.slipping())

    def reset(self) -> None:
        """Before a stroke: the ball rolls (it rests) on the heightfields, with the friction of that
        phase, whatever phase a roll stepped outside `run` left behind."""
        self.phase, self.on_plane = "roll", False
        self._sphere_ball = None
        self.set_skidding(False)

    def set_skidding(self, skidding: bool) -> None:
        """Skid (the ball slides on the green) or roll, with the friction that goes with it (`_set_friction`)."""
        self.skidding = skidding
        self._set_friction()

    def _set_friction(self) -> None:
        """The ball's friction for its state and phase. Skidding: the template's sliding friction and no
        rolling friction (the cone then holds the sliding friction alone, so the skid decelerates at
        mu_s g and ends as the textbook's does). Rolling on the tangent plane: ROLLING_GRIP and the
        scene's rolling friction. Rolling on the heightfields (at the cup): the template's sliding
        friction, which decides how the ball slides on the cup's edges, and the rolling friction. The
        model's impratio goes with them (ROLLING_IMPRATIO)."""
        rolling_on_the_plane = not self.skidding and self.phase == "plane"
        self.scene.model.opt.impratio = ROLLING_IMPRATIO if rolling_on_the_plane else self._impratio
        self._friction[0] = ROLLING_GRIP if rolling_on_the_plane else self._skid_sliding
        self._friction[2] = 0.0 if self.skidding else self.scene.rolling_friction

    def slipping(self) -> bool:
        """Whether the ball's contact point slips by more than SKID_END_SLIP_SHARE of its speed and
        SKID_END_SLIP_MPS (at the contact MuJoCo last found; a ball off the ground keeps its state)."""
        d, ball = self.data, self.scene.ball_geom
        contacts = d.contact
        for i in range(d.ncon):
            if ball in contacts.geom[i]:
                qpos, qvel = self.ball_qpos, self.ball_qvel
                omega = np.empty(3)  # a free joint's angular velocity is in the body frame
                mujoco.mju_rotVecQuat(omega, qvel[3:6], qpos[3:7])
                wx, wy, wz = omega.tolist()
                rx, ry, rz = (contacts.pos[i] - qpos[:3]).tolist()
                vx, vy, vz = qvel[:3].tolist()
                # v + omega x r in Python floats, as the roll's other checks: no BLAS or SIMD path decides it
                sx, sy, sz = vx + (wy * rz - wz * ry), vy + (wz * rx - wx * rz), vz + (wx * ry - wy * rx)
                return (math.sqrt(sx * sx + sy * sy + sz * sz)
                        > max(SKID_END_SLIP_MPS, SKID_END_SLIP_SHARE * math.sqrt(vx * vx + vy * vy + vz * vz)))
        return self.skidding

    def run(self, samples: Samples, *, rest_speed_mps: float, rest_duration_s: float,
            time_limit_s: float) -> StopReason:
        """Roll from the data's state, a sample at a time into `samples`, until the ball has been
        slower than `rest_speed_mps` for `rest_duration_s`, dropped, left the green, or the data's
        time reached `time_limit_s`; returns why. Raises SimulationError when MuJoCo warned or the
        ball's state went bad. Leaves the model stepping as `start` sets it."""
        d = self.data
        self.start()
        rest_samples = int(round(rest_duration_s / (SAMPLE_STEPS * self.scene.timestep_s)))
        qpos, qvel = self.ball_qpos, self.ball_qvel
        if not math.isfinite(sum(qpos.tolist()) + sum(qvel.tolist())):  # the strike's last step is unchecked
            raise SimulationError(f"MuJoCo diverged at t={d.time:.3f} s (the ball's state is not finite)")
        stop = dict(rest_speed_mps=rest_speed_mps, time_limit_s=time_limit_s, rest_samples=rest_samples)
        still, reason = 0, None
        try:
            while reason is None:
                if self._sphere is not None and self._clear_of_the_cup_zone():
                    sphere_stop, still = self._roll_sphere(samples, still, stop)
                    if sphere_stop in _KERNEL_STOPS:
                        reason = _KERNEL_STOPS[sphere_stop]
                        break
                    if sphere_stop is Stop.BAD_STATE:
                        self.stop_after_sample(still, **stop)  # raises its SimulationError
                        raise RuntimeError("the rolling sphere and stop_after_sample disagree on a bad state")
                    # Stop.ZONE: the next sample is on the heightfields
                elif self._kernel is not None and self._clear_of_the_cup_zone():
                    phase = "skid" if self.skidding else "plane"
                    if self.phase != phase:
                        self._switch(phase)
                    kernel_stop, still = self._kernel.run(samples, phase=phase, still=still, **stop)
                    if phase == "skid" and kernel_stop is not Stop.ZONE:  # a sample was stepped: as step_sample
                        self._end_a_finished_skid()
                    if kernel_stop is Stop.SAMPLED:
                        continue
                    if kernel_stop in _KERNEL_STOPS:
                        reason = _KERNEL_STOPS[kernel_stop]
                        break
                    if kernel_stop is Stop.WARNED:
                        check_health(d)  # raises its SimulationError
                        raise RuntimeError("the compiled roll saw a MuJoCo warning that check_health did not")
                    if kernel_stop is Stop.BAD_STATE:
                        self.stop_after_sample(still, **stop)  # raises its SimulationError
                        raise RuntimeError("the compiled roll and stop_after_sample disagree on a bad state")
                    # Stop.ZONE: the next sample is on the heightfields
                self.step_sample(samples.steps)
                samples.take()
                reason, still = self.stop_after_sample(still, **stop)
        finally:
            if self.on_plane:
                self._switch("roll")  # leave the model as a reset leaves it
        return reason

    def stop_after_sample(self, still: int, *, rest_speed_mps: float, time_limit_s: float,
                          rest_samples: int) -> tuple[StopReason | None, int]:
        """The checks after each roll sample (putter/world/_plane_roll.c makes the same): raises
        SimulationError on a bad state; returns why the roll stops (None: on) and the count of
        samples at rest so far, `still` before this one."""
        d, s = self.data, self.scene
        x, y, z = self.ball_qpos[:3].tolist()
        if not math.isfinite(x + y + z):  # MuJoCo warns of a bad state only on the next step
            raise SimulationError(f"MuJoCo diverged at t={d.time:.3f} s (the ball's position is not finite)")
        if z < s.floor_height_m:
            raise SimulationError(f"the ball fell through the green at t={d.time:.3f} s "
                                  f"(z = {z:.3f} m, below the cup floor)")
        if self.on_plane and z < self.plane_pos[2]:
            raise SimulationError(f"the ball sank through the tangent plane at t={d.time:.3f} s "
                                  f"(its centre {self.plane_pos[2] - z:.3f} m below the green)")
        if self._in_cup(x, y, z):
            return StopReason.HOLED, still
        if not self.on_green(x, y):
            return StopReason.OFF_GREEN, still
        vx, vy, vz = self.ball_qvel[:3].tolist()
        still = still + 1 if math.sqrt(vx * vx + vy * vy + vz * vz) < rest_speed_mps else 0
        if still >= rest_samples:
            return StopReason.AT_REST, still
        if d.time >= time_limit_s:
            return StopReason.TIMEOUT, still
        return None, still

    def step_sample(self, steps: dict) -> None:
        """Roll on for one trajectory sample (SAMPLE_STEPS steps of the scene's timestep): on the
        heightfields (at the scene's roll timestep), or with a tangent plane on the plane while the ball cannot reach the cup zone
        within the sample (the plane placed before each of its steps, at the skid timestep while the
        ball skids) and on the heightfields otherwise; then a skid that has ended gives way to the
        roll (`set_skidding`). `steps` counts the steps per phase. Raises SimulationError when
        MuJoCo warned."""
        m, d, s = self.scene.model, self.data, self.scene
        if self._sphere is not None and self._clear_of_the_cup_zone():
            self._sphere_sample()
            return
        self._sphere_ball = None  # MuJoCo steps the ball
        phase = "roll"
        if s.plane is not None and self._clear_of_the_cup_zone():
            phase = "skid" if self.skidding else "plane"
        if phase != self.phase:
            self._switch(phase)
        if phase == "roll":
            mujoco.mj_step(m, d, self.roll_steps)
            steps["roll"] += self.roll_steps
        else:
            place, plane_pos, plane_quat = s.plane.place, self.plane_pos, self.plane_quat
            count = self.plane_steps if phase == "plane" else self.skid_steps
            for _ in range(count):
                x, y = self.ball_qpos[:2].tolist()
                place(plane_pos, plane_quat, x, y)
                mujoco.mj_step(m, d)
            steps[phase] += count
        check_health(d)
        self._end_a_finished_skid()

    def _sphere_state(self) -> list:
        """The rolling sphere's state (putter.world.rolling_sphere): kept from its last sample, or, where
        MuJoCo stepped the ball since, read from it; then the arm is held where it is."""
        self._sphere.roll_resistance = self.scene.rolling_friction / self._radius_m  # read as the MuJoCo roll reads it
        if self._sphere_ball is None:
            self._sphere_ball, self._sphere_mode = rolling_sphere.enter(
                self._sphere, self.scene.plane.surface, self.ball_qpos, self.ball_qvel, self.skidding)
            self.data.qvel[self._others_qvel] = 0.0
        return self._sphere_ball

    def _sphere_left(self, time_s: float) -> None:
        """Hand the sphere's state back to MuJoCo's ball, its time to the data's, its skid to `skidding`."""
        rolling_sphere.leave(self._sphere_ball, self.ball_qpos, self.ball_qvel)
        self.data.time = time_s
        self.set_skidding(self._sphere_mode is not rolling_sphere.Mode.ROLL)

    def _roll_sphere(self, samples: Samples, still: int, stop: dict) -> tuple[Stop, int]:
        """The sphere's samples from the data's state while the ball stays clear of the cup zone, in C
        when the kernel was built; why they stopped, and the samples at rest so far."""
        ball = self._sphere_state()
        args = dict(still=still, time_s=self.data.time, **stop)
        if self._kernel is not None:
            reason, mode, still, time_s = self._kernel.run_sphere(samples, self._sphere, ball, self._sphere_mode, **args)
        else:
            reason, mode, still, time_s = rolling_sphere.roll_sphere(self, self._sphere, samples, ball,
                                                                     self._sphere_mode, **args)
        self._sphere_mode = rolling_sphere.Mode(mode)
        self._sphere_left(time_s)
        return reason, still

    def _sphere_sample(self) -> None:
        """One trajectory sample of the sphere (as roll_sphere steps it), unrecorded."""
        self._sphere_mode, time_s = rolling_sphere.sample(self.scene.plane.surface, self._sphere, self._sphere_state(),
                                                          self._sphere_mode, self.data.time)
        self._sphere_left(time_s)

    def touches_the_green(self) -> bool:
        """Whether the ball is on the ground: the rolling sphere's mode while it holds the ball, else
        any of MuJoCo's contacts of the ball."""
        if self._sphere_ball is not None:
            return self._sphere_mode is not rolling_sphere.Mode.FLIGHT
        d, ball = self.data, self.scene.ball_geom
        return any(ball in pair for pair in d.contact.geom[: d.ncon].tolist())

    def _end_a_finished_skid(self) -> None:
        """After a sample: a skid whose contact point no longer slips gives way to the roll."""
        if self.skidding and not self.slipping():
            self.set_skidding(False)

    def _clear_of_the_cup_zone(self) -> bool:
        """The ball cannot come within the scene's cup_zone_radius_m of the hole in the next sample
        (at its speed now): that sample can roll on the tangent plane."""
        s = self.scene
        x, y = self.ball_qpos[:2].tolist()
        vx, vy = self.ball_qvel[:2].tolist()
        reach_m = length(vx, vy) * SAMPLE_STEPS * s.timestep_s  # how far the ball gets in this sample
        return length(x - self.hole_m[0], y - self.hole_m[1]) - reach_m >= s.cup_zone_radius_m

    def _switch(self, phase: str) -> None:
        """Roll on the tangent plane (Scene.enter "plane" or "skid") or on the heightfields ("roll")."""
        self.scene.enter(self.scene.model, phase)
        self.phase, self.on_plane = phase, phase != "roll"
        self._set_friction()

    def _in_cup(self, x: float, y: float, z: float) -> bool:
        """Dropped: inside the cup's radius and the ball's centre a diameter below the rim."""
        return (length(x - self.hole_m[0], y - self.hole_m[1]) < CUP_RADIUS_M
                and z < self.scene.rim_height_m - BALL_DIAMETER_M)
