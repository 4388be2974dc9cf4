"""Screenshot a recording in the real Rerun viewer, headless (no display needed).

    python scripts/screenshot_rerun.py RUN.rrd docs/figures/rerun_putts.png [--size 1600x900]
        [--timeline putt] [--at N] [--wait 10]

It starts `rerun --headless --window-size WxH --bind 127.0.0.1` on a free port, drives it
with `rerun.experimental.ViewerClient` (rerun-sdk 0.41): waits until the file has loaded, puts
the time cursor at the end of the `putt` timeline (or at `--at`), lets the views settle, and
saves the screenshot. The viewer renders on the CPU's Vulkan driver where there is no GPU:
on Debian, `apt-get install mesa-vulkan-drivers` (DESIGN.md, "Screenshots with no display").
It also prints the viewer's per-view reports (what failed to visualize), if any.
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import time
from pathlib import Path


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def last_index(path: Path, timeline: str) -> tuple[float | None, bool]:
    """(the last value on `timeline`, whether it is a duration timeline, in seconds)."""
    import pyarrow as pa
    from rerun.chunk import RrdReader

    last, is_duration = None, False
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        if timeline in batch.schema.names and batch.num_rows:
            column = batch.column(timeline)
            if pa.types.is_duration(column.type):
                is_duration = True
                column = column.cast(pa.int64())
            values = [v for v in column.to_pylist() if v is not None]
            if values:
                last = max(values) if last is None else max(last, max(values))
    if last is not None and is_duration:
        last *= 1e-9
    return last, is_duration


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rrd")
    parser.add_argument("png")
    parser.add_argument("--size", default="1600x900", help="window size in logical points, WxH")
    parser.add_argument("--timeline", default="putt")
    parser.add_argument("--at", type=float, default=None,
                        help="time cursor: a putt index, or seconds on sim_time (default: the last value)")
    parser.add_argument("--wait", type=float, default=10.0,
                        help="seconds to let the views settle (and the viewer's start-up notices fade) before the shot")
    args = parser.parse_args()

    from rerun.experimental import ViewerClient

    rrd, png = Path(args.rrd).resolve(), Path(args.png).resolve()
    if not rrd.is_file():
        print(f"screenshot_rerun: {rrd}: no such file", file=sys.stderr)
        return 2
    png.parent.mkdir(parents=True, exist_ok=True)
    last, is_duration = last_index(rrd, args.timeline)
    at = args.at if args.at is not None else last
    rerun_bin = Path(sys.executable).with_name("rerun")
    port = free_port()
    viewer_cmd = [str(rerun_bin) if rerun_bin.exists() else "rerun", "--headless", "--window-size", args.size,
                  "--bind", "127.0.0.1", "--port", str(port), "--hide-welcome-screen", str(rrd)]
    process = subprocess.Popen(viewer_cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        viewer = None
        deadline = time.monotonic() + 60
        while viewer is None:
            try:
                viewer = ViewerClient.connect(f"rerun+http://127.0.0.1:{port}/proxy")
                state = viewer.get_state()
            except Exception:  # noqa: BLE001 - the server is not up yet
                viewer = None
                if process.poll() is not None or time.monotonic() > deadline:
                    print(f"screenshot_rerun: the viewer did not start: {process.stderr.read()[-2000:]}",
                          file=sys.stderr)
                    return 1
                time.sleep(0.25)
        while (state.loading or not state.recordings) and time.monotonic() < deadline:
            time.sleep(0.25)
            state = viewer.get_state()
        if at is not None and is_duration:
            viewer.set_time(args.timeline, duration=float(at), play_state="paused")
        elif at is not None:
            viewer.set_time(args.timeline, sequence=int(at), play_state="paused")
        time.sleep(args.wait)
        for view in viewer.get_state().views:
            for report in view.reports:
                print(f"screenshot_rerun: view {view.name!r}: {report.severity}: {report.summary}", file=sys.stderr)
        viewer.save_screenshot(str(png))
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
    print(png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
