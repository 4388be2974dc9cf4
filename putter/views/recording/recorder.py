"""The recorder: greens, putts and learning curves, logged to one Rerun stream.

Each `Recorder` owns its own `rerun.RecordingStream` (never the global one, and with a fresh
random recording id), so it is safe to open one per worker process. Open it *inside* the worker.
This module imports only numpy at import time, and `rerun` when a `Recorder` is opened.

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

Cost: docs/RESULTS.md, "Recording with Rerun" (MB per putt and per training run, the slowdown).
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from pathlib import Path

import numpy as np

from putter.views.recording.blueprint import build_blueprint
from putter.views.recording.destinations import check_destinations, open_stream
from putter.views.recording.entities import OUTCOMES, PART_COLORS, RecordingError, outcome_of, path_part
from putter.views.recording.geometry import ARM_BODIES, log_green_static, log_survey_static, xyzw

PUTT_GAP_S = 0.5  # sim_time between two recorded putts
MAX_PENDING_PUTTS = 20  # per-sample poses are sent in batches of up to this many putts...
MAX_PENDING_S = 2.0  # ...or this many seconds of wall time; Rerun's batcher collects everything else as long
# (see Recorder.flush): a live viewer lags by up to 2 s, and a long run makes a few chunks per putt, not dozens
ARROW_SCALE_S = 0.25  # the launch arrow is the launch velocity times this: where the ball would be 0.25 s later
GREEN_LAYOUT_GAP_M = 1.0
DESIRED_COLOR = (150, 150, 150)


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

    Open it with `Recorder.open(...)` (from the command line: putter.cli.recording.open_recorder); use
    it as a context manager or call `close()`. Call `log_green` once per green (again when the green
    changes), then `log_putt` per putt and, when an agent is training, `log_learning` per learning
    step and `log_episode_end`.
    """

    def __init__(self, stream, *, every: int = 1, keep_serving_uri: str | None = None, sinks: tuple = ()):
        import rerun as rr
        import rerun.blueprint as rrb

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
        """Check the destinations, then start a stream to all of them (at least one); `every` >= 1."""
        if rrd is None and connect is None and serve is None:
            raise RecordingError("Recorder.open: no destination (give rrd, connect or serve)")
        if not isinstance(every, int) or every < 1:
            raise RecordingError(f"{every}: must be a positive integer", parameter="every")
        rrd, serve_address = check_destinations(rrd, connect, serve)
        stream, sinks, server = open_stream(application_id, rrd=rrd, connect=connect, serve_address=serve_address,
                                            flush_tick_s=MAX_PENDING_S)
        if recording_name:
            stream.send_recording_name(recording_name)
        keep_serving_uri = None
        if server is not None:
            print(f"putter: serving the recording at {server.uri} "
                  f"(view it with: rerun {server.uri})", file=sys.stderr)
            keep_serving_uri = server.uri if keep_serving else None
        recorder = cls(stream, every=every, keep_serving_uri=keep_serving_uri, sinks=sinks)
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

    def log_green(self, green, scene, *, survey=None) -> str:
        """Log `green` (a putter.world.greens.Green) and its compiled `scene` (PuttSimulator.scene) as static
        data under world/<g>, and make it the green later putts are drawn on; with its `survey` (the
        depth camera's controllers.elevation_map.ElevationMap), the map too, at world/<g>/survey
        (log_survey_static). Logging the same green again only switches back to it. Returns the entity
        root, e.g. "world/single_hill"."""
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
        log_green_static(self._rr, self.stream.log, root=entry.root, key=key, green=green, scene=scene,
                         offset_x_m=entry.offset_x_m)
        if survey is not None:
            log_survey_static(self._rr, self.stream.log, root=entry.root, green=green, survey=survey)
        if first:
            self._send_blueprint()
        return entry.root

    # -- per putt -------------------------------------------------------------------
    def should_record(self, putt_index: int, result=None, *, holed_in_one: bool = False) -> bool:
        """Whether `log_putt` would record this putt: one in `every`, and every holed putt."""
        holed = result is not None and outcome_of(result) == "holed"
        return holed_in_one or holed or putt_index % self.every == 0

    def log_putt(self, putt_index: int, result, *, rewards: dict | None = None, episode: int | None = None,
                 holed_in_one: bool = False) -> bool:
        """Log one putt (a putter.world.sim.PuttResult) on the current green; returns whether it was recorded."""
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
                                                   np.asarray(translations, np.float32), xyzw(quats_wxyz)))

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
