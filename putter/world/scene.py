"""Compose the MuJoCo putting scene for a green: heightfield, cup, ball and putter arm.

The template `models/putting_green.xml` is loaded with `mujoco.MjSpec`, the
heightfield is sized to the green, the ball and arm are placed at the start,
and the heightfield's elevations (the green resampled, sunk under the cup) are
handed to the spec as an in-memory asset file before compiling. The cup is made
of boxes (`add_cup`): a round rim of regulation radius that the heightfield's
square grid cannot give.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from functools import lru_cache

import mujoco
import numpy as np

from putter.world.assets import SCENE_XML, STIMP_CALIBRATION
from putter.world.contact_plane import TangentPlane
from putter.world.greens import GreenError
from putter.world.rules import BALL_RADIUS_M, CUP_DEPTH_M, CUP_RADIUS_M

SWING_PIVOT_HEIGHT_M = 0.8
BACKSWING_RAD = 0.15
HFIELD_BASE_M = 0.1
ROLL_CONTACTS = ("hfield", "tangent_plane")
PLANE_PHYSICS = ("mujoco", "rolling_sphere")
# The scene's grid at most: a 20 x 20 m green at 1 cm cells (2002 x 2002 vertices; the thesis's is 5 x 7 m).
# Building it takes about SCENE_BYTES_PER_CELL bytes a cell at its peak (scripts/measure_scene_memory.py).
MAX_SCENE_CELLS = 4_100_000
SCENE_BYTES_PER_CELL = 64
PHASES = ("stroke", "strike", "roll", "plane", "skid")  # of a putt, each stepped as Scene.enter sets it


@dataclasses.dataclass(frozen=True)
class SceneSettings:
    """Numerical settings of the scene (DESIGN.md, "Green settings that worked")."""

    cell_m: float = 0.01
    # The stroke is integrated with the template's implicitfast (a stiff strike contact and a
    # velocity servo need implicit damping); the roll on the heightfield after separation (all of
    # it with roll_contact "hfield", near the cup with "tangent_plane") with this integrator.
    roll_integrator: str = "RK4"
    strike_timestep_s: float = 1e-4
    # A second, invisible copy of the heightfield turned 90 degrees, so that its triangle
    # diagonals run the other way: the sideways pushes from prism edges of the two copies
    # cancel, and straight rolls on the heightfield stay straight (docs/RESULTS.md, "Straight
    # rolls"). None: only when the roll is on the heightfield (roll_contact "hfield").
    crossed_hfield: bool | None = None
    cup_depth_m: float = CUP_DEPTH_M + 0.01
    # The cup's rim and wall are this many boxes round (add_cup): the rim is a regular polygon
    # whose sides are CUP_RADIUS_M from the centre, its corners 0.26 mm further at 32.
    cup_segments: int = 32
    # What the ball rolls on after the strike: "hfield" (the heightfields and the cup all the way),
    # or "tangent_plane" (putter/world/contact_plane.py: a plane kept tangent to the smooth green under
    # the ball, stepped with `plane_integrator` at `plane_timestep_s`, and the heightfields and the
    # cup again whenever the ball could come within `cup_zone_radius_m` of the hole during the next
    # 10 ms sample; a ball rolling on the green touches the cup only once its centre is inside the
    # rim, CUP_RADIUS_M from the hole: the zone keeps 11 mm more).
    roll_contact: str = "tangent_plane"
    plane_integrator: str = "RK4"
    plane_timestep_s: float = 0.01
    cup_zone_radius_m: float = 0.065
    # While the ball skids (from the strike until it rolls, putter.world.roll.Roll.skidding) the plane is
    # stepped with `skid_integrator` (None: `plane_integrator`) at this finer timestep: MuJoCo's soft
    # contact pushes a sliding ball off the ground, and at 10 ms steps that flings it up by millimetres
    # (docs/RESULTS.md, "Launch"). A skid stepped with implicitfast or Euler barely decelerates.
    skid_timestep_s: float = 0.0005
    skid_integrator: str | None = None
    # With "tangent_plane", the roll on the heightfields, which is then the roll in the cup zone, steps with
    # `roll_integrator` at this finer timestep: the ball's meeting with the rim's edge and the far wall lasts
    # a few milliseconds, and at 1 ms steps the capture speed is not converged (centred 1.81 m/s, against
    # 1.76 at 0.5 ms and 1.755 at 0.25 ms; docs/RESULTS.md, "Cup capture"). With "hfield" the whole roll
    # keeps the template's timestep, which its stimp calibration was made at.
    cup_timestep_s: float = 0.0005
    # With "tangent_plane", what moves the ball on the plane: "mujoco" (MuJoCo's contact with the plane, as
    # above) or "rolling_sphere" (putter/world/rolling_sphere.py: a rigid sphere flying and sliding over the
    # plane in substeps of `sphere_timestep_s`, and rolling in substeps of `sphere_roll_timestep_s`, without
    # MuJoCo; the cup zone stays MuJoCo's).
    plane_physics: str = "rolling_sphere"
    sphere_timestep_s: float = 0.0005
    sphere_roll_timestep_s: float = 0.002

    def __post_init__(self):
        if self.roll_contact not in ROLL_CONTACTS:
            raise ValueError(f"roll_contact: {self.roll_contact!r} is not one of {', '.join(ROLL_CONTACTS)}")
        if self.plane_physics not in PLANE_PHYSICS:
            raise ValueError(f"plane_physics: {self.plane_physics!r} is not one of {', '.join(PLANE_PHYSICS)}")
        if not (isinstance(self.cup_segments, int) and self.cup_segments >= 8):
            raise ValueError(f"cup_segments: {self.cup_segments!r} is not a whole number of at least 8")
        if self.crossed_hfield is None:
            object.__setattr__(self, "crossed_hfield", self.roll_contact == "hfield")


def calibration_of(settings: SceneSettings) -> str:
    """The stimp calibration table that `settings` roll with: its roll_contact's, or the rolling sphere's."""
    sphere = settings.roll_contact == "tangent_plane" and settings.plane_physics == "rolling_sphere"
    return "rolling_sphere" if sphere else settings.roll_contact


@lru_cache(maxsize=None)
def _stimp_table(calibration: str) -> tuple[np.ndarray, np.ndarray]:
    with open(STIMP_CALIBRATION, "rb") as f:
        table = tomllib.load(f)[calibration]
    return np.asarray(table["stimp_ft"], float), np.asarray(table["rolling_friction"], float)


def rolling_friction_for_stimp(stimp_ft: float, calibration: str | None = None) -> float:
    """Rolling friction giving `stimp_ft` on flat ground with the table `calibration` (`calibration_of`;
    None: the default settings'): log-log interpolation of its calibration table
    (scripts/calibrate_stimp.py); theory says mu_r = 7 r v^2 / (10 g d)."""
    stimp, mu = _stimp_table(calibration_of(SceneSettings()) if calibration is None else calibration)
    slope = np.diff(np.log(mu)) / np.diff(np.log(stimp))
    i = int(np.clip(np.searchsorted(stimp, stimp_ft) - 1, 0, len(stimp) - 2))
    return float(mu[i] * (stimp_ft / stimp[i]) ** slope[i])


def hole_aligned_axes(green, cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Grid axes (x, y) of `cell_m` spacing that cover the green and put a vertex exactly on the hole,
    so that the heightfield sunk under the cup has the same shape on every green."""
    axes = []
    for extent, hole in zip(green.size_m, green.hole_m):
        first = hole - np.ceil(hole / cell_m - 1e-9) * cell_m
        count = int(np.ceil((extent - first) / cell_m - 1e-9)) + 1
        axes.append(first + cell_m * np.arange(count))
    return axes[0], axes[1]


def _linear_weights(coordinates: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """For coordinates along an axis of `count` samples (clamped to its ends): the lower sample of each
    and the weight of the upper one."""
    clamped = np.clip(coordinates, 0.0, count - 1.0)
    lower = np.minimum(clamped.astype(int), count - 2)
    return lower, clamped - lower


def resample_heights(green, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """The green's heights bilinearly resampled at grid axes (x_m, y_m), points beyond its edges taking
    the edge's heights; rows along y. Bilinear interpolation on a grid of axes is separable: along y,
    then along x."""
    heights = green.heights_m
    src_rows, src_cols = heights.shape
    i, fy = _linear_weights(y_m / green.size_m[1] * (src_rows - 1), src_rows)
    j, fx = _linear_weights(x_m / green.size_m[0] * (src_cols - 1), src_cols)
    along_y = heights[i] * (1.0 - fy)[:, None] + heights[i + 1] * fy[:, None]
    return along_y[:, j] * (1.0 - fx) + along_y[:, j + 1] * fx


CUP_FLOOR_M = 0.02  # the thickness of the cup's floor (add_cup)
CUP_WALL_RGBA = (0.93, 0.93, 0.9, 1.0)


def cup_collar_m(cell_m: float) -> float:
    """How far beyond the rim the cup's collar reaches (add_cup): over every heightfield triangle
    that `sink_under_cup` tilts (its vertices lie within a cell's diagonal of the rim, and their
    triangles reach a diagonal further), with 1 mm to spare."""
    return 2.0 * math.sqrt(2.0) * cell_m + 0.002


def sink_under_cup(heights_m: np.ndarray, x_m, y_m, hole_m, *, cell_m: float, floor_m: float) -> None:
    """Lower to `floor_m` every vertex of every heightfield triangle that reaches inside the rim
    (all vertices within CUP_RADIUS_M and a cell's diagonal of the hole, and 1 mm), so that inside
    the rim the heightfield lies flat at `floor_m`, under the cup's floor."""
    dist2 = (x_m[None, :] - hole_m[0]) ** 2 + (y_m[:, None] - hole_m[1]) ** 2
    heights_m[dist2 <= (CUP_RADIUS_M + math.sqrt(2.0) * cell_m + 0.001) ** 2] = floor_m


def add_cup(spec: mujoco.MjSpec, surface: TangentPlane, hole_m, *, segments: int, depth_m: float,
            collar_m: float, **contact) -> list[str]:
    """Add a regulation cup at `hole_m` to `spec`'s world: `segments` sector boxes round it, each with
    its top in the green's tangent plane at its centre (`surface.surface`) and its inner top edge on
    the rim, CUP_RADIUS_M from the hole. The boxes overlap, so that together their inner faces make a
    regular polygon, the cup's wall, and their tops the green out to CUP_RADIUS_M + `collar_m`; they
    reach down below the floor, a box whose top is `depth_m` below the green at the hole. (Each box
    is square to the green, so on a slope s the wall leans by s times its depth.) The geoms take
    `contact` (condim, friction, solref); returns their names."""
    hole = np.asarray(hole_m, float)
    floor_m = surface.surface(*hole)[0] - depth_m
    half_width_m = (CUP_RADIUS_M + collar_m) * math.tan(math.pi / segments)
    half_height_m = 0.5 * (depth_m + CUP_FLOOR_M)
    names = []
    for k in range(segments):
        angle = 2.0 * math.pi * k / segments
        out = np.array([math.cos(angle), math.sin(angle), 0.0])
        centre = hole + (CUP_RADIUS_M + 0.5 * collar_m) * out[:2]
        height, slope_x, slope_y = surface.surface(*centre)
        normal = np.array([-slope_x, -slope_y, 1.0]) / math.sqrt(1.0 + slope_x**2 + slope_y**2)
        across = np.array([-out[1], out[0], 0.0])
        across -= (across @ normal) * normal
        across /= np.linalg.norm(across)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, np.column_stack([np.cross(across, normal), across, normal]).ravel())
        names.append(f"cup_wall_{k}")
        spec.worldbody.add_geom(
            name=names[-1], type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * collar_m, half_width_m, half_height_m],
            pos=[*centre, height] - half_height_m * normal, quat=quat, rgba=CUP_WALL_RGBA, **contact)
    reach_m = CUP_RADIUS_M + collar_m
    spec.worldbody.add_geom(name="cup_floor", type=mujoco.mjtGeom.mjGEOM_BOX, size=[reach_m, reach_m, 0.5 * CUP_FLOOR_M],
                            pos=[*hole, floor_m - 0.5 * CUP_FLOOR_M], rgba=CUP_WALL_RGBA, **contact)
    return [*names, "cup_floor"]


@dataclasses.dataclass
class Scene:
    """A compiled putting scene: the model plus the named indices the simulator needs."""

    model: mujoco.MjModel
    green: object
    rim_height_m: float  # the green's height at the hole
    floor_height_m: float  # the lowest point of the heightfield (sunk under the cup's floor)
    ball_start_m: np.ndarray
    arm_base_m: np.ndarray
    rolling_friction: float
    ball_qpos: slice
    ball_qvel: slice
    yaw_qpos: int
    swing_qpos: int
    swing_qvel: int
    swing_actuator: int
    direction_actuator: int
    strike_pair: int
    head_geom: int
    ball_geom: int
    stroke_integrator: int
    timestep_s: float
    strike_timestep_s: float
    roll_integrator: int
    surface_geoms: tuple[int, ...]  # the heightfield geoms and the cup's
    plane: TangentPlane | None = None  # with roll_contact "tangent_plane": the plane's placement ...
    plane_geom: int | None = None  # ... its geom ...
    plane_mocap: int | None = None  # ... and its mocap index
    plane_integrator: int | None = None
    skid_integrator: int | None = None
    plane_timestep_s: float | None = None
    cup_zone_radius_m: float | None = None
    skid_timestep_s: float | None = None
    roll_timestep_s: float | None = None  # the "roll" phase's: cup_timestep_s with the plane, else timestep_s
    plane_physics: str = "mujoco"  # SceneSettings', with a tangent plane (a heightfield roll has no plane)
    sphere_timestep_s: float | None = None
    sphere_roll_timestep_s: float | None = None

    def set_rolling_friction(self, model: mujoco.MjModel, rolling_friction: float) -> None:
        """The third friction component of the ball and of everything it rolls on."""
        surfaces = [*self.surface_geoms, *([] if self.plane_geom is None else [self.plane_geom])]
        model.geom_friction[[self.ball_geom, *surfaces], 2] = rolling_friction
        self.rolling_friction = rolling_friction

    def use_plane(self, model: mujoco.MjModel, on: bool) -> None:
        """Let the ball touch the tangent plane (on) or the heightfields (off)."""
        model.geom_contype[self.plane_geom] = model.geom_conaffinity[self.plane_geom] = int(on)
        for geom in self.surface_geoms:
            model.geom_contype[geom] = model.geom_conaffinity[geom] = int(not on)

    def enter(self, model: mujoco.MjModel, phase: str) -> None:
        """Set `model`'s integrator, timestep and ball contact for one of a putt's PHASES: "stroke"
        (the template's integrator and timestep), "strike" (the same integrator at the strike
        timestep), "roll" (the roll integrator at the roll timestep), all three on the heightfields, or "plane" (the
        plane's integrator and timestep, the ball on the tangent plane), or "skid" (the skid's
        integrator and timestep, on the plane)."""
        integrator, timestep_s = {
            "stroke": (self.stroke_integrator, self.timestep_s),
            "strike": (self.stroke_integrator, self.strike_timestep_s),
            "roll": (self.roll_integrator, self.roll_timestep_s),
            "plane": (self.plane_integrator, self.plane_timestep_s),
            "skid": (self.skid_integrator, self.skid_timestep_s),
        }[phase]
        model.opt.integrator, model.opt.timestep = integrator, timestep_s
        if self.plane is not None and self.plane_physics == "mujoco":  # the rolling sphere leaves MuJoCo's plane off
            self.use_plane(model, phase in ("plane", "skid"))

    def phase_of(self, model: mujoco.MjModel) -> str:
        """The PHASE that `enter` set `model` for, read back from its settings: on the plane the skid or
        the roll by their timesteps; on the heightfields the roll (its integrator and timestep), the
        stroke (the template's timestep) or else the strike (its timestep, or a strike step that
        putter.world.sim cuts short at the touch)."""
        if self.plane is not None and bool(model.geom_contype[self.plane_geom]):
            return "skid" if model.opt.timestep == self.skid_timestep_s else "plane"
        if model.opt.integrator == self.roll_integrator and model.opt.timestep == self.roll_timestep_s:
            return "roll"
        return "stroke" if model.opt.timestep == self.timestep_s else "strike"

    def ball_rest_height(self, xy) -> float:
        return float(self.green.height_at(np.asarray(xy, float))) + BALL_RADIUS_M


def _elevations_file(hfield, file_name: str, normalised: np.ndarray) -> bytes:
    """Point `hfield` at a MuJoCo heightfield file of `normalised` (rows along y, min 0 and max 1,
    or all 0) and return the file's bytes, for the spec's assets: int32 rows and columns, then the
    float32 elevations. MuJoCo rescales a file's elevations to 0-1, which leaves these as they
    are; the spec's `userdata` would take the same values, but converts them one by one (10 ms
    for a 5 x 7 m green)."""
    hfield.nrow = hfield.ncol = 0  # from the file
    hfield.userdata = []
    hfield.file = file_name
    return np.array(normalised.shape, np.int32).tobytes() + normalised.astype(np.float32).tobytes()


def _add_crossed_twin(spec: mujoco.MjSpec, green_geom, normalised: np.ndarray) -> bytes:
    """Add the same surface as a heightfield turned +90 deg about z: twin[r, c] = heights[c, ncol-1-r].
    Returns its elevation file's bytes."""
    size = spec.hfield("green").size
    twin = spec.add_hfield(name="green_crossed", size=[size[1], size[0], size[2], size[3]])
    spec.worldbody.add_geom(
        name="green_crossed", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="green_crossed",
        pos=green_geom.pos, quat=[np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)], rgba=[0, 0, 0, 0],
        condim=green_geom.condim, friction=green_geom.friction, solref=green_geom.solref)
    return _elevations_file(twin, "green_crossed.bin", np.ascontiguousarray(normalised.T[::-1, :]))


