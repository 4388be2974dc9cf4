"""Rerun as the project's window: record putts and learning to a file, a viewer, or a served stream.

Three ways to record, from any command that calls `add_recording_arguments`
(`putter putt`, `putter train`, `putter experiment`); they can be combined:

* `--rerun PATH.rrd` saves to a file (open it with `rerun PATH.rrd` or `putter replay PATH.rrd`);
* `--rerun-connect [URL]` streams to a running viewer over gRPC
  (default `rerun+http://127.0.0.1:9876/proxy`, the port `rerun` listens on);
* `--rerun-serve [[HOST:]PORT]` serves a gRPC stream that a viewer connects to with
  `rerun rerun+http://HOST:PORT/proxy`. It binds to 127.0.0.1 (port 9876) unless a host is given on
  purpose (`--rerun-serve 0.0.0.0:9876`); from another machine, tunnel it:
  `ssh -L 9876:127.0.0.1:9876 server`, then `rerun rerun+http://127.0.0.1:9876/proxy`. When the
  run ends it keeps serving (the server buffers up to 1 GiB for late viewers) until Ctrl-C.
* `--rerun-every N` records one putt in N (putt indices 0, N, 2N, ...) and every holed putt;
  the learning curves (`log_learning`, about 1 kB a putt) keep every putt.

Without a flag nothing is recorded and nothing from Rerun is imported: this module imports
only numpy at import time, and `rerun` when a `Recorder` is opened.

Each `Recorder` owns its own `rerun.RecordingStream` (never the global one, and with a fresh
random recording id), so it is safe to open one per worker process. Open it *inside* the worker.

Entity paths
------------
Rerun's examples put 3D data under `world/`, plots under a few topic roots, and text logs
under their own root; poses are one `Transform3D` per body, flat (DESIGN.md, "Rerun").
`<g>` is the green's name made path-safe. A second green in the same recording gets its own
`world/<g>` and is laid out beside the first (+x, 1 m apart); the first sits at the origin, so
its world coordinates are green coordinates (x across, y along the green, z up, metres).

    world                                   static: Z-up view coordinates; outcome classes (AnnotationContext)
    world/<g>                               static: Transform3D (layout offset), AnyValues (name, stimp, ...)
    world/<g>/green                         static: Mesh3D of the surface (7 cm cells), coloured by height (1 cm bands)
    world/<g>/green/edge                    static: LineStrips3D, the green's outline
    world/<g>/cup                           static: Mesh3D, the cup's dark disc
    world/<g>/cup/ring                      static: LineStrips3D, the cup's rim (108 mm)
    world/<g>/start, world/<g>/hole         static: Points3D with labels
    world/<g>/arm/yaw_base, .../arm/arm     per sample: Transform3D of each arm body (MuJoCo xpos, xquat)
    world/<g>/arm/<body>/<geom>             static: the body's geoms (post, shaft, head) in its frame
    world/<g>/ball                          per sample: Transform3D (position, orientation)
    world/<g>/ball/sphere                   static: Ellipsoids3D, the ball
    world/<g>/putts/trajectory              per putt: LineStrips3D, class = outcome
    world/<g>/putts/launch                  per putt: Arrows3D, the launch velocity x 0.25 s, at launch
    world/<g>/putts/final                   per putt: Points3D at the final position, class = outcome
    info/<g>                                static: TextDocument, the green's name, stimp, size, start, hole
    putts/miss/{distance_m,bearing_deg}     per putt: Scalars (+ long / left)
    putts/launch/{speed_mps,direction_deg}  per putt: Scalars
    putts/command/{swing_radps,direction_deg} per putt: Scalars, the motor commands
    log/putts                               per putt: TextLog, command, outcome, rewards
    log/episodes                            per episode: TextLog
    learning/episode/putts                  per episode end: Scalars, putts per episode
    learning/episode/putts_so_far           per learning step: Scalars, putts in the current episode
    learning/reward/<part>                  per learning step: Scalars
    learning/fql/decision/<part>            per learning step: Scalars, the FQL's decision (global action)
    learning/fql/global_q/<part>            per learning step: Scalars, the global Q
    learning/command/<part>/anfis           per learning step: Scalars, the ANFIS command
    learning/command/<part>/desired         per learning step: Scalars, the desired command
    learning/truth_values/<part>            per learning step: BarChart, the state's normalised truth value per rule

Outcome classes (`OUTCOMES`): 1 holed, 2 off green, 3 short, 4 long (by the miss along the
start->hole line; a putt that times out is short or long too).

Timelines
---------
* `putt` (sequence): the putt index the caller passes (training: the global putt counter).
  Everything per putt and all learning data is on it. The blueprint opens on it, following the
  latest putt, and the 3D view shows every putt so far (a visible time range from the start).
* `sim_time` (duration): simulated time. It runs on across the recorded putts (each recorded putt
  starts `PUTT_GAP_S` after the previous one ended), so playing it back plays the strokes one
  after another. Ball poses are at the simulator's sample rate (100 Hz), arm poses at the samples
  where the arm moved (latest-at shows the pose in between exactly).
Wall-clock `log_time` and `log_tick` are turned off: a recording is deterministic.

Reading a recording back
------------------------
rerun-sdk's read-back API has moved between versions (`rerun.dataframe.load_recording`, then
`rerun.recording.load_recording`, deprecated in 0.32 for `rerun.experimental.RrdReader`), so
pyproject pins `rerun-sdk==0.41.*`. In 0.41 it is `rerun.chunk.RrdReader`:

    from rerun.chunk import RrdReader
    for chunk in RrdReader("run.rrd").stream():        # rerun.chunk.Chunk
        chunk.entity_path, chunk.is_static             # "/world/flat/ball", False
        batch = chunk.to_record_batch()                # pyarrow.RecordBatch
        batch.column("putt"), batch.column("Transform3D:translation")

`read_component(path, entity, component)` below wraps that. The `rerun` CLI checks files:
`rerun rrd verify FILE`, `rerun rrd stats FILE`, `rerun rrd print FILE`.

Cost: docs/RESULTS.md, "Recording with Rerun" (MB per putt and per training run, the slowdown).
"""

