"""The green's static picture: its surface mesh, outline, cup, start and hole, the arm's geoms, the
ball, and the green's info text, logged once per green under world/<g> (see putter.views.recording.recorder
for the entity paths).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from putter.views.recording.entities import path_part

ARM_BODIES = ("yaw_base", "arm")  # the order of PuttResult.arm_positions_m / arm_quats_wxyz
DISPLAY_CELL_M = 0.07  # the green mesh's cell (the physics grid is 1 cm); 0.3 MB for a 5 x 7 m green
CONTOUR_BAND_M = 0.01  # the mesh is shaded in bands of this height


def xyzw(quats_wxyz) -> np.ndarray:
    """MuJoCo's wxyz quaternions as Rerun's xyzw."""
    q = np.asarray(quats_wxyz, np.float32)
    return q[..., [1, 2, 3, 0]]


def _height_palette(u: np.ndarray) -> np.ndarray:
    """Low = dark green, high = pale yellow-green; u in [0, 1] -> (..., 3) floats in [0, 1]."""
    stops = np.array([[0.09, 0.30, 0.14], [0.16, 0.47, 0.20], [0.38, 0.63, 0.24], [0.70, 0.78, 0.36],
                      [0.93, 0.90, 0.58]])
    x = np.clip(u, 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    f = (x - i)[..., None]
    return stops[i] * (1 - f) + stops[i + 1] * f


def green_mesh(green, *, cell_m: float = DISPLAY_CELL_M):
    """(vertices, triangles, normals, colours) of the green's surface on a `cell_m` grid, coloured by
    height with 1 cm bands; triangles off the outline are left out."""
    width, length = green.size_m
    nx, ny = max(2, int(round(width / cell_m)) + 1), max(2, int(round(length / cell_m)) + 1)
    xs, ys = np.linspace(0.0, width, nx), np.linspace(0.0, length, ny)
    gx, gy = np.meshgrid(xs, ys)  # (ny, nx)
    z = np.asarray(green.height_at(np.stack([gx, gy], axis=-1)), float)
    dzdy, dzdx = np.gradient(z, ys, xs)
    normals = np.stack([-dzdx, -dzdy, np.ones_like(z)], axis=-1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    span = float(z.max() - z.min())
    u = (z - z.min()) / span if span > 1e-9 else np.full_like(z, 0.4)
    rgb = _height_palette(u)
    band = np.floor((z - z.min()) / CONTOUR_BAND_M).astype(int) % 2
    rgb = rgb * np.where(band == 1, 0.9, 1.0)[..., None]
    colors = np.concatenate([np.round(rgb * 255), np.full(z.shape + (1,), 255)], axis=-1).astype(np.uint8)
    vertices = np.stack([gx, gy, z], axis=-1).reshape(-1, 3).astype(np.float32)
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    tris = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    if green.outline_m is not None:
        flat = vertices[:, :2].astype(float)
        keep = np.asarray(green.contains(flat[tris].mean(axis=1)))
        tris = tris[keep]
    return (vertices, tris.astype(np.uint32), normals.reshape(-1, 3).astype(np.float32),
            colors.reshape(-1, 4))


def green_edge(green, *, lift_m: float = 0.004) -> np.ndarray:
    """The green's outline (or rectangle) as a closed 3D strip on the surface."""
    poly = green._polygon()
    points = []
    for p, q in zip(poly, np.roll(poly, -1, axis=0)):
        steps = max(1, int(np.ceil(np.hypot(*(q - p)) / 0.1)))
        points.append(p + (q - p) * np.linspace(0, 1, steps, endpoint=False)[:, None])
    xy = np.vstack(points + [poly[:1]])
    z = np.asarray(green.height_at(xy), float) + lift_m
    return np.column_stack([xy, z]).astype(np.float32)


def green_description(green, scene) -> str:
    """The green's info panel (markdown): name, stimp, size, start, hole, heights."""
    length = float(np.hypot(*np.subtract(green.hole_m, green.start_m)))
    heights = green.heights_m
    lines = [f"# {green.name}", "",
             f"* **stimp** {green.stimp_ft:g} ft (rolling friction {scene.rolling_friction:.5f})",
             f"* **size** {green.size_m[0]:g} x {green.size_m[1]:g} m"
             + (", curved outline" if green.outline_m is not None else ""),
             f"* **start** ({green.start_m[0]:g}, {green.start_m[1]:g}) m, **hole** ({green.hole_m[0]:g}, "
             f"{green.hole_m[1]:g}) m: a {length:.2f} m putt",
             f"* **heights** {heights.min():.3f} .. {heights.max():.3f} m (bands: 1 cm)"]
    if green.source is not None:
        lines.append(f"* **asset** `{Path(green.source).name}`")
    if green.notes:
        lines += ["", green.notes]
    lines += ["", "Outcomes: gold holed, red off green, blue short, magenta long."]
    return "\n".join(lines)


