"""The skid and the roll away from the cup as a rigid sphere on the green's tangent plane, without MuJoCo
(`SceneSettings(plane_physics="rolling_sphere")`).

Away from the cup a putt's ball only slides, rolls or flies over a smooth surface, and MuJoCo's soft
contact spends some 1000 steps a putt on that (docs/RESULTS.md, "Where a putt's time goes"). Here the
ball is the textbook's sphere (mass m, radius r, I = 2/5 m r^2) on the plane tangent to the smooth
green under it (putter/world/contact_plane.py's surface), integrated in substeps of
`SceneSettings.sphere_timestep_s`:

* **flight** (`Mode.FLIGHT`): gravity alone, until the ball comes down onto the plane; there its normal
  speed is lost, and friction gives the slip an impulse of at most mu_s times that normal impulse
  (Coulomb's law on impulses);
* **skid** (`Mode.SKID`): the contact point slips at u = v + w x (-r n); the friction mu_s m g n_z
  opposes it, so u falls at 7/2 mu_s g n_z; when it would reach zero within a substep, the impulse
  -2/7 m u makes the ball roll;
* **roll** (`Mode.ROLL`): v' = 5/7 (g_t - (mu_r / r) g n_z v / |v|), g_t the weight along the plane,
  with w = n x v / r; a ball whose speed would reverse within a substep stops, and stays while the
  slope is below mu_r / r.

Each substep puts the centre at r from the plane under it and turns the velocity into that plane at
the same speed (the normal force does no work). The cup zone is MuJoCo's, as with the MuJoCo plane
(putter.world.roll); the arm is held where it struck, since nothing steps it here.

The C kernel (`roll_sphere` in putter/world/_plane_roll.c) runs the same arithmetic in the same
order, bit for bit (tests/test_rolling_sphere.py); `roll_sphere` here is its twin for installs
without a C compiler.
"""

from __future__ import annotations

import enum
import math

import mujoco
import numpy as np

from putter.world.plane_roll import SAMPLE_STEPS, SphereParams, Stop

PX, PY, PZ, QW, QX, QY, QZ, VX, VY, VZ, WX, WY, WZ = range(13)  # the sphere's state, `ball`
# A ball whose bottom is more than this above the plane, or which moves away from it, flies (Mode.FLIGHT).
AIRBORNE_M = 1e-5


class Mode(enum.IntEnum):
    """The sphere's state of contact (the C kernel's enum)."""

    FLIGHT = 0
    SKID = 1
    ROLL = 2


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b) -> list[float]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normal_at(surface, x: float, y: float) -> tuple[float, list[float]]:
    """The green's height under (x, y) and its unit normal, as TangentPlane.place makes them."""
    h, hx, hy = surface(x, y)
    nz = 1.0 / math.sqrt(1.0 + hx * hx + hy * hy)
    return h, [-hx * nz, -hy * nz, nz]


def _slip_of(sp: SphereParams, b: list, n) -> list[float]:
    wn = _cross(b[WX:WZ + 1], n)
    return [b[VX + k] - sp.radius * wn[k] for k in range(3)]


def _push(sp: SphereParams, b: list, n, j) -> None:
    nj = _cross(n, j)
    spin = -2.5 / sp.radius
    for k in range(3):
        b[VX + k] += j[k]
        b[WX + k] += spin * nj[k]


def _grip(sp: SphereParams, b: list, n, u) -> None:
    _push(sp, b, n, [-2.0 / 7.0 * u[0], -2.0 / 7.0 * u[1], -2.0 / 7.0 * u[2]])


def _follow(sp: SphereParams, b: list, h: float, n) -> None:
    b[PZ] = h + sp.radius / n[2]
    v = b[VX:VZ + 1]
    vn, speed2 = _dot(v, n), _dot(v, v)
    t = [b[VX] - vn * n[0], b[VY] - vn * n[1], b[VZ] - vn * n[2]]
    t2 = _dot(t, t)
    scale = math.sqrt(speed2 / t2) if t2 > 0.0 else 0.0
    for k in range(3):
        b[VX + k] = t[k] * scale