from __future__ import annotations

import argparse
import errno
import hashlib
import os
import re
import socket
import sys
import time
import uuid
from pathlib import Path
from urllib.parse import urlparse

import numpy as np

from putter.argument_types import positive_int

DEFAULT_CONNECT_URL = "rerun+http://127.0.0.1:9876/proxy"
DEFAULT_SERVE_HOST = "127.0.0.1"
DEFAULT_SERVE_PORT = 9876
SERVER_MEMORY_LIMIT = "1GiB"

ARM_BODIES = ("yaw_base", "arm")  # the order of PuttResult.arm_positions_m / arm_quats_wxyz
PUTT_GAP_S = 0.5  # sim_time between two recorded putts
MAX_PENDING_PUTTS = 20  # per-sample poses are sent in batches of up to this many putts...
MAX_PENDING_S = 2.0  # ...or this many seconds of wall time; Rerun's batcher collects everything else as long
# (see Recorder.flush): a live viewer lags by up to 2 s, and a long run makes a few chunks per putt, not dozens
DISPLAY_CELL_M = 0.07  # the green mesh's cell (the physics grid is 1 cm); 0.3 MB for a 5 x 7 m green
ARROW_SCALE_S = 0.25  # the launch arrow is the launch velocity times this: where the ball would be 0.25 s later
CONTOUR_BAND_M = 0.01  # the mesh is shaded in bands of this height
GREEN_LAYOUT_GAP_M = 1.0

# Outcome classes: id, label, colour. Ids are the class ids on the trajectory and final point.
OUTCOMES = {
    "holed": (1, "holed", (255, 215, 0)),
    "off_green": (2, "off green", (230, 40, 40)),
    "short": (3, "short", (70, 150, 255)),
    "long": (4, "long", (235, 90, 210)),
}
OUTCOME_BY_ID = {cid: name for name, (cid, _, _) in OUTCOMES.items()}
PART_COLORS = {"strength": (230, 120, 30), "direction": (40, 140, 230)}
DESIRED_COLOR = (150, 150, 150)


class RecordingError(ValueError):
    """A bad recording flag: one line "--rerun: PATH: problem"."""


def outcome_of(result) -> str:
    """"holed", "off_green", "short" or "long" (by the miss along the start->hole line)."""
    reason = getattr(result.stop_reason, "value", result.stop_reason)
    if reason in ("holed", "off_green"):
        return reason
    return "short" if result.miss_distance_m < 0 else "long"


def path_part(name: str) -> str:
    """A green or part name as one entity-path part: letters, digits, _ and - only."""
    part = re.sub(r"[^A-Za-z0-9_\-]+", "_", str(name)).strip("_")
    return part or "unnamed"


# ---- command-line flags -----------------------------------------------------------