def log_green_static(rr, log, *, root: str, key: str, green, scene, offset_x_m: float) -> None:
    """Log everything static of one green under `root` (world/<key>) and its info text under info/<key>.
    `log` is the stream's `log`; `rr` the rerun module."""
    log(root, rr.Transform3D(translation=[offset_x_m, 0.0, 0.0]), static=True)
    log(root, rr.AnyValues(green_name=green.name, stimp_ft=float(green.stimp_ft),
                           size_m=list(map(float, green.size_m)), start_m=list(map(float, green.start_m)),
                           hole_m=list(map(float, green.hole_m)),
                           source=str(green.source) if green.source is not None else ""), static=True)
    vertices, triangles, normals, colors = green_mesh(green)
    log(f"{root}/green", rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                                   vertex_normals=normals, vertex_colors=colors), static=True)
    log(f"{root}/green/edge", rr.LineStrips3D([green_edge(green)], radii=0.006, colors=[(235, 235, 225)]),
        static=True)

    from putter.world.rules import BALL_RADIUS_M, CUP_RADIUS_M

    hole = np.asarray(green.hole_m, float)
    rim_z = float(scene.rim_height_m)
    angles = np.linspace(0.0, 2 * np.pi, 49)
    ring = np.stack([hole[0] + CUP_RADIUS_M * np.cos(angles), hole[1] + CUP_RADIUS_M * np.sin(angles),
                     np.full_like(angles, rim_z + 0.003)], axis=1)
    disc = np.vstack([[hole[0], hole[1], rim_z + 0.002], ring[:-1] - [0, 0, 0.001]])
    fan = np.array([[0, i, i % 48 + 1] for i in range(1, 49)], dtype=np.uint32)
    log(f"{root}/cup", rr.Mesh3D(vertex_positions=disc, triangle_indices=fan,
                                 albedo_factor=(15, 20, 15, 255)), static=True)
    log(f"{root}/cup/ring", rr.LineStrips3D([ring], radii=0.004, colors=[(250, 250, 250)]), static=True)
    start = np.asarray(scene.ball_start_m, float)
    log(f"{root}/start", rr.Points3D([start - [0, 0, BALL_RADIUS_M - 0.004]], radii=0.03, colors=[(250, 250, 250)],
                                     labels=["start"], show_labels=True), static=True)
    log(f"{root}/hole", rr.Points3D([[hole[0], hole[1], rim_z + 0.01]], radii=0.01, colors=[(255, 215, 0)],
                                    labels=[f"hole - {green.name}, stimp {green.stimp_ft:g} ft"],
                                    show_labels=True), static=True)
    _log_arm_geometry(rr, log, root, scene.model)
    radius = float(scene.model.geom_size[scene.ball_geom][0])
    log(f"{root}/ball/sphere", rr.Ellipsoids3D(half_sizes=[[radius] * 3], colors=[(255, 255, 255)],
                                               fill_mode="solid"), static=True)
    # the ball and arm at their start poses, so a green with no putt yet looks right
    log(f"{root}/ball", rr.Transform3D(translation=start, quaternion=[0, 0, 0, 1]), static=True)
    log(f"info/{key}", rr.TextDocument(green_description(green, scene), media_type="text/markdown"),
        static=True)


SURVEY_LIFT_M = 0.005  # the survey's points float this far above the surface, to be seen on it
SURVEY_ERROR_SCALE_M = 0.005  # a point this far above (below) the true surface is full red (blue)


def survey_points(green, survey) -> tuple[np.ndarray, np.ndarray]:
    """(positions (N, 3), colours (N, 3)) of a depth camera's map of `green` (an ElevationMap, its origin
    from the start): each cell at its surveyed height plus SURVEY_LIFT_M, coloured by its error against the
    green's own surface, white where none, red above and blue below it, full at SURVEY_ERROR_SCALE_M."""
    rows, columns = survey.heights_m.shape
    x, y = np.meshgrid(np.arange(columns) * survey.cell_m, np.arange(rows) * survey.cell_m, indexing="xy")
    xy = np.stack([x, y], axis=-1).reshape(-1, 2) + np.asarray(green.start_m, float) + survey.origin_m
    heights = survey.heights_m.reshape(-1)
    error = np.clip((heights - green.height_at(xy)) / SURVEY_ERROR_SCALE_M, -1.0, 1.0)
    fade = (255 * (1.0 - np.abs(error))).astype(np.uint8)
    colors = np.stack([np.where(error > 0, 255, fade), fade, np.where(error < 0, 255, fade)], axis=-1)
    return np.column_stack([xy, heights + SURVEY_LIFT_M]), colors


def log_survey_static(rr, log, *, root: str, green, survey) -> None:
    """Log the depth camera's map of `green` as static points at `root`/survey (survey_points)."""
    positions, colors = survey_points(green, survey)
    log(f"{root}/survey", rr.Points3D(positions, colors=colors, radii=0.25 * survey.cell_m), static=True)


def _log_arm_geometry(rr, log, root: str, model) -> None:
    """The arm bodies' geoms (boxes, cylinders, capsules, spheres), each in its body's frame."""
    import mujoco

    for body_name in ARM_BODIES:
        body = model.body(body_name).id
        for geom in np.nonzero(model.geom_bodyid == body)[0]:
            name = model.geom(geom).name or f"geom{geom}"
            size, rgba = model.geom_size[geom], model.geom_rgba[geom]
            color = [tuple(int(round(255 * c)) for c in rgba)]
            kind = model.geom_type[geom]
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                shape = rr.Boxes3D(half_sizes=[size], colors=color, fill_mode="solid")
            elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
                shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=color, fill_mode="solid")
            elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]],
                                      colors=color)
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color, fill_mode="solid")
            else:
                continue
            path = f"{root}/arm/{body_name}/{path_part(name)}"
            log(path, rr.Transform3D(translation=model.geom_pos[geom], quaternion=xyzw(model.geom_quat[geom])),
                static=True)
            log(path, shape, static=True)
