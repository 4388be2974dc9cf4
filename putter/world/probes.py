"""Purpose-built greens and releases that measure the simulated physics against physical facts.

tests/test_physics.py bounds these measurements and scripts/measure_physics.py prints them, from
the same release points and speeds, so the test bounds and the printed figures describe the same
experiments.

Conventions: bearings in degrees, 0 = +x, 90 = +y (straight up the green); an offset > 0 puts the
ball's line to the right of the cup centre; a drift > 0 is to the left.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.conventions import stimp_decel_mps2
from putter.world.greens import Green
from putter.world.rules import BALL_RADIUS_M, CUP_RADIUS_M

GRAVITY_MPS2 = 9.81
HOLMES_CAPTURE_MPS = 1.63  # B. W. Holmes, Am. J. Phys. 59 (1991) 129: the fastest centred ball a cup captures
GRID_M = 0.02  # the purpose-built greens' grid (the scene resamples them to its own cell)
ARRIVAL_LEAD_M = 0.08  # a ball rolled at the cup is released this far before the cup centre


def flat_green(*, size_m=(5.0, 7.0), start_m=(2.5, 1.0), hole_m=(2.5, 2.0), stimp_ft=10.0, name="test_flat") -> Green:
    """A flat green; by default a 1 m straight putt up a 5 x 7 m green."""
    n_cols, n_rows = (int(round(extent / GRID_M)) + 1 for extent in size_m)
    return Green(name=name, heights_m=np.zeros((n_rows, n_cols)), size_m=size_m, start_m=start_m,
                 hole_m=hole_m, stimp_ft=stimp_ft)


def sloped_green(slope: float, *, size_m=(3.0, 3.0), stimp_ft=10.0, shelf_m=0.5) -> Green:
    """A plane rising `slope` (rise/run) along +y, downhill -y, up to a flat shelf along its top
    `shelf_m`, where the start and the hole lie: the simulator takes only a start a ball rests on,
    and a ball set down on the slope rolls off the lower edge as on an unbounded plane."""
    n_cols, n_rows = (int(round(extent / GRID_M)) + 1 for extent in size_m)
    y = np.linspace(0.0, size_m[1], n_rows)
    heights = np.repeat((slope * np.minimum(y, size_m[1] - shelf_m))[:, None], n_cols, axis=1)
    shelf_y = size_m[1] - 0.5 * shelf_m
    return Green(name=f"slope_{slope:g}", heights_m=heights, size_m=size_m, start_m=(0.75 * size_m[0], shelf_y),
                 hole_m=(0.25 * size_m[0], shelf_y), stimp_ft=stimp_ft)


def unit(bearing: float) -> np.ndarray:
    """The unit vector along `bearing` degrees."""
    return np.array([math.cos(math.radians(bearing)), math.sin(math.radians(bearing))])


def arrive_at_cup(sim, speed_mps: float, offset_m: float, bearing: float = 90.0):
    """Release the ball ARRIVAL_LEAD_M before the cup centre, `offset_m` to the right of it,
    rolling at `speed_mps` along `bearing`; the putt's result (a putter.world.sim.PuttResult)."""
    d = unit(bearing)
    right = np.array([d[1], -d[0]])
    hole = np.asarray(sim.green.hole_m, float)
    return sim.release(hole - ARRIVAL_LEAD_M * d + offset_m * right, speed_mps * d)


def capture_speed_mps(sim, offset_m: float, bearing: float = 90.0, *, low: float = 0.3, high: float = 3.0,
                      coarse_mps: float = 0.05, fine_mps: float = 0.005, clear_mps: float = 0.1) -> float:
    """The capture speed, as the length of the entry speeds that drop: scanning up from `low` in
    steps of `coarse_mps` to the first that does not drop, then from the last that did in steps of
    `fine_mps` until `clear_mps` of speeds in a row do not, the last coarse speed plus `fine_mps` for
    each fine speed that drops. For a sharp edge that is the edge; where the edge is a band (a ball
    that meets the far wall can be thrown back in), the band's share that drops. 0.0 if even `low`
    does not drop; `high` bounds the scans."""
    if not arrive_at_cup(sim, low, offset_m, bearing).holed:
        return 0.0
    while low + coarse_mps <= high and arrive_at_cup(sim, low + coarse_mps, offset_m, bearing).holed:
        low += coarse_mps
    dropped, clear, speed = 0, 0, low + 0.5 * fine_mps
    while clear * fine_mps < clear_mps - 1e-9 and speed <= high:
        holed = arrive_at_cup(sim, speed, offset_m, bearing).holed
        dropped, clear = dropped + holed, 0 if holed else clear + 1
        speed += fine_mps
    return low + dropped * fine_mps