def add_recording_arguments(parser: argparse.ArgumentParser, *, streams: bool = True) -> None:
    """Add --rerun and --rerun-every to `parser`, and with `streams` --rerun-connect and --rerun-serve
    (imports no Rerun)."""
    group = parser.add_argument_group("recording (Rerun; see `putter replay`)")
    group.add_argument("--rerun", metavar="PATH.rrd", default=None,
                       help="save a Rerun recording to this file (open it with `rerun PATH.rrd`)" if streams else
                       "save one Rerun recording per run: PATH.seedN.rrd (PATH.VARIANT.seedN.rrd for a variant)")
    group.add_argument("--rerun-every", metavar="N", type=positive_int, default=None,
                       help="record one putt in N, and every holed putt (default 1: all)")
    if not streams:
        return
    group.add_argument("--rerun-connect", metavar="URL", nargs="?", const=DEFAULT_CONNECT_URL, default=None,
                       help=f"stream to a running Rerun viewer (default {DEFAULT_CONNECT_URL})")
    group.add_argument("--rerun-serve", metavar="[HOST:]PORT", nargs="?",
                       const=f"{DEFAULT_SERVE_HOST}:{DEFAULT_SERVE_PORT}", default=None,
                       help=f"serve a gRPC stream for a viewer to connect to (default "
                            f"{DEFAULT_SERVE_HOST}:{DEFAULT_SERVE_PORT}; binds all interfaces only if "
                            "you pass 0.0.0.0); keeps serving after the run until Ctrl-C")