def _turn(b: list, dt: float) -> None:
    h, w, x, y, z, ax, ay, az = 0.5 * dt, b[QW], b[QX], b[QY], b[QZ], b[WX], b[WY], b[WZ]
    qw = w - h * (ax * x + ay * y + az * z)
    qx = x + h * (ax * w + (ay * z - az * y))
    qy = y + h * (ay * w + (az * x - ax * z))
    qz = z + h * (az * w + (ax * y - ay * x))
    scale = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    b[QW], b[QX], b[QY], b[QZ] = qw * scale, qx * scale, qy * scale, qz * scale


def _move(b: list, a, dt: float) -> None:
    half = 0.5 * dt * dt
    for k in range(3):
        b[PX + k] += b[VX + k] * dt + a[k] * half
        b[VX + k] += a[k] * dt


def substep(surface, sp: SphereParams, b: list, mode: Mode, dt: float) -> Mode:
    """Advance the sphere `b` (13 floats: centre, orientation w x y z, velocity, world angular velocity)
    by one substep of `dt` in `mode`; returns the mode after it."""
    g, r = sp.gravity, sp.radius
    if mode is Mode.FLIGHT:
        _move(b, [0.0, 0.0, -g], dt)
        _turn(b, dt)
        h, n = normal_at(surface, b[PX], b[PY])
        vn = _dot(b[VX:VZ + 1], n)
        if (b[PZ] - h) * n[2] > r or vn >= 0.0:
            return mode
        for k in range(3):
            b[VX + k] -= vn * n[k]
        b[PZ] = h + r / n[2]
        u = _slip_of(sp, b, n)
        slip, limit = math.sqrt(_dot(u, u)), -sp.skid_mu * vn
        if 2.0 / 7.0 * slip <= limit:
            _grip(sp, b, n, u)
            return Mode.ROLL
        _push(sp, b, n, [-limit * u[0] / slip, -limit * u[1] / slip, -limit * u[2] / slip])
        return Mode.SKID
    h, n = normal_at(surface, b[PX], b[PY])
    _follow(sp, b, h, n)
    weight = g * n[2]
    gt = [weight * n[0], weight * n[1], weight * n[2] - g]
    if mode is Mode.SKID:
        u = _slip_of(sp, b, n)
        slip, friction = math.sqrt(_dot(u, u)), sp.skid_mu * weight
        if slip <= 3.5 * friction * dt:
            _grip(sp, b, n, u)
            mode = Mode.ROLL
        else:
            f = [-friction * u[0] / slip, -friction * u[1] / slip, -friction * u[2] / slip]
            nf = _cross(n, f)
            spin = -2.5 / r * dt
            a = [0.0, 0.0, 0.0]
            for k in range(3):
                a[k] = gt[k] + f[k]
                b[WX + k] += spin * nf[k]
            _move(b, a, dt)
            _turn(b, dt)
            return mode
    v = b[VX:VZ + 1]
    speed, resistance = math.sqrt(_dot(v, v)), sp.roll_resistance * weight
    along, direction = speed, v
    if not speed > 0.0:
        along = math.sqrt(_dot(gt, gt))
        if along <= resistance:
            b[WX] = b[WY] = b[WZ] = 0.0
            return mode
        direction = gt
    a = [5.0 / 7.0 * (gt[k] - resistance * direction[k] / along) for k in range(3)]
    if speed > 0.0 and _dot(v, a) * dt + speed * speed <= 0.0:
        b[VX] = b[VY] = b[VZ] = b[WX] = b[WY] = b[WZ] = 0.0
        return mode
    _move(b, a, dt)
    spin = _dot(b[WX:WZ + 1], n)
    roll = _cross(n, b[VX:VZ + 1])
    for k in range(3):
        b[WX + k] = roll[k] / r + spin * n[k]
    _turn(b, dt)
    return mode