def widest_drop_offset_m(sim, speed_mps: float, bearing: float = 90.0, *, iterations: int = 10) -> float:
    """The widest line (offset to the right of the cup centre) on which a ball entering at
    `speed_mps` along `bearing` still drops, by bisection on 0..CUP_RADIUS_M (assumes the lines
    that drop are those inside it)."""
    low, high = 0.0, CUP_RADIUS_M
    if not arrive_at_cup(sim, speed_mps, low, bearing).holed:
        return 0.0
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if arrive_at_cup(sim, speed_mps, mid, bearing).holed else (low, mid)
    return low


def chord_capture_mps(offset_m: float) -> float:
    """The chord model of off-centre capture: Holmes's centred 1.63 m/s times the share of the
    diameter that the ball's line crosses, sqrt(1 - (b/R)^2)."""
    return HOLMES_CAPTURE_MPS * math.sqrt(max(0.0, 1.0 - (offset_m / CUP_RADIUS_M) ** 2))


def free_fall_capture_mps(offset_m: float) -> float:
    """Penner's free-fall capture condition (A. R. Penner, Can. J. Phys. 80 (2002) 83): a ball that
    falls freely from the moment its centre passes the rim is captured if its centre has fallen
    its radius r by the time its side meets the far wall; centred, (2R - r) sqrt(g / 2r) = 1.31 m/s.
    Off centre (offset b) the ball's centre travels sqrt(R^2 - b^2) + sqrt((R - r)^2 - b^2) to that
    wall; nan beyond b = R - r, where its equator never meets the wall."""
    r, b = BALL_RADIUS_M, offset_m
    if b > CUP_RADIUS_M - r:
        return math.nan
    travel_m = math.sqrt(CUP_RADIUS_M**2 - b**2) + math.sqrt((CUP_RADIUS_M - r) ** 2 - b**2)
    return travel_m * math.sqrt(GRAVITY_MPS2 / (2.0 * r))


def back_edge_throw_m(speed_mps: float) -> float:
    """How high a centred ball entering at `speed_mps` is thrown by the far rim, in a closed form:
    it falls freely from the moment its centre passes the near rim, meets the far rim's edge (rigid,
    frictionless, no restitution: the speed along the contact normal is lost), and flies up; the
    rise of its centre above its resting height (0: it meets the edge below its centre and drops)."""
    r, g, R = BALL_RADIUS_M, GRAVITY_MPS2, CUP_RADIUS_M

    def gap(t):  # the centre's distance from the far edge, less r
        return math.hypot(R - (-R + speed_mps * t), r - 0.5 * g * t * t) - r

    low, high = 0.0, 2.0 * R / speed_mps
    if gap(high) > 0.0:
        return 0.0
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if gap(mid) > 0.0 else (low, mid)
    x, z = -R + speed_mps * low, r - 0.5 * g * low * low  # the centre, from the far edge's height
    normal = np.array([x - R, z]) / r
    velocity = np.array([speed_mps, -g * low])
    velocity -= min(0.0, float(velocity @ normal)) * normal
    return max(0.0, z + max(0.0, velocity[1]) ** 2 / (2.0 * g) - r)


def straight_roll_speed_mps(stimp_ft: float, distance_m: float) -> float:
    """The release speed that rolls `distance_m` on the flat at the stimpmeter's deceleration."""
    return math.sqrt(2.0 * stimp_decel_mps2(stimp_ft) * distance_m)