def check_rrd_path(path: str | os.PathLike, *, flag: str = "--rerun") -> Path:
    """Raise RecordingError unless `path` names a writable .rrd file; touches nothing."""
    path = Path(path)
    if path.suffix != ".rrd":
        raise RecordingError(f"{flag}: {path}: the recording path must end in .rrd")
    if path.is_dir():
        raise RecordingError(f"{flag}: {path}: is a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise RecordingError(f"{flag}: {path}: no such directory {parent}")
    if not parent.is_dir():
        raise RecordingError(f"{flag}: {path}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise RecordingError(f"{flag}: {path}: not writable (permission denied)")
    return path


def _probe_writable(path: Path, flag: str) -> None:
    """Create and remove a scratch file beside `path`: catches read-only file systems and root-proof
    permission problems that os.access cannot see, before anything runs."""
    probe = path.with_name(f".{path.name}.{os.getpid()}.probe")
    try:
        with open(probe, "wb"):
            pass
    except OSError as exc:
        raise RecordingError(f"{flag}: {path}: cannot write there ({os.strerror(exc.errno or errno.EIO)})") from None
    finally:
        try:
            probe.unlink()
        except OSError:
            pass


def parse_serve_address(value: str) -> tuple[str, int]:
    """"[HOST:]PORT" -> (numeric host, port); the host defaults to 127.0.0.1, and a host name (e.g.
    localhost) is resolved to its first address, since the server binds numeric addresses only."""
    text = str(value).strip()
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = DEFAULT_SERVE_HOST, text
    host = host.strip("[]") or DEFAULT_SERVE_HOST
    try:
        port = int(port_text)
    except ValueError:
        raise RecordingError(f"--rerun-serve: {value}: expected [HOST:]PORT, e.g. 9876 or 127.0.0.1:9876") from None
    if not 1 <= port <= 65535:
        raise RecordingError(f"--rerun-serve: {value}: port {port} is outside 1..65535")
    try:
        addresses = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError) as exc:
        raise RecordingError(f"--rerun-serve: {value}: cannot resolve host {host!r} "
                             f"({getattr(exc, 'strerror', None) or exc})") from None
    ipv4 = [address for family, *_, address in addresses if family == socket.AF_INET]
    return (ipv4 or [addresses[0][4]])[0][0], port


def _check_serve_address(host: str, port: int, value: str) -> None:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sock:
            sock.bind((host, port))
    except OSError as exc:
        raise RecordingError(f"--rerun-serve: {value}: cannot listen on {host}:{port} ({exc.strerror})") from None


def parse_connect_url(url: str) -> tuple[str, int]:
    parsed = urlparse(url)
    if parsed.scheme not in ("rerun", "rerun+http", "rerun+https") or parsed.path != "/proxy":
        raise RecordingError(f"--rerun-connect: {url}: expected rerun+http://HOST:PORT/proxy")
    try:
        port = parsed.port
        if port is None:
            port = 443 if parsed.scheme == "rerun+https" else DEFAULT_SERVE_PORT
    except ValueError:
        raise RecordingError(f"--rerun-connect: {url}: bad port") from None
    return parsed.hostname or "127.0.0.1", port


def _check_viewer_listening(url: str) -> None:
    host, port = parse_connect_url(url)
    try:
        socket.create_connection((host, port), timeout=2.0).close()
    except OSError as exc:
        raise RecordingError(f"--rerun-connect: {url}: no viewer is listening at {host}:{port} "
                             f"({exc.strerror or exc}); start one with `rerun`") from None


def open_recorder(args: argparse.Namespace, *, application_id: str = "putter",
                  recording_name: str | None = None) -> "Recorder | None":
    """The Recorder the flags of `add_recording_arguments` ask for, or None without a flag.

    Checks every flag first (a bad path, an unwritable directory, a busy port or no viewer to
    connect to raise RecordingError), so a command fails before it simulates anything.
    """
    rrd = getattr(args, "rerun", None)
    connect = getattr(args, "rerun_connect", None)
    serve = getattr(args, "rerun_serve", None)
    every = getattr(args, "rerun_every", None)
    if rrd is None and connect is None and serve is None:
        if every not in (None, 1):
            raise RecordingError("--rerun-every: needs --rerun, --rerun-connect or --rerun-serve")
        return None
    if recording_name is None:
        recording_name = " ".join(["putter", *sys.argv[1:]]) if sys.argv[1:] else application_id
    return Recorder.open(rrd=rrd, connect=connect, serve=serve, every=1 if every is None else every,
                         application_id=application_id, recording_name=recording_name)


# ---- the recorder -----------------------------------------------------------------

class _GreenEntry:
    def __init__(self, key: str, green, scene, offset_x_m: float):
        self.key, self.green, self.scene, self.offset_x_m = key, green, scene, offset_x_m
        self.root = f"world/{key}"
        self.ball_start_m = np.asarray(scene.ball_start_m, float)


def _green_fingerprint(green) -> str:
    digest = hashlib.blake2b(np.ascontiguousarray(green.heights_m).tobytes(), digest_size=8)
    digest.update(repr((green.name, green.size_m, green.start_m, green.hole_m, green.stimp_ft)).encode())
    return digest.hexdigest()


class Recorder:
    """Logs greens, putts and learning to one `rerun.RecordingStream`.

    Open it with `Recorder.open(...)` or `open_recorder(args)`; use it as a context manager or call
    `close()`. Call `log_green` once per green (again when the green changes), then `log_putt` per
    putt and, when an agent is training, `log_learning` per learning step and `log_episode_end`.
    """

    def __init__(self, stream, *, every: int = 1, keep_serving_uri: str | None = None, sinks: tuple = ()):
        import rerun as rr
        import rerun.blueprint as rrb

        if every < 1:
            raise RecordingError(f"--rerun-every: {every}: must be a positive integer")
        self._rr, self._rrb, self.stream = rr, rrb, stream
        self.every = int(every)
        self.sinks = sinks
        self._keep_serving_uri = keep_serving_uri
        self._greens: dict[str, _GreenEntry] = {}
        self._fingerprints: dict[str, str] = {}
        self._current: _GreenEntry | None = None
        self._next_offset_x_m = 0.0
        self._clock_s = 0.0
        self._styled: set[str] = set()
        self._learning = False
        self._blueprint_sent = False
        self.putts_seen = 0
        self.putts_recorded = 0
        self._pending: dict[str, list] = {}
        self._pending_putts = 0
        self._pending_since_s = time.monotonic()
        self.closed = False
        stream.set_log_time_enabled(False)
        stream.set_log_tick_enabled(False)
        self._log_static_world()

    # -- opening ---------------------------------------------------------------
    @classmethod
    def open(cls, *, rrd: str | os.PathLike | None = None, connect: str | None = None, serve: str | None = None,
             every: int = 1, application_id: str = "putter", recording_name: str | None = None,
             keep_serving: bool = True) -> "Recorder":
        """Check the destinations, then start a stream to all of them (at least one)."""
        if rrd is None and connect is None and serve is None:
            raise RecordingError("--rerun: no destination (give a PATH.rrd, --rerun-connect or --rerun-serve)")
        if not isinstance(every, int) or every < 1:
            raise RecordingError(f"--rerun-every: {every}: must be a positive integer")
        if rrd is not None:
            rrd = check_rrd_path(rrd)
            _probe_writable(rrd, "--rerun")
        if connect is not None:
            _check_viewer_listening(connect)
        serve_address = None
        if serve is not None:
            serve_address = parse_serve_address(serve)
            _check_serve_address(*serve_address, serve)

        import rerun as rr

        stream = rr.RecordingStream(application_id, recording_id=uuid.uuid4(), send_properties=False,
                                    batcher_config=rr.ChunkBatcherConfig(flush_tick=MAX_PENDING_S))
        sinks = []
        if rrd is not None:
            sinks.append(rr.FileSink(str(rrd)))
        if connect is not None:
            sinks.append(rr.GrpcSink(connect))
        server = None
        if serve_address is not None:
            server = rr.GrpcServerSink(bind_ip=serve_address[0], port=serve_address[1],
                                       server_memory_limit=SERVER_MEMORY_LIMIT)
            sinks.append(server)
        stream.set_sinks(*sinks)
        if recording_name:
            stream.send_recording_name(recording_name)
        keep_serving_uri = None
        if server is not None:
            print(f"putter: serving the recording at {server.uri} "
                  f"(view it with: rerun {server.uri})", file=sys.stderr)
            keep_serving_uri = server.uri if keep_serving else None
        recorder = cls(stream, every=every, keep_serving_uri=keep_serving_uri, sinks=tuple(sinks))
        recorder.rrd_path = rrd
        recorder.serve_uri = server.uri if server is not None else None
        recorder._send_properties(recording_name)
        return recorder

    rrd_path: Path | None = None
    serve_uri: str | None = None

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close(linger=exc[0] is None)

    def close(self, *, linger: bool = True) -> None:
        """Flush and finish the stream. When serving, keep serving until Ctrl-C first (if `linger`)."""
        if self.closed:
            return
        self.closed = True
        self.flush()
        if not self._blueprint_sent:
            self._send_blueprint()
        self._send_properties(None)
        self.stream.flush(timeout_sec=30.0)
        if linger and self._keep_serving_uri is not None:
            print(f"putter: run done; still serving at {self._keep_serving_uri} - press Ctrl-C to stop",
                  file=sys.stderr)
            _wait_for_interrupt()
        self.stream.disconnect()

    def _send_properties(self, recording_name: str | None) -> None:
        rr = self._rr
        if recording_name:
            self._recording_name = recording_name
        values = {"every": self.every, "putts_seen": self.putts_seen, "putts_recorded": self.putts_recorded}
        if getattr(self, "_recording_name", None):
            values["command"] = self._recording_name
        self.stream.send_property("putter", rr.AnyValues(**values))

    # -- static -------------------------------------------------------------------
    def _log_static_world(self) -> None:
        rr = self._rr
        self.stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self.stream.log("world", rr.AnnotationContext([
            rr.AnnotationInfo(id=cid, label=label, color=color) for cid, label, color in OUTCOMES.values()]),
            static=True)

    def log_green(self, green, scene) -> str:
        """Log `green` (a putter.greens.Green) and its compiled `scene` (PuttSimulator.scene) as static
        data under world/<g>, and make it the green later putts are drawn on. Logging the same green
        again only switches back to it. Returns the entity root, e.g. "world/single_hill"."""
        fingerprint = _green_fingerprint(green)
        key = path_part(green.name)
        if self._fingerprints.get(key) not in (None, fingerprint):
            n = 2
            while self._fingerprints.get(f"{key}_{n}") not in (None, fingerprint):
                n += 1
            key = f"{key}_{n}"
        if key in self._greens:
            self._current = self._greens[key]
            return self._current.root
        entry = _GreenEntry(key, green, scene, self._next_offset_x_m)
        self._next_offset_x_m += float(green.size_m[0]) + GREEN_LAYOUT_GAP_M
        self._greens[key], self._fingerprints[key] = entry, fingerprint
        first = self._current is None
        self._current = entry
        self._log_green_static(entry)
        if first:
            self._send_blueprint()
        return entry.root

    def _log_green_static(self, entry: _GreenEntry) -> None:
        rr, log = self._rr, self.stream.log
        green, scene, root = entry.green, entry.scene, entry.root
        log(root, rr.Transform3D(translation=[entry.offset_x_m, 0.0, 0.0]), static=True)
        log(root, rr.AnyValues(green_name=green.name, stimp_ft=float(green.stimp_ft),
                               size_m=list(map(float, green.size_m)), start_m=list(map(float, green.start_m)),
                               hole_m=list(map(float, green.hole_m)),
                               source=str(green.source) if green.source is not None else ""), static=True)
        vertices, triangles, normals, colors = green_mesh(green)
        log(f"{root}/green", rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                                       vertex_normals=normals, vertex_colors=colors), static=True)
        log(f"{root}/green/edge", rr.LineStrips3D([green_edge(green)], radii=0.006, colors=[(235, 235, 225)]),
            static=True)

        from putter.rules import BALL_RADIUS_M, CUP_RADIUS_M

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
        self._log_arm_geometry(entry)
        radius = float(scene.model.geom_size[scene.ball_geom][0])
        log(f"{root}/ball/sphere", rr.Ellipsoids3D(half_sizes=[[radius] * 3], colors=[(255, 255, 255)],
                                                   fill_mode="solid"), static=True)
        # the ball and arm at their start poses, so a green with no putt yet looks right
        log(f"{root}/ball", rr.Transform3D(translation=start, quaternion=[0, 0, 0, 1]), static=True)
        log(f"info/{entry.key}", rr.TextDocument(green_description(green, scene), media_type="text/markdown"),
            static=True)

    def _log_arm_geometry(self, entry: _GreenEntry) -> None:
        import mujoco

        rr, log, model = self._rr, self.stream.log, entry.scene.model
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
                path = f"{entry.root}/arm/{body_name}/{path_part(name)}"
                log(path, rr.Transform3D(translation=model.geom_pos[geom], quaternion=_xyzw(model.geom_quat[geom])),
                    static=True)
                log(path, shape, static=True)

    # -- per putt -------------------------------------------------------------------
    def should_record(self, putt_index: int, result=None, *, holed_in_one: bool = False) -> bool:
        """Whether `log_putt` would record this putt: one in `every`, and every holed putt."""
        holed = result is not None and outcome_of(result) == "holed"
        return holed_in_one or holed or putt_index % self.every == 0

    def log_putt(self, putt_index: int, result, *, rewards: dict | None = None, episode: int | None = None,
                 holed_in_one: bool = False) -> bool:
        """Log one putt (a putter.sim.PuttResult) on the current green; returns whether it was recorded."""
        if self._current is None:
            raise RuntimeError("Recorder.log_putt: call log_green(green, scene) first")
        self.putts_seen += 1
        if not self.should_record(putt_index, result, holed_in_one=holed_in_one):
            return False
        self.putts_recorded += 1
        rr, stream, entry = self._rr, self.stream, self._current
        root = entry.root
        times = self._clock_s + np.asarray(result.times_s, float)
        t_end = float(times[-1])
        self._clock_s = t_end + PUTT_GAP_S
        n = len(times)

        ball = np.asarray(result.ball_positions_m, np.float32)
        self._queue_poses(f"{root}/ball", times, putt_index, ball, result.ball_quats_wxyz)
        for k, body in enumerate(ARM_BODIES):
            pos, quat = result.arm_positions_m[:, k], result.arm_quats_wxyz[:, k]
            moved = np.ones(n, bool)
            moved[1:] = (pos[1:] != pos[:-1]).any(axis=1) | (quat[1:] != quat[:-1]).any(axis=1)
            self._queue_poses(f"{root}/arm/{body}", times[moved], putt_index, pos[moved], quat[moved])

        outcome = outcome_of(result)
        class_id = OUTCOMES[outcome][0]
        launch_i = _launch_sample(ball)
        stream.set_time("putt", sequence=putt_index)
        stream.set_time("sim_time", duration=float(times[launch_i]))
        speed, bearing = float(result.launch_speed_mps), np.radians(float(result.launch_direction_deg))
        reach = speed * ARROW_SCALE_S
        stream.log(f"{root}/putts/launch", rr.Arrows3D(
            origins=[entry.ball_start_m], vectors=[[reach * np.cos(bearing), reach * np.sin(bearing), 0.0]],
            radii=0.006, colors=[(255, 255, 255)], show_labels=False,
            labels=[f"putt {putt_index}: {speed:.2f} m/s @ {result.launch_direction_deg:.1f} deg"]))
        stream.set_time("sim_time", duration=t_end)
        label = [f"putt {putt_index}: {OUTCOMES[outcome][1]}"]
        stream.log(f"{root}/putts/trajectory", rr.LineStrips3D([ball], radii=0.005, class_ids=[class_id],
                                                               labels=label, show_labels=False))
        stream.log(f"{root}/putts/final", rr.Points3D([ball[-1]], radii=0.03, class_ids=[class_id],
                                                      labels=label, show_labels=False))
        for path, value, name, color in (
                ("putts/miss/distance_m", result.miss_distance_m, "miss distance (m)", (190, 120, 255)),
                ("putts/miss/bearing_deg", result.miss_bearing_deg, "miss bearing (deg)", (60, 200, 190)),
                ("putts/launch/speed_mps", result.launch_speed_mps, "launch speed (m/s)", (250, 210, 80)),
                ("putts/launch/direction_deg", result.launch_direction_deg, "launch direction", (140, 200, 255)),
                ("putts/command/swing_radps", result.swing_radps, "swing command (rad/s)", PART_COLORS["strength"]),
                ("putts/command/direction_deg", result.direction_deg, "direction command", PART_COLORS["direction"])):
            self._scalar(path, value, name=name, color=color)
        stream.log("log/putts", rr.TextLog(putt_line(putt_index, result, rewards=rewards, episode=episode,
                                                     holed_in_one=holed_in_one),
                                           level="WARN" if outcome == "off_green" else "INFO"))
        stream.reset_time()
        self._pending_putts += 1
        if (self._pending_putts >= MAX_PENDING_PUTTS
                or time.monotonic() - self._pending_since_s >= MAX_PENDING_S):
            self.flush()
        return True

    def _queue_poses(self, path: str, times: np.ndarray, putt_index: int, translations, quats_wxyz) -> None:
        if not self._pending:
            self._pending_since_s = time.monotonic()
        self._pending.setdefault(path, []).append((times, np.full(len(times), putt_index, np.int64),
                                                   np.asarray(translations, np.float32), _xyzw(quats_wxyz)))

    def flush(self) -> None:
        """Send the queued per-sample poses: one `send_columns` per entity for all queued putts. They
        queue for up to MAX_PENDING_PUTTS putts or MAX_PENDING_S seconds, and the stream's batcher
        holds the other rows as long, so that a long run makes a few large chunks per putt rather than
        dozens of one-row ones: each chunk costs about 1 kB of file, and the file's footer keeps an
        index entry per chunk in memory until the file is closed."""
        rr = self._rr
        pending, self._pending, self._pending_putts = self._pending, {}, 0
        for path, items in pending.items():
            times, putts, translations, quats = (np.concatenate(column) for column in zip(*items))
            self.stream.send_columns(
                path, indexes=[rr.TimeColumn("sim_time", duration=times), rr.TimeColumn("putt", sequence=putts)],
                columns=rr.Transform3D.columns(translation=translations, quaternion=quats))

    # -- learning -------------------------------------------------------------------
    def log_learning(self, putt_index: int, *, episode: int, putts_in_episode: int | None,
                     rewards: dict[str, float], decisions: dict[str, float], global_q: dict[str, float],
                     commands: dict[str, float], desired_commands: dict[str, float],
                     truth_values: dict[str, np.ndarray]) -> None:
        """One learning step, on the `putt` timeline (every call; --rerun-every thins only the putts).
        Parts are keys ("strength", "direction"); truth_values[part] is the normalised rule truth values."""
        rr, stream = self._rr, self.stream
        if not self._learning:
            self._learning = True
            self._send_blueprint()
        stream.reset_time()
        stream.set_time("putt", sequence=putt_index)
        if putts_in_episode is not None:
            self._scalar("learning/episode/putts_so_far", putts_in_episode, name="putts in this episode")
        for part, value in rewards.items():
            self._scalar(f"learning/reward/{path_part(part)}", value, name=part, color=PART_COLORS.get(part))
        for part, value in decisions.items():
            self._scalar(f"learning/fql/decision/{path_part(part)}", value, name=f"{part} decision",
                         color=PART_COLORS.get(part))
        for part, value in global_q.items():
            self._scalar(f"learning/fql/global_q/{path_part(part)}", value, name=f"{part} Q",
                         color=PART_COLORS.get(part))
        for part, value in commands.items():
            self._scalar(f"learning/command/{path_part(part)}/anfis", value, name=f"{part}: ANFIS",
                         color=PART_COLORS.get(part))
        for part, value in desired_commands.items():
            self._scalar(f"learning/command/{path_part(part)}/desired", value, name=f"{part}: desired",
                         color=DESIRED_COLOR)
        for part, values in truth_values.items():
            stream.log(f"learning/truth_values/{path_part(part)}",
                       rr.BarChart(np.asarray(values, np.float32), color=PART_COLORS.get(part, (200, 200, 200))))
        stream.reset_time()

    def log_episode_end(self, putt_index: int, *, episode: int, putts: int) -> None:
        """The end of an episode: putts per episode, and a text log line."""
        rr, stream = self._rr, self.stream
        stream.reset_time()
        stream.set_time("putt", sequence=putt_index)
        self._scalar("learning/episode/putts", putts, name="putts per episode", points=True)
        stream.log("log/episodes", rr.TextLog(f"episode {episode} ended at putt {putt_index} after {putts} putts",
                                              level="INFO"))
        stream.reset_time()

    # -- helpers --------------------------------------------------------------------
    def _scalar(self, path: str, value, *, name: str | None = None, color=None, points: bool = False) -> None:
        rr = self._rr
        if path not in self._styled:
            self._styled.add(path)
            label = name or path.rsplit("/", 1)[-1]
            style = (rr.SeriesPoints(names=[label], colors=[color] if color else None, marker_sizes=[3.0]) if points
                     else rr.SeriesLines(names=[label], colors=[color] if color else None, widths=[1.5]))
            self.stream.log(path, style, static=True)
        self.stream.log(path, rr.Scalars(float(value)))

    def _send_blueprint(self) -> None:
        self._blueprint_sent = True
        self.stream.send_blueprint(build_blueprint(self._rrb, learning=self._learning,
                                                   green=self._current.green if self._current else None),
                                   make_active=True, make_default=True)