def check_scene_size(green, cell_m: float) -> None:
    """Raise GreenError (naming the green's sidecar and size_m) if its grid at `cell_m` has more than
    MAX_SCENE_CELLS cells; computed from the sizes, before anything is allocated."""
    columns, rows = (int(np.ceil(extent / cell_m)) + 2 for extent in green.size_m)
    if columns * rows > MAX_SCENE_CELLS:
        where = green.source if green.source is not None else f"<green {green.name!r}>"
        raise GreenError(f"{where}: size_m: {green.size_m[0]:g} x {green.size_m[1]:g} m at {cell_m:g} m cells is "
                         f"{columns * rows} scene cells, more than {MAX_SCENE_CELLS} (building it would take about "
                         f"{columns * rows * SCENE_BYTES_PER_CELL / 2**30:.1f} GiB)")


def build_scene(green, settings: SceneSettings = SceneSettings()) -> Scene:
    """Compile the putting scene for `green` (a putter.world.greens.Green)."""
    check_scene_size(green, settings.cell_m)
    x_m, y_m = hole_aligned_axes(green, settings.cell_m)
    heights = resample_heights(green, x_m, y_m)
    surface = TangentPlane(heights.copy(), x_m, y_m)  # the smooth green, before the cup sinks it
    plane = surface if settings.roll_contact == "tangent_plane" else None
    rim_m = surface.surface(*green.hole_m)[0]
    sink_under_cup(heights, x_m, y_m, green.hole_m, cell_m=settings.cell_m,
                   floor_m=rim_m - settings.cup_depth_m - CUP_FLOOR_M)
    low_m, high_m = float(heights.min()), float(heights.max())
    span_m = max(high_m - low_m, 1e-6)

    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    hfield = spec.hfield("green")
    hfield.size = [(x_m[-1] - x_m[0]) / 2, (y_m[-1] - y_m[0]) / 2, span_m, HFIELD_BASE_M]
    normalised = (heights - low_m) / span_m
    assets = {"green.bin": _elevations_file(hfield, "green.bin", normalised)}
    green_geom = spec.geom("green")
    green_geom.pos = [(x_m[0] + x_m[-1]) / 2, (y_m[0] + y_m[-1]) / 2, low_m]
    if settings.crossed_hfield:
        assets["green_crossed.bin"] = _add_crossed_twin(spec, green_geom, normalised)
    spec.assets = assets

    mu_roll = rolling_friction_for_stimp(green.stimp_ft, calibration_of(settings))
    contact = dict(condim=green_geom.condim, solref=green_geom.solref,
                   friction=[green_geom.friction[0], green_geom.friction[1], mu_roll])
    cup_geoms = add_cup(spec, surface, green.hole_m, segments=settings.cup_segments, depth_m=settings.cup_depth_m,
                        collar_m=cup_collar_m(settings.cell_m), **contact)
    for name in ("ball", *(g.name for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_HFIELD)):
        friction = spec.geom(name).friction
        spec.geom(name).friction = [friction[0], friction[1], mu_roll]

    start_z = float(green.height_at(np.asarray(green.start_m, float))) + BALL_RADIUS_M
    ball_start = np.array([green.start_m[0], green.start_m[1], start_z])
    arm_base = ball_start + np.array([0.0, 0.0, SWING_PIVOT_HEIGHT_M])
    spec.body("yaw_base").pos = arm_base.tolist()
    if plane is not None:
        body = spec.worldbody.add_body(name="contact_plane", mocap=True, pos=(ball_start - [0, 0, BALL_RADIUS_M]).tolist())
        # compiled touchable, so that its body passes the broad phase; Scene.use_plane switches it
        body.add_geom(name="contact_plane", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1], group=3,
                      condim=green_geom.condim, solref=green_geom.solref, friction=spec.geom("green").friction)

    model = spec.compile()

    ball_joint = model.joint("ball")
    qpos0, qvel0 = ball_joint.qposadr[0], ball_joint.dofadr[0]
    scene = Scene(
        model=model,
        green=green,
        rim_height_m=rim_m,
        floor_height_m=low_m,
        ball_start_m=ball_start,
        arm_base_m=arm_base,
        rolling_friction=mu_roll,
        ball_qpos=slice(qpos0, qpos0 + 7),
        ball_qvel=slice(qvel0, qvel0 + 6),
        yaw_qpos=int(model.joint("yaw").qposadr[0]),
        swing_qpos=int(model.joint("swing").qposadr[0]),
        swing_qvel=int(model.joint("swing").dofadr[0]),
        swing_actuator=model.actuator("swing").id,
        direction_actuator=model.actuator("direction").id,
        strike_pair=0,
        head_geom=model.geom("head").id,
        ball_geom=model.geom("ball").id,
        stroke_integrator=int(model.opt.integrator),
        timestep_s=float(model.opt.timestep),
        strike_timestep_s=settings.strike_timestep_s,
        roll_integrator=_integrator(settings.roll_integrator),
        roll_timestep_s=float(model.opt.timestep) if plane is None else settings.cup_timestep_s,
        surface_geoms=(*(int(g) for g in np.flatnonzero(model.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD)),
                       *(model.geom(name).id for name in cup_geoms)),
        **({} if plane is None else dict(
            plane=plane, plane_geom=model.geom("contact_plane").id,
            plane_mocap=int(model.body("contact_plane").mocapid[0]),
            plane_integrator=_integrator(settings.plane_integrator), plane_timestep_s=settings.plane_timestep_s,
            skid_integrator=_integrator(settings.skid_integrator or settings.plane_integrator),
            cup_zone_radius_m=settings.cup_zone_radius_m, skid_timestep_s=settings.skid_timestep_s,
            plane_physics=settings.plane_physics, sphere_timestep_s=settings.sphere_timestep_s,
            sphere_roll_timestep_s=settings.sphere_roll_timestep_s)),
    )
    if plane is not None:
        scene.use_plane(model, False)
    return scene


def _integrator(name: str) -> int:
    return int(getattr(mujoco.mjtIntegrator, f"mjINT_{name.upper()}"))