def straight_roll_drift_m(sim, bearing: float, *, start_m=None, distance_m: float = 3.0) -> tuple[float, float]:
    """(sideways drift, roll distance) of a ball released along `bearing` from `start_m` (the green's
    start) at `straight_roll_speed_mps`; drift > 0 = to the left."""
    d = unit(bearing)
    start = np.asarray(sim.green.start_m if start_m is None else start_m, float)
    result = sim.release(start, straight_roll_speed_mps(sim.green.stimp_ft, distance_m) * d)
    offset = result.final_position_m[:2] - start
    return float(d[0] * offset[1] - d[1] * offset[0]), float(offset @ d)


def strike_effective_mass_kg(sim) -> float:
    """The putter head's effective mass where its face meets the ball, along the aim: 1 / (j M^-1 j^T)
    for the face point's Jacobian j at the strike pose (swing 0), the ball's own dofs left out."""
    import mujoco

    m, d, s = sim.model, sim.data, sim.scene
    sim.reset(sim.swing_limits_radps[0], 0.0)
    d.qpos[s.swing_qpos] = 0.0
    mujoco.mj_forward(m, d)
    face = d.qpos[s.ball_qpos][:3] - [m.geom_size[s.ball_geom][0], 0.0, 0.0]  # aim +x: the ball's back
    jac = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jac, None, face, int(m.geom_bodyid[s.head_geom]))
    j = jac[0].copy()
    j[s.ball_qvel] = 0.0
    m_inv_j = np.zeros((1, m.nv))
    mujoco.mj_solveM(m, d, m_inv_j, j[None, :])
    return float(1.0 / (j @ m_inv_j[0]))


def strike_restitution(model) -> float:
    """The head-ball contact's coefficient of restitution from its direct-form solref (-k, -b) and
    constant impedance d: the closing x'' = -d (b x' + k x) rebounds with exp(-pi z / sqrt(1 - z^2)),
    z = d b / (2 sqrt(d k))."""
    k, b = -model.pair_solref[0]
    d_min, d_max = model.pair_solimp[0][:2]
    if k <= 0 or b < 0 or d_min != d_max:
        raise ValueError("the strike pair is not a direct-form contact of constant impedance")
    zeta = d_max * b / (2.0 * math.sqrt(d_max * k))
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))


def free_head_launch_ratio(sim) -> float:
    """Ball speed over head speed for a free head of the scene's effective mass M striking the ball
    (mass m) with the strike's restitution e: (1 + e) / (1 + m / M)."""
    ball_kg = float(sim.model.body_mass[sim.model.geom_bodyid[sim.scene.ball_geom]])
    return (1.0 + strike_restitution(sim.model)) / (1.0 + ball_kg / strike_effective_mass_kg(sim))


def watch_roll(sim, *, swing_radps: float | None = None, release_mps: float | None = None, bearing: float = 90.0,
               min_speed_mps: float = 0.05, window_s: float = 30.0) -> dict:
    """Step a putt's roll (Roll.step_sample, as `putt` steps it) a 10 ms sample at a time, after the
    stroke at `swing_radps` or a release in pure roll at `release_mps` from the green's start, until
    the ball is slower than `min_speed_mps` or `window_s` has passed. Returns per sample: times_s
    (since the launch), speed_mps (across the green), vertical_mps, spin_ratio (omega r / v about the
    axis of rolling: 1 = rolling), rise_m (the ball's bottom above the green), skidding (Roll.skidding)
    and positions_m (x, y); and launch_mps,
    head_speed_mps (nan for a release)."""
    import mujoco

    from putter.world.scene import PHASES

    m, d, s = sim.model, sim.data, sim.scene
    head_speed = float("nan")
    if swing_radps is not None:
        sim.stroke(swing_radps, bearing)
        head_speed = sim.head_speed_mps
    else:
        limit, sim.time_limit_s = sim.time_limit_s, 0.0  # the release returns after its first sample
        try:
            sim.release(sim.green.start_m, release_mps * unit(bearing))
        finally:
            sim.time_limit_s = limit
    radius = float(m.geom_size[s.ball_geom][0])
    t0, counts, rows = d.time, dict.fromkeys(PHASES, 0), []
    qpos, qvel = d.qpos[s.ball_qpos], d.qvel[s.ball_qvel]
    launch = float(np.hypot(*qvel[:2]))
    if swing_radps is not None:
        sim.roll.start()
    while True:
        omega = np.zeros(3)
        mujoco.mju_rotVecQuat(omega, qvel[3:6], qpos[3:7])
        speed = float(np.hypot(*qvel[:2]))
        axis = np.cross([0.0, 0.0, 1.0], [*qvel[:2], 0.0]) / max(speed, 1e-12)  # rolling forward spins about this
        rise = float(qpos[2]) - radius - float(sim.green.height_at(np.asarray(qpos[:2], float)))
        rows.append((d.time - t0, speed, float(omega @ axis) * radius / max(speed, 1e-12), rise, sim.roll.skidding,
                     qpos[:2].copy(), float(qvel[2])))
        if speed < min_speed_mps or d.time - t0 >= window_s:
            break
        sim.roll.step_sample(counts)
    t, v, spin, rise, skid, xy, vz = (np.array(c) for c in zip(*rows))
    return {"times_s": t, "speed_mps": v, "spin_ratio": spin, "rise_m": rise, "skidding": skid.astype(bool),
            "positions_m": xy, "vertical_mps": vz,
            "launch_mps": launch, "head_speed_mps": head_speed}