# ---- pieces -------------------------------------------------------------------------

def _wait_for_interrupt() -> None:
    """Sleep until Ctrl-C, or SIGTERM (so that `kill` still finishes the files cleanly)."""
    import signal
    import threading

    def stop(signum, frame):
        raise KeyboardInterrupt

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, stop)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _xyzw(quats_wxyz) -> np.ndarray:
    """MuJoCo's wxyz quaternions as Rerun's xyzw."""
    q = np.asarray(quats_wxyz, np.float32)
    return q[..., [1, 2, 3, 0]]


def _launch_sample(ball_positions: np.ndarray) -> int:
    """The first sample where the ball has moved 1 mm from the start: the launch."""
    moved = np.linalg.norm(ball_positions[:, :2] - ball_positions[0, :2], axis=1) > 1e-3
    return int(np.argmax(moved)) if moved.any() else 0


def putt_line(putt_index: int, result, *, rewards=None, episode=None, holed_in_one=False) -> str:
    """The text log line of one putt: command, outcome, rewards."""
    outcome = OUTCOMES[outcome_of(result)][1]
    if holed_in_one:
        outcome += " (hole-in-one)"
    x, y = (float(v) for v in result.final_position_m[:2])
    where = "" if episode is None else f" (episode {episode})"
    line = (f"putt {putt_index}{where}: swing {result.swing_radps:.3f} rad/s, direction {result.direction_deg:.2f} deg"
            f" -> {outcome}; launch {result.launch_speed_mps:.3f} m/s @ {result.launch_direction_deg:.2f} deg,"
            f" final ({x:.3f}, {y:.3f}) m, miss {result.miss_distance_m:+.3f} m {result.miss_bearing_deg:+.2f} deg,"
            f" {result.sim_time_s:.2f} s")
    if rewards:
        line += "; rewards " + ", ".join(f"{part} {float(value):+.3f}" for part, value in rewards.items())
    return line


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


