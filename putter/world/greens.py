"""Green assets: a heightfield file plus a TOML sidecar, loaded and validated.

Sidecar format (all lengths in metres, green coordinates: origin at the
green's lower-left corner, x across the width, y along the length):

    name = "single_hill"              # optional; defaults to the file stem
    heightfield = "single_hill.png"   # relative to the sidecar; .png or .npy
    size_m = [5.0, 7.0]               # (x width, y length) covered by the heightfield
    height_scale_m = 0.25             # PNG value 65535 -> this height; for .npy a multiplier (usually 1.0)
    start_m = [1.5, 1.0]
    hole_m = [3.5, 6.0]
    stimp_ft = 10.0                   # grass speed: stimpmeter roll in feet
    notes = "..."                     # optional
    outline_m = [[x, y], ...]         # optional polygon (closed implicitly); default: the rectangle

Heightfield orientation: PNG row 0 (the image top) is the far end y = size_m[1],
as on a map; a `.npy` array and `Green.heights_m` have row 0 at y = 0. A PNG
must be 16-bit grayscale; a `.npy` holds finite heights in metres.

Limits (checked from the file's header, before its pixels are read): at most
MAX_HEIGHTFIELD_PIXELS pixels, sides of at most MAX_SIDE_M, heights within
±MAX_ABS_HEIGHT_M (the scene bounds its own grid: putter.world.scene.MAX_SCENE_CELLS).

Every load error is a `GreenError` with a one-line message
"<sidecar path>: <field>: <problem>".
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from controllers.toml_file import TomlFileError, read_toml
from putter.world.assets import GREENS_DIR
from putter.world.rules import BALL_DIAMETER_M, CUP_RADIUS_M


# The hole is carved into the heightfield: keep the cup this far clear of the edge.
HOLE_EDGE_MARGIN_M = 0.05
HOLE_MIN_EDGE_DISTANCE_M = CUP_RADIUS_M + HOLE_EDGE_MARGIN_M
START_MIN_HOLE_DISTANCE_M = CUP_RADIUS_M + BALL_DIAMETER_M  # the ball sits clear of the cup's rim
STIMP_RANGE_FT = (4.0, 18.0)  # from the slowest greens to beyond the fastest tournament ones
MAX_SIDE_M = 40.0  # longer than the longest putts holed on tour (about 30 m)
# 10 M pixels: 80 MB as float64 heights; a 1 cm grid of 1000 m^2, finer than the scene's largest grid.
MAX_HEIGHTFIELD_PIXELS = 10_000_000
MAX_ABS_HEIGHT_M = 10.0  # ten times the thesis's tallest hill (1 m); greens rise a metre or two
NPY_DTYPE_KINDS = "iuf"  # integer or floating heights

PNG_MAX_VALUE = 65535
PNG_16BIT_GRAY_MODES = ("I;16", "I;16B", "I;16L", "I")
HEIGHTFIELD_FORMATS = ("png", "npy")

REQUIRED_FIELDS = ("heightfield", "size_m", "height_scale_m", "start_m", "hole_m", "stimp_ft")


class GreenError(ValueError):
    """A green asset is invalid; message: "<path>: <field>: <problem>"."""


def _error(where: object, field: str, problem: object) -> GreenError:
    one_line = " ".join(str(problem).split())
    return GreenError(f"{where}: {field}: {one_line}")


@dataclass(frozen=True, eq=False)
class Green:
    """A validated putting green; heights_m row i is y = i*L/(n_rows-1), column j is x = j*W/(n_cols-1)."""

    name: str
    heights_m: np.ndarray
    size_m: tuple[float, float]
    start_m: tuple[float, float]
    hole_m: tuple[float, float]
    stimp_ft: float
    outline_m: np.ndarray | None = None
    source: Path | None = None
    notes: str = ""

    def __post_init__(self):
        where = self.source if self.source is not None else f"<green {self.name!r}>"
        heights = np.array(self.heights_m, dtype=np.float64)
        if heights.ndim != 2 or min(heights.shape) < 2:
            raise _error(where, "heightfield", f"needs a 2-D grid of at least 2x2, got shape {heights.shape}")
        if heights.size > MAX_HEIGHTFIELD_PIXELS:
            raise _error(where, "heightfield", f"{heights.shape[1]} x {heights.shape[0]} grid has {heights.size} "
                         f"points, more than {MAX_HEIGHTFIELD_PIXELS}")
        n_bad = int(np.count_nonzero(~np.isfinite(heights)))
        if n_bad:
            raise _error(where, "heightfield", f"{n_bad} non-finite heights (NaN or inf)")
        peak_m = float(np.abs(heights).max())
        if peak_m > MAX_ABS_HEIGHT_M:
            raise _error(where, "heightfield", f"heights reach {peak_m:.6g} m; they must lie within "
                         f"+-{MAX_ABS_HEIGHT_M:g} m (check height_scale_m)")
        heights.flags.writeable = False
        object.__setattr__(self, "heights_m", heights)
        size = _pair(self.size_m)
        if not all(0 < v <= MAX_SIDE_M for v in size):
            raise _error(where, "size_m", f"{size}: each side must be positive and at most {MAX_SIDE_M:g} m")
        object.__setattr__(self, "size_m", size)
        low, high = STIMP_RANGE_FT
        if not (math.isfinite(self.stimp_ft) and low <= self.stimp_ft <= high):
            raise _error(where, "stimp_ft", f"{self.stimp_ft} must lie in [{low:g}, {high:g}] ft, the stimpmeter "
                         "readings of real greens")
        object.__setattr__(self, "stimp_ft", float(self.stimp_ft))
        if self.outline_m is not None:
            object.__setattr__(self, "outline_m", _checked_outline(self.outline_m, size, where))
        for field in ("start_m", "hole_m"):
            point = _pair(getattr(self, field))
            if not self.contains(point):
                raise _error(where, field, f"{point} lies off the green")
            object.__setattr__(self, field, point)
        if self.putt_length_m < START_MIN_HOLE_DISTANCE_M:
            raise _error(where, "start_m", f"{self.start_m} is {self.putt_length_m:.3f} m from the hole; the ball "
                         f"needs {START_MIN_HOLE_DISTANCE_M:.3f} m to sit clear of the cup")
        edge_m = self.edge_distance_m(self.hole_m)
        if edge_m < HOLE_MIN_EDGE_DISTANCE_M:
            raise _error(where, "hole_m", f"{self.hole_m} is {edge_m:.3f} m from the edge, "
                         f"closer than {HOLE_MIN_EDGE_DISTANCE_M:.3f} m (cup radius + margin)")

    @property
    def putt_length_m(self) -> float:
        """Straight-line distance from the start to the hole."""
        return math.dist(self.start_m, self.hole_m)

    def _polygon(self) -> np.ndarray:
        if self.outline_m is not None:
            return self.outline_m
        width, length = self.size_m
        return np.array([[0.0, 0.0], [width, 0.0], [width, length], [0.0, length]])

    def contains(self, xy) -> np.ndarray | bool:
        """True where a point (..., 2) is on the green: inside the outline, or the rectangle."""
        xy = np.asarray(xy, dtype=np.float64)
        x, y = xy[..., 0], xy[..., 1]
        if self.outline_m is None:
            width, length = self.size_m
            inside = (x >= 0) & (x <= width) & (y >= 0) & (y <= length)
        else:
            inside = np.zeros(x.shape, dtype=bool)
            poly = self.outline_m
            with np.errstate(divide="ignore", invalid="ignore"):
                for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0)):
                    crosses = (y1 > y) != (y2 > y)
                    inside ^= crosses & (x < x1 + (y - y1) * (x2 - x1) / (y2 - y1))
        return bool(inside) if inside.ndim == 0 else inside

    def edge_distance_m(self, xy) -> np.ndarray | float:
        """Distance (m) from a point (..., 2) to the green's edge (outline or rectangle)."""
        xy = np.asarray(xy, dtype=np.float64)
        poly = self._polygon()
        dist = np.full(xy.shape[:-1], np.inf)
        for a, b in zip(poly, np.roll(poly, -1, axis=0)):
            ab = b - a
            t = np.clip(((xy - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
            dist = np.minimum(dist, np.linalg.norm(xy - (a + t[..., None] * ab), axis=-1))
        return float(dist) if dist.ndim == 0 else dist

    def gradient_at(self, xy) -> tuple[float, float]:
        """(dh/dx, dh/dy) of the bilinear surface at one point, by central differences one grid cell wide."""
        n_rows, n_cols = self.heights_m.shape
        step = min(self.size_m[0] / (n_cols - 1), self.size_m[1] / (n_rows - 1))
        x, y = _pair(xy)
        return tuple(float(self.height_at((x + dx, y + dy)) - self.height_at((x - dx, y - dy))) / (2 * step)
                     for dx, dy in ((step, 0.0), (0.0, step)))

    def slope_at(self, xy) -> float:
        """Steepest slope (rise over run) of the bilinear surface at one point (`gradient_at`)."""
        return float(math.hypot(*self.gradient_at(xy)))

    def height_at(self, xy) -> np.ndarray | float:
        """Bilinear height (m) at points (..., 2); points off the grid take the nearest edge value."""
        xy = np.asarray(xy, dtype=np.float64)
        n_rows, n_cols = self.heights_m.shape
        col = np.clip(xy[..., 0] / self.size_m[0] * (n_cols - 1), 0, n_cols - 1)
        row = np.clip(xy[..., 1] / self.size_m[1] * (n_rows - 1), 0, n_rows - 1)
        j = np.minimum(col.astype(int), n_cols - 2)
        i = np.minimum(row.astype(int), n_rows - 2)
        fx, fy = col - j, row - i
        h = self.heights_m
        z = ((1 - fy) * ((1 - fx) * h[i, j] + fx * h[i, j + 1])
             + fy * ((1 - fx) * h[i + 1, j] + fx * h[i + 1, j + 1]))
        return float(z) if z.ndim == 0 else z


def _pair(value) -> tuple[float, float]:
    x, y = (float(v) for v in value)
    return (x, y)


def _checked_outline(outline, size_m, where) -> np.ndarray:
    poly = np.array(outline, dtype=np.float64)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3 or not np.isfinite(poly).all():
        raise _error(where, "outline_m", f"needs at least 3 finite [x, y] points, got shape {poly.shape}")
    off = (poly < 0).any(axis=1) | (poly[:, 0] > size_m[0]) | (poly[:, 1] > size_m[1])
    if off.any():
        point = tuple(float(v) for v in poly[off.argmax()])
        raise _error(where, "outline_m", f"point {point} lies outside the {size_m[0]} x {size_m[1]} m heightfield")
    poly.flags.writeable = False
    return poly


# ---- loading ---------------------------------------------------------------

def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_pair(value) -> bool:
    return isinstance(value, list) and len(value) == 2 and all(map(_is_number, value))


_FIELD_KINDS = {
    "name": (lambda v: isinstance(v, str), "a string"),
    "notes": (lambda v: isinstance(v, str), "a string"),
    "heightfield": (lambda v: isinstance(v, str), "a file name"),
    "size_m": (_is_pair, "[x, y] (two numbers)"),
    "height_scale_m": (_is_number, "a finite number"),
    "start_m": (_is_pair, "[x, y] (two numbers)"),
    "hole_m": (_is_pair, "[x, y] (two numbers)"),
    "stimp_ft": (_is_number, "a finite number"),
    "outline_m": (lambda v: isinstance(v, list) and all(map(_is_pair, v)), "a list of [x, y] points"),
}


def _check_grid_size(path: Path, where, width: int, height: int) -> None:
    """Refuse a heightfield of more than MAX_HEIGHTFIELD_PIXELS, from the size its header states."""
    if width * height > MAX_HEIGHTFIELD_PIXELS:
        raise _error(where, "heightfield", f"{path.name} is {width} x {height} = {width * height} pixels, more "
                     f"than {MAX_HEIGHTFIELD_PIXELS} (it would take {width * height * 8 / 2**30:.1f} GiB as heights)")


def _read_png(path: Path, where) -> np.ndarray:
    try:
        with warnings.catch_warnings():  # the pixel limit below is far under Pillow's bomb warning
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as image:  # reads the header only
                mode, fmt = image.mode, image.format
                # Pillow reports 16-bit grayscale as I;16 (older versions: I); the IHDR bit depth (byte 24) settles it.
                with open(path, "rb") as f:
                    bit_depth = f.read(25)[24] if fmt == "PNG" else None
                if mode not in PNG_16BIT_GRAY_MODES or bit_depth != 16:
                    raise _error(where, "heightfield", f"{path.name} is {fmt} mode {mode!r} with bit depth "
                                 f"{bit_depth}, need a 16-bit grayscale PNG")
                _check_grid_size(path, where, *image.size)
                image.load()
                values = np.asarray(image, dtype=np.float64)
    except (OSError, SyntaxError, ValueError, EOFError, Image.DecompressionBombError) as exc:
        if isinstance(exc, GreenError):
            raise
        raise _error(where, "heightfield", f"{path.name} cannot be read: {exc}") from exc
    return values[::-1] / PNG_MAX_VALUE


def _read_npy(path: Path, where) -> np.ndarray:
    """A 2-D array of integer or floating heights, its shape and dtype checked from the header before the
    data is read."""
    fmt = np.lib.format
    try:
        with open(path, "rb") as file:
            version = fmt.read_magic(file)
            if version not in ((1, 0), (2, 0)):
                raise ValueError(f"npy format version {version[0]}.{version[1]}, need 1.0 or 2.0")
            read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, _, dtype = read_header(file)
            if dtype.kind not in NPY_DTYPE_KINDS or dtype.hasobject:
                raise _error(where, "heightfield", f"{path.name} holds dtype {dtype}, need integer or floating "
                             "heights")
            if len(shape) != 2:
                raise _error(where, "heightfield", f"{path.name} has shape {shape}, need a 2-D grid")
            _check_grid_size(path, where, shape[1], shape[0])
            file.seek(0)
            values = fmt.read_array(file, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        if isinstance(exc, GreenError):
            raise
        raise _error(where, "heightfield", f"{path.name} cannot be read: {exc}") from exc
    n_bad = int(np.count_nonzero(~np.isfinite(values)))
    if n_bad:
        raise _error(where, "heightfield", f"{path.name} has {n_bad} non-finite values (NaN or inf)")
    return values.astype(np.float64)


def load_green(path: str | Path) -> Green:
    """Load and validate a green from its TOML sidecar."""
    where = path
    path = Path(path)
    try:
        table = read_toml(path)
    except TomlFileError as exc:
        raise _error(where, "sidecar" if exc.field == "file" else exc.field, exc.problem) from None

    unknown = sorted(set(table) - set(_FIELD_KINDS))
    if unknown:
        raise _error(where, unknown[0], f"unknown field (known: {', '.join(_FIELD_KINDS)})")
    for key in REQUIRED_FIELDS:
        if key not in table:
            raise _error(where, key, "missing required field")
    for key, value in table.items():
        is_valid, expected = _FIELD_KINDS[key]
        if not is_valid(value):
            raise _error(where, key, f"expected {expected}, got {value!r}")
    if table["height_scale_m"] <= 0:
        raise _error(where, "height_scale_m", f"{table['height_scale_m']} must be positive")

    heightfield = path.parent / table["heightfield"]
    if not heightfield.is_file():
        raise _error(where, "heightfield", f"file {table['heightfield']!r} not found next to the sidecar")
    readers = {".png": _read_png, ".npy": _read_npy}
    if heightfield.suffix.lower() not in readers:
        raise _error(where, "heightfield", f"{heightfield.name}: expected a .png or .npy file")
    with np.errstate(over="ignore"):  # an overflow gives inf, refused by Green
        heights_m = readers[heightfield.suffix.lower()](heightfield, where) * table["height_scale_m"]

    return Green(
        name=table.get("name", path.stem),
        heights_m=heights_m,
        size_m=table["size_m"],
        start_m=table["start_m"],
        hole_m=table["hole_m"],
        stimp_ft=table["stimp_ft"],
        outline_m=table.get("outline_m"),
        source=path,
        notes=table.get("notes", ""),
    )


# ---- saving ----------------------------------------------------------------

def _toml_str(text: str) -> str:
    return json.dumps(text).replace("\x7f", "\\u007f")


def _toml_pair(pair) -> str:
    return f"[{float(pair[0])!r}, {float(pair[1])!r}]"


def save_green(green: Green, sidecar_path: str | Path, *, heightfield_format: str = "png") -> Path:
    """Write the sidecar and its heightfield (same stem, .png or .npy) next to it; return the sidecar path.

    PNG quantises heights to 16 bits with height_scale_m = the maximum height (1 m when flat);
    .npy stores metres with height_scale_m = 1.
    """
    if heightfield_format not in HEIGHTFIELD_FORMATS:
        raise ValueError(f"heightfield_format: {heightfield_format!r} is not one of {HEIGHTFIELD_FORMATS}")
    sidecar_path = Path(sidecar_path)
    sidecar_path.parent.mkdir(parents=True, exist_ok=True)
    heightfield = sidecar_path.with_suffix(f".{heightfield_format}")
    heights = green.heights_m
    if heightfield_format == "png":
        if heights.min() < 0:
            raise _error(heightfield, "heights_m", f"minimum {heights.min():.4f} m is negative; a PNG "
                         "stores heights >= 0, use heightfield_format='npy'")
        scale_m = float(heights.max()) if heights.max() > 0 else 1.0
        values = np.round(heights[::-1] / scale_m * PNG_MAX_VALUE).astype(np.uint16)
        Image.fromarray(values).save(heightfield, compress_level=9)
    else:
        scale_m = 1.0
        np.save(heightfield, heights)

    lines = [
        f"name = {_toml_str(green.name)}",
        f"heightfield = {_toml_str(heightfield.name)}",
        f"size_m = {_toml_pair(green.size_m)}",
        f"height_scale_m = {scale_m!r}",
        f"start_m = {_toml_pair(green.start_m)}",
        f"hole_m = {_toml_pair(green.hole_m)}",
        f"stimp_ft = {float(green.stimp_ft)!r}",
    ]
    if green.notes:
        lines.append(f"notes = {_toml_str(green.notes)}")
    if green.outline_m is not None:
        lines += ["outline_m = ["] + [f"    {_toml_pair(p)}," for p in green.outline_m] + ["]"]
    sidecar_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return sidecar_path


# ---- finding greens --------------------------------------------------------

def bundled_greens() -> dict[str, Path]:
    """Bundled greens in models/greens: sidecar stem -> sidecar path."""
    return {path.stem: path for path in sorted(GREENS_DIR.glob("*.toml"))}


def resolve_green(name_or_path: str) -> Path:
    """Sidecar path for a bundled green name (e.g. "single_hill") or a path to a .toml file."""
    bundled = bundled_greens()
    if name_or_path in bundled:
        return bundled[name_or_path]
    path = Path(name_or_path)
    if path.suffix == ".toml" and path.is_file():
        return path
    raise _error(name_or_path, "green", f"neither a bundled green ({', '.join(bundled)}) nor an existing .toml file")


def as_green(green: "Green | str | Path") -> Green:
    """`green` itself, or the green a bundled name or a sidecar path names."""
    return green if isinstance(green, Green) else load_green(resolve_green(str(green)))