def fine_launch_slopes(sim, *, around_radps: float, bearing: float, points: int = 11,
                       span: float = 0.01) -> np.ndarray:
    """The launch speed's slope against the swing (m/s per rad/s) between neighbouring swings of
    `points` across +-`span`/2 of `around_radps`: strokes a thousandth apart, finer than a learner's
    corrections, where a contact stepped on a fixed grid would show as jumps. (The launch is read
    when the contact ends, on the strike's step grid: the green's friction over one strike step
    moves the reading by 0.4 mm/s, a tenth of the rise between these strokes.)"""
    swings = around_radps * (1.0 + np.linspace(-span / 2, span / 2, points))
    speeds = []
    for swing in swings:
        sim.stroke(float(swing), bearing)
        speeds.append(float(np.hypot(*sim.data.qvel[sim.scene.ball_qvel][:2])))
    return np.diff(speeds) / np.diff(swings)


def skid_friction(watched: dict, *, gravity_mps2: float = 9.81) -> dict:
    """The skid of a stroke's `watch_roll`, up to its last skidding sample: `deceleration_mps2`, the
    speed it lost across the green over its time; and `friction`, that loss over the normal impulse
    per unit mass the green gave it. A ball launched upward (vertical_mps > 0) presses on the green
    with less than its weight until it lands, so Coulomb's law of a sliding sphere reads
    speed lost = mu (g T + vz(T) - vz(0)), and `friction` is the mu it slid with."""
    last = int(np.argmin(watched["skidding"])) - 1
    t, v, vz = watched["times_s"], watched["speed_mps"], watched["vertical_mps"]
    lost_mps, duration_s = float(v[0] - v[last]), float(t[last] - t[0])
    normal_impulse_mps = gravity_mps2 * duration_s + float(vz[last] - vz[0])
    return {"deceleration_mps2": lost_mps / duration_s, "friction": lost_mps / normal_impulse_mps}


def incline_rolls_m(slope: float, *, speed_mps: float, stimp_ft: float = 10.0) -> tuple[float, float]:
    """(uphill, downhill) roll distances of a ball released in pure roll at `speed_mps` straight up
    and straight down a plane of `slope` (sloped_green on a 2 x 12 m strip), to where it stops."""
    from putter.world.sim import PuttSimulator

    sim = PuttSimulator(sloped_green(slope, size_m=(2.0, 12.0), stimp_ft=stimp_ft))
    rolls = []
    for start, velocity in (((1.0, 1.0), (0.0, speed_mps)), ((1.0, 11.0), (0.0, -speed_mps))):
        result = sim.release(start, velocity)
        rolls.append(float(np.hypot(*(result.final_position_m[:2] - start))))
    return rolls[0], rolls[1]