def build_blueprint(rrb, *, learning: bool, green=None):
    """A 3D view of the green beside time-series panels; learning panels when an agent trains."""
    eye = None
    if green is not None:
        width, length = green.size_m
        start, hole = np.asarray(green.start_m, float), np.asarray(green.hole_m, float)
        target = [width / 2, length / 2, 0.0]
        back = start - (hole - start) / max(np.hypot(*(hole - start)), 1e-9) * 0.3 * length
        eye = rrb.EyeControls3D(position=[float(back[0]), float(back[1]), 0.45 * max(width, length)],
                                look_target=target, eye_up=[0, 0, 1])
    history = [rrb.VisibleTimeRange(timeline, start=rrb.TimeRangeBoundary.infinite(),
                                    end=rrb.TimeRangeBoundary.cursor_relative())
               for timeline in ("putt", "sim_time")]
    world = rrb.Spatial3DView(origin="world", name="green", time_ranges=history, eye_controls=eye)
    text = rrb.TextLogView(origin="log", name="putts")
    info = rrb.TextDocumentView(origin="info", name="green info")
    left = rrb.Vertical(world, rrb.Horizontal(info, text, column_shares=[1, 2]), row_shares=[3, 1])
    def series(name, *contents):
        return rrb.TimeSeriesView(origin="/", contents=list(contents), name=name)

    miss_distance = series("miss distance (m; + long)", "putts/miss/distance_m")
    miss_bearing = series("miss bearing (deg; + left)", "putts/miss/bearing_deg")
    direction = series("direction: command vs launch (deg)", "putts/command/direction_deg",
                       "putts/launch/direction_deg")
    strength = series("swing command (rad/s), launch speed (m/s)", "putts/command/swing_radps",
                      "putts/launch/speed_mps")
    if learning:
        right = rrb.Grid(
            series("putts per episode", "learning/episode/**"),
            series("reward per part", "learning/reward/**"),
            series("strength: ANFIS vs desired command (rad/s)", "learning/command/strength/**"),
            series("direction: ANFIS vs desired command (deg)", "learning/command/direction/**"),
            series("strength: FQL decision (roll, m)", "learning/fql/decision/strength"),
            series("direction: FQL decision (deg)", "learning/fql/decision/direction"),
            series("FQL global Q", "learning/fql/global_q/**"),
            miss_distance,
            rrb.BarChartView(origin="learning/truth_values/strength", name="truth values now: strength rules"),
            rrb.BarChartView(origin="learning/truth_values/direction", name="truth values now: direction rules"),
            grid_columns=2, name="learning")
    else:
        right = rrb.Vertical(miss_distance, miss_bearing, strength, direction, name="putts")
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="putt", state="collapsed"),  # a live viewer follows new putts by itself
    )