def sample(surface, sp: SphereParams, b: list, mode: Mode, time_s: float) -> tuple[Mode, float]:
    """One trajectory sample of substeps: the roll's (`roll_timestep_s`) if it begins rolling, else the
    skid's (`timestep_s`, also in the air). Returns the mode and the time after it."""
    rolling = mode is Mode.ROLL
    dt = sp.roll_timestep_s if rolling else sp.timestep_s
    for _ in range(sp.roll_substeps if rolling else sp.substeps):
        mode = substep(surface, sp, b, mode, dt)
        time_s += dt
    return mode, time_s


def roll_sphere(roll, sp: SphereParams, samples, b: list, mode: Mode, *, still: int, rest_speed_mps: float,
                time_limit_s: float, rest_samples: int, time_s: float):
    """The C kernel's roll_sphere in Python: sample after sample while the ball cannot reach the cup zone
    within the next one, into `samples` (putter.world.roll.Samples), until a stop.
    Returns (why it stopped, the mode, the samples at rest so far, the time)."""
    s, surface, hole = roll.scene, roll.scene.plane.surface, roll.hole_m
    _, arm_pos, arm_quat = samples.sources
    while True:
        reach_m = math.sqrt(b[VX] * b[VX] + b[VY] * b[VY]) * SAMPLE_STEPS * s.timestep_s
        dx, dy = b[PX] - hole[0], b[PY] - hole[1]
        if not math.sqrt(dx * dx + dy * dy) - reach_m >= s.cup_zone_radius_m:
            return Stop.ZONE, mode, still, time_s
        if samples.count == samples.capacity:
            samples.grow()
        mode, time_s = sample(surface, sp, b, mode, time_s)
        times, ball, arm_pos_out, arm_quat_out = samples.buffers()
        row = samples.count
        times[row], ball[row], arm_pos_out[row], arm_quat_out[row] = time_s, b[:7], arm_pos, arm_quat
        samples.count += 1
        x, y, z = b[PX], b[PY], b[PZ]
        if not math.isfinite(x + y + z) or z < s.floor_height_m:
            return Stop.BAD_STATE, mode, still, time_s
        if not roll.on_green(x, y):
            return Stop.OFF_GREEN, mode, still, time_s
        vx, vy, vz = b[VX], b[VY], b[VZ]
        still = still + 1 if math.sqrt(vx * vx + vy * vy + vz * vz) < rest_speed_mps else 0
        if still >= rest_samples:
            return Stop.AT_REST, mode, still, time_s
        if time_s >= time_limit_s:
            return Stop.TIMEOUT, mode, still, time_s


def enter(sp: SphereParams, surface, qpos: np.ndarray, qvel: np.ndarray, skidding: bool) -> tuple[list, Mode]:
    """The sphere's state and mode for MuJoCo's ball (`qpos` 7, `qvel` 6 with its angular velocity in the
    body frame): flying if its bottom is above the plane under it by more than AIRBORNE_M or it moves
    away from it; else skidding as `skidding` says; a rolling ball loses what slip MuJoCo's contact
    left it (the impulse that stops the contact point)."""
    omega = np.empty(3)
    mujoco.mju_rotVecQuat(omega, qvel[3:6], qpos[3:7])
    b = [*qpos.tolist(), *qvel[:3].tolist(), *omega.tolist()]
    h, n = normal_at(surface, b[PX], b[PY])
    if (b[PZ] - h) * n[2] - sp.radius > AIRBORNE_M or _dot(b[VX:VZ + 1], n) > 0.0:
        return b, Mode.FLIGHT
    if skidding:
        return b, Mode.SKID
    _follow(sp, b, h, n)
    _grip(sp, b, n, _slip_of(sp, b, n))
    return b, Mode.ROLL


def leave(b: list, qpos: np.ndarray, qvel: np.ndarray) -> None:
    """Write the sphere back into MuJoCo's ball (the angular velocity into the body frame)."""
    qpos[:] = b[:7]
    qvel[:3] = b[VX:VZ + 1]
    quat_inverse = np.empty(4)
    mujoco.mju_negQuat(quat_inverse, qpos[3:7])
    body_omega = np.empty(3)
    mujoco.mju_rotVecQuat(body_omega, np.asarray(b[WX:WZ + 1]), quat_inverse)
    qvel[3:6] = body_omega