def rolling_sphere_rolls_m(slope: float, *, speed_mps: float, flat_decel_mps2: float,
                           gravity_mps2: float = 9.81) -> tuple[float, float]:
    """The closed form of `incline_rolls_m`: a solid sphere rolling on an incline of angle a against a
    rolling resistance that brakes it at `flat_decel_mps2` on the flat, 5/7 g mu, decelerates at
    5/7 g (sin a +- mu cos a) going up (+) and down (-), and rolls v^2 / (2 a)."""
    angle = math.atan(slope)
    mu = flat_decel_mps2 / (5.0 / 7.0 * gravity_mps2)
    up, down = (5.0 / 7.0 * gravity_mps2 * (math.sin(angle) * sign + mu * math.cos(angle)) for sign in (1.0, -1.0))
    return speed_mps**2 / (2 * up), speed_mps**2 / (2 * down)


# sloped_green's size for side_slope_roll: 5 m across the slope past the release, 2.5 m below it
SIDE_SLOPE_GREEN_M = (5.5, 3.5)
SIDE_SLOPE_RELEASE_M = (0.5, 2.5)  # 0.5 m below the shelf, released along +x, across the slope


def side_slope_roll(slope: float, *, speed_mps: float, stimp_ft: float = 10.0, settings=None):
    """A ball released in pure roll at `speed_mps` along +x, level across a plane of `slope` that
    rises along +y (sloped_green, SIDE_SLOPE_GREEN_M), from SIDE_SLOPE_RELEASE_M; the putt's result
    (a putter.world.sim.PuttResult; `settings`: the scene's, by default SceneSettings()). Its break is
    how far downhill (-y) of the release it stops."""
    from putter.world.scene import SceneSettings
    from putter.world.sim import PuttSimulator

    sim = PuttSimulator(sloped_green(slope, size_m=SIDE_SLOPE_GREEN_M, stimp_ft=stimp_ft),
                        settings=settings or SceneSettings())
    return sim.release(SIDE_SLOPE_RELEASE_M, (speed_mps, 0.0))


def rolling_sphere_side_roll_m(slope: float, *, speed_mps: float, flat_decel_mps2: float, times_s=None,
                               gravity_mps2: float = GRAVITY_MPS2) -> np.ndarray:
    """The reference for `side_slope_roll`, by integration: a point-mass solid sphere released
    rolling at `speed_mps` level across an incline of angle a, accelerated downhill by 5/7 g sin a
    and braked against its velocity by a rolling resistance of 5/7 g mu cos a, mu from the flat's
    deceleration as in `rolling_sphere_rolls_m` (scipy's DOP853 in the plane's coordinates, until
    the speed falls to 1 um/s; a ball stops on any slope under mu). Returns (along, break): the
    horizontal distances along the release and downhill of it, where it stops, or (n, 2) at each of
    `times_s` after the release (the stop after it has stopped)."""
    from scipy.integrate import solve_ivp

    angle = math.atan(slope)
    push, brake = 5.0 / 7.0 * gravity_mps2 * math.sin(angle), flat_decel_mps2 * math.cos(angle)

    def accelerate(_, state):  # state: along, downhill (both in the plane), their speeds
        speed = math.hypot(state[2], state[3])
        return [state[2], state[3], -brake * state[2] / speed, push - brake * state[3] / speed]

    def stopped(_, state):
        return math.hypot(state[2], state[3]) - 1e-6

    stopped.terminal, stopped.direction = True, -1
    path = solve_ivp(accelerate, (0.0, 10.0 * speed_mps / (brake - push)), [0.0, 0.0, speed_mps, 0.0],
                     method="DOP853", rtol=1e-11, atol=1e-12, events=stopped, dense_output=True)
    if path.status != 1:
        raise RuntimeError(f"the side-slope roll did not stop: {path.message}")
    stop_s = float(path.t_events[0][0])
    to_horizontal = np.array([1.0, math.cos(angle)])
    if times_s is None:
        return path.y_events[0][0][:2] * to_horizontal
    return path.sol(np.minimum(np.asarray(times_s, float), stop_s))[:2].T * to_horizontal