# ---- reading back ---------------------------------------------------------------------

def read_component(path: str | os.PathLike, entity: str, component: str, *, index: str | None = "putt"):
    """(index values, component values) of every row of `entity`'s `component` in an .rrd file, in
    the order they were logged: e.g. read_component(f, "world/flat/ball", "Transform3D:translation",
    index="sim_time"). Static rows have index None; a duration index comes as float seconds. Uses
    rerun.chunk.RrdReader (rerun-sdk 0.41); chunks come in storage order, so rows are sorted by their
    RowId (a time-ordered TUID)."""
    import pyarrow as pa
    from rerun.chunk import RrdReader

    entity = "/" + entity.strip("/")
    rows = []
    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        column = batch.column(component).to_pylist()
        if index and index in batch.schema.names:
            idx_column = batch.column(index)
            if pa.types.is_duration(idx_column.type):  # to float seconds (timedelta cannot hold ns)
                idx = [None if v is None else v * 1e-9 for v in idx_column.cast(pa.int64()).to_pylist()]
            else:
                idx = idx_column.to_pylist()
        else:
            idx = [None] * len(column)
        rows += zip(batch.column("rerun.controls.RowId").to_pylist(), idx, column)
    rows.sort(key=lambda row: row[0])
    return [row[1] for row in rows], [row[2] for row in rows]
