"""Measure the physical world's figures: stimp, cup capture, straight rolls, the arm, breaks, rest on slopes.

    python scripts/measure_physics.py                      # every section (about a minute on 2 cores)
    python scripts/measure_physics.py --only capture       # one section (repeat --only for more)
    python scripts/measure_physics.py --list               # the section names

Each section prints markdown tables of measured numbers and a PASS/FAIL line per
bound; the exit status is 1 if any bound failed. The `offcentre` section also
draws docs/figures/physics_capture.png (skip with --no-figure).

The greens and releases are putter.world.probes', which tests/test_physics.py bounds:
same release points and speeds, so the numbers here and the test bounds describe
the same experiments.

Conventions: bearings in degrees, 0 = +x, 90 = +y (straight up the green);
an offset b > 0 puts the ball's line to the right of the cup centre; a
deflection > 0 turned the ball to the left.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from controllers.conventions import bearing_deg, stimp_decel_mps2, wrap_deg
from putter.world.greens import load_green, resolve_green
from putter.world.probes import (ARRIVAL_LEAD_M, HOLMES_CAPTURE_MPS, SIDE_SLOPE_GREEN_M, SIDE_SLOPE_RELEASE_M,
                                 arrive_at_cup, back_edge_throw_m, capture_speed_mps, chord_capture_mps,
                                 fine_launch_slopes, flat_green, free_fall_capture_mps, free_head_launch_ratio,
                                 incline_rolls_m, rolling_sphere_rolls_m, rolling_sphere_side_roll_m,
                                 side_slope_roll, skid_friction, sloped_green, straight_roll_drift_m, straight_roll_speed_mps,
                                 strike_effective_mass_kg, strike_restitution, unit, watch_roll, widest_drop_offset_m)
from putter.world.rules import BALL_RADIUS_M, CUP_RADIUS_M, FOOT_M, STIMP_LAUNCH_SPEED_MPS
from putter.world.scene import PHASES, SWING_PIVOT_HEIGHT_M, SceneSettings, rolling_friction_for_stimp
from putter.world.sim import PuttSimulator, StopReason

ROOT = Path(__file__).resolve().parents[1]
FIGURE = ROOT / "docs" / "figures" / "physics_capture.png"
GRAVITY = 9.81
STIMP_RELEASE_M = (2.5, 0.5)
LIP_DEFLECTION_DEG = 1.0  # a ball that crossed the cup and turned more than this lipped out


# ---- simulators -----------------------------------------------------------------

_SIMS: dict = {}


def sim_for(key: str) -> PuttSimulator:
    """The simulators the sections share, built once."""
    if key not in _SIMS:
        _SIMS[key] = {
            "short": lambda: PuttSimulator(flat_green()),  # 1 m putt up a 5 x 7 m flat green
            "wide": lambda: PuttSimulator(flat_green(size_m=(8.0, 8.0), start_m=(4.0, 4.0), hole_m=(7.5, 7.5))),
            "wide_plain": lambda: PuttSimulator(
                flat_green(size_m=(8.0, 8.0), start_m=(4.0, 4.0), hole_m=(7.5, 7.5)),
                settings=SceneSettings(roll_contact="hfield")),  # the whole roll on the heightfield
            # a 20 m strip, so that fast balls that cross the cup can roll out on the green
            "long": lambda: PuttSimulator(flat_green(size_m=(1.0, 20.0), start_m=(0.5, 1.0), hole_m=(0.5, 2.0))),
            # the same strip with the cup far away: putts roll out undisturbed
            "strip": lambda: PuttSimulator(flat_green(size_m=(1.0, 20.0), start_m=(0.5, 1.0), hole_m=(0.5, 19.0))),
        }[key]()
    return _SIMS[key]


# ---- the cup -------------------------------------------------------------------

def cup_outcome(sim, result, bearing=90.0) -> tuple[str, float, float]:
    """(outcome, deflection_deg, hop_mm) of a ball rolled at the cup.

    holed: it dropped. miss: its centre never came within the cup's 54 mm radius.
    lip: it crossed the cup area and left turned by more than LIP_DEFLECTION_DEG.
    skip: it crossed the cup area and went straight on.
    The deflection is the bearing from where it last left the cup area to where it stopped,
    minus its starting bearing (+ = turned left). hop: highest rise of its centre above rest height.
    """
    rest_z = sim.scene.rim_height_m + BALL_RADIUS_M
    positions = result.ball_positions_m
    hop_mm = 1000.0 * max(0.0, float(positions[:, 2].max() - rest_z))
    if result.holed:
        return "holed", 0.0, hop_mm
    hole = np.asarray(sim.green.hole_m, float)
    over = np.hypot(*(positions[:, :2] - hole).T) < CUP_RADIUS_M
    if not over.any():
        return "miss", float("nan"), hop_mm
    exit_xy = positions[np.flatnonzero(over)[-1], :2]
    final_xy = result.final_position_m[:2]
    if np.hypot(*(final_xy - exit_xy)) < 0.005:  # stopped at the cup's edge: use the whole path
        exit_xy = positions[0, :2]
    deflection = wrap_deg(bearing_deg(final_xy - exit_xy) - bearing)
    return ("lip" if abs(deflection) > LIP_DEFLECTION_DEG else "skip"), deflection, hop_mm


def cell(outcome: str, deflection: float) -> str:
    return f"lip {deflection:+.1f}°" if outcome == "lip" else outcome


# ---- straight rolls -------------------------------------------------------------

def contact_chatter(sim, bearing, distance_m=3.0) -> tuple[float, float, float]:
    """(share of 10 ms trajectory samples with the ball off the ground (Roll.touches_the_green), rms
    vertical speed m/s, highest rise of the ball's bottom above the ground m) while a straight roll as
    `straight_roll_drift_m` slows from its release to 0.05 m/s, stepped as `putt` steps it
    (Roll.step_sample)."""
    speed = straight_roll_speed_mps(sim.green.stimp_ft, distance_m)
    limit = sim.time_limit_s
    sim.time_limit_s = 0.0  # the release then returns after its first 10 steps, and we step on
    try:
        sim.release(sim.green.start_m, speed * unit(bearing))
    finally:
        sim.time_limit_s = limit
    d, s = sim.data, sim.scene
    free, vz, rise, steps, counts = 0, [], 0.0, 0, dict.fromkeys(PHASES, 0)
    while np.linalg.norm(d.qvel[s.ball_qvel][:3]) > 0.05:
        sim.roll.step_sample(counts)
        steps += 1
        free += not sim.roll.touches_the_green()
        vz.append(float(d.qvel[s.ball_qvel][2]))
        rise = max(rise, float(d.qpos[s.ball_qpos][2]) - BALL_RADIUS_M)
    return free / steps, float(np.sqrt(np.mean(np.square(vz)))), rise


# ---- sections -------------------------------------------------------------------

class Bounds:
    def __init__(self):
        self.rows: list[tuple[str, str, bool]] = []

    def check(self, what: str, measured: str, ok: bool) -> None:
        self.rows.append((what, measured, bool(ok)))
        print(f"- bound: {what}: {measured} -> {'PASS' if ok else 'FAIL'}\n")


def table(header, rows) -> None:
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(str(v) for v in row) + " |")
    print()


def section_stimp(bounds: Bounds, args) -> None:
    print("Ball released rolling at 1.83 m/s straight up a flat 5 x 7 m green, from (2.5, 0.5) m.\n")
    rows, errors = [], []
    for stimp in (7.0, 8.5, 10.0, 11.5, 13.0):
        sim = PuttSimulator(flat_green(stimp_ft=stimp, hole_m=(4.5, 6.5)))
        result = sim.release(STIMP_RELEASE_M, (0.0, STIMP_LAUNCH_SPEED_MPS))
        rolled_ft = float(np.hypot(*(result.final_position_m[:2] - STIMP_RELEASE_M))) / FOOT_M
        error = 100.0 * (rolled_ft / stimp - 1.0)
        errors.append(abs(error) if result.stop_reason is StopReason.AT_REST else math.inf)
        theory = 7 * BALL_RADIUS_M * STIMP_LAUNCH_SPEED_MPS**2 / (10 * GRAVITY * stimp * FOOT_M)
        rows.append((f"{stimp:g}", f"{rolled_ft:.3f}", f"{error:+.2f} %", f"{sim.scene.rolling_friction:.5f}",
                     f"{theory:.5f}", f"{stimp_decel_mps2(stimp):.3f}", result.stop_reason.value,
                     f"{result.sim_time_s:.2f}"))
        assert sim.scene.rolling_friction == rolling_friction_for_stimp(stimp)
    table(("stimp (ft)", "rolled (ft)", "error", "rolling friction used", "theory 7rv²/(10gd)",
           "implied decel. (m/s²)", "stop", "roll time (s)"), rows)
    bounds.check("stimp roll error within ±3 % (5 greens)", f"worst {max(errors):.2f} %", max(errors) <= 3.0)


def section_capture(bounds: Bounds, args) -> None:
    sim = sim_for("short")
    print(f"Ball released {ARRIVAL_LEAD_M * 100:.0f} cm before the cup centre, rolling straight at it "
          "(bearing 90°), flat green, stimp 10. The entry speed is the release speed (the ball loses "
          "< 0.03 m/s over the 26 mm to the rim). Capture speed: the length of the entry speeds that drop "
          "(putter.world.probes.capture_speed_mps: up from 0.3 m/s in steps of 0.05 to the first that does not, "
          "then in steps of 0.005 through the band where some do).\n")
    v_c = capture_speed_mps(sim, 0.0)
    speeds = np.round(np.arange(0.30, 3.0001, 0.01), 2)
    outcomes = [cup_outcome(sim, arrive_at_cup(sim, v, 0.0))[0] for v in speeds]
    holed = np.array([o == "holed" for o in outcomes])
    first_out = float(speeds[np.argmin(holed)]) if not holed.all() else math.nan
    last_in = float(speeds[holed][-1]) if holed.any() else math.nan
    mixed = [f"{v:.2f}" for v, h in zip(speeds, holed) if h and v > first_out]
    skips = [v for v, o in zip(speeds, outcomes) if o == "skip"]
    table(("quantity", "measured"), [
        ("capture speed", f"{v_c:.3f} m/s"),
        ("Holmes (1991), a real cup", f"{HOLMES_CAPTURE_MPS:.2f} m/s ({100 * (v_c / HOLMES_CAPTURE_MPS - 1):+.1f} %)"),
        ("Penner's free-fall condition (2R − r)√(g/2r)", f"{free_fall_capture_mps(0.0):.3f} m/s"),
        ("scan 0.30–3.00 m/s step 0.01: lowest speed that does not drop", f"{first_out:.2f} m/s"),
        ("scan: highest speed that drops", f"{last_in:.2f} m/s"),
        ("scan: speeds above the first non-drop that still drop", ", ".join(mixed) or "none"),
        ("scan: lowest speed classified skip (straight over)", f"{min(skips):.2f} m/s" if skips else "none"),
        ("scan: outcomes of non-drops", ", ".join(f"{k} {outcomes.count(k)}" for k in ("lip", "skip", "miss")
                                                 if outcomes.count(k))),
    ])
    bounds.check("centred capture speed in 1.60–1.85 m/s (Holmes: 1.63)", f"{v_c:.3f} m/s", 1.60 <= v_c <= 1.85)

    segments = SceneSettings().cup_segments
    print(f"By approach bearing (the cup's rim is a {segments}-sided polygon, the same every {360 / segments:g}°; "
          "7° and 77° are not on its symmetries): the centred capture speed, the capture speed 0.5 R off "
          "centre, and the widest line a ball at 0.35 m/s drops on.\n")
    bearings = (*(np.arange(16) * 22.5), 7.0, 77.0)
    caps = [capture_speed_mps(sim, 0.0, b) for b in bearings]
    halves = [capture_speed_mps(sim, 0.5 * CUP_RADIUS_M, b) for b in bearings]
    widths = [widest_drop_offset_m(sim, 0.35, b) for b in bearings]
    # The reference: the same releases with the cup zone reaching past the release point, so that MuJoCo steps
    # the ball on the heightfield from its release on (a 32-gon's corners are 0.26 mm out: at 0.5 R the
    # ball crosses the rim at a corner or a side, by the bearing).
    reference = PuttSimulator(sim.green, settings=SceneSettings(cup_zone_radius_m=0.1))
    mujoco_halves = [capture_speed_mps(reference, 0.5 * CUP_RADIUS_M, b) for b in bearings]
    table(("approach bearing (°)", *(f"{b:g}" for b in bearings)), [
        ("centred capture (m/s)", *(f"{c:.3f}" for c in caps)),
        ("capture at 0.5 R (m/s)", *(f"{c:.3f}" for c in halves)),
        ("the same, MuJoCo from the release on (m/s)", *(f"{c:.3f}" for c in mujoco_halves)),
        ("widest line at 0.35 m/s (mm)", *(f"{1000 * w:.1f}" for w in widths))])
    print(f"centred: min {min(caps):.3f}, max {max(caps):.3f}, mean {np.mean(caps):.3f} m/s\n")
    spread = (max(caps) - min(caps)) / np.mean(caps)
    bounds.check("centred capture speed from all 18 bearings within 6 % of each other",
                 f"{min(caps):.3f}–{max(caps):.3f} m/s ({100 * spread:.1f} %)", spread <= 0.06)
    bounds.check("capture at 0.5 R within 2.5 % and the widest slow line within 0.5 mm from every bearing",
                 f"{min(halves):.3f}–{max(halves):.3f} m/s, {1000 * min(widths):.1f}–{1000 * max(widths):.1f} mm "
                 f"(MuJoCo from the release on: {min(mujoco_halves):.3f}–{max(mujoco_halves):.3f} m/s)",
                 np.ptp(halves) <= 0.025 * np.mean(halves) and np.ptp(widths) <= 0.0005)
    gaps = np.subtract(halves, mujoco_halves) / mujoco_halves
    bounds.check("capture at 0.5 R within 1.5 % of MuJoCo's from the release on, at every bearing",
                 f"{100 * gaps.min():+.1f} to {100 * gaps.max():+.1f} %", np.abs(gaps).max() <= 0.015)


TABLE_SPEEDS = (0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5)
TABLE_OFFSETS = (0.0, 0.25, 0.5, 0.75, 0.9)
FIGURE_OFFSETS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95)


def section_offcentre(bounds: Bounds, args) -> None:
    sim = sim_for("short")
    print(f"As `capture`, with the ball's line b to the right of the cup centre (R = {CUP_RADIUS_M * 1000:.0f} mm). "
          f"Cells: holed; lip ±deflection (crossed the cup area and turned > {LIP_DEFLECTION_DEG:g}°, + = left); "
          "skip (crossed and went straight on); miss (never over the cup).\n")
    rows = []
    for v in TABLE_SPEEDS:
        rows.append((f"{v:g}", *(cell(*cup_outcome(sim, arrive_at_cup(sim, v, f * CUP_RADIUS_M))[:2])
                                 for f in TABLE_OFFSETS)))
    table(("entry speed (m/s)", *(f"b = {f:g} R" for f in TABLE_OFFSETS)), rows)

    caps = {f: capture_speed_mps(sim, f * CUP_RADIUS_M) for f in FIGURE_OFFSETS}
    rows = []
    for f in FIGURE_OFFSETS:
        chord, fall = chord_capture_mps(f * CUP_RADIUS_M), free_fall_capture_mps(f * CUP_RADIUS_M)
        rows.append((f"{f:g}", f"{f * CUP_RADIUS_M * 1000:.1f}", f"{caps[f]:.3f}" if caps[f] > 0 else "no drop at ≥ 0.3",
                     f"{chord:.3f}", f"{100 * (caps[f] / chord - 1):+.0f} %" if caps[f] > 0 else "",
                     f"{fall:.3f}" if math.isfinite(fall) else "–"))
    table(("b / R", "b (mm)", "capture (m/s)", "chord model 1.63·√(1−(b/R)²)", "ours vs chord",
           "Penner's free fall"), rows)

    print("Widest line that still drops, by bisection on b at a fixed slow entry speed "
          "(putter.world.probes.widest_drop_offset_m; a real cup takes any b < R at low speed):\n")
    widths = {v: widest_drop_offset_m(sim, v) for v in (0.35, 0.5, 0.7, 1.0)}
    table(("entry speed (m/s)", "widest b / R", "widest b (mm)"),
          [(f"{v:g}", f"{b / CUP_RADIUS_M:.3f}", f"{b * 1000:.1f}") for v, b in widths.items()])
    ordered = [caps[f] for f in (0.0, 0.2, 0.4, 0.6, 0.8, 0.9)]
    bounds.check("capture speed falls with offset (0, 0.2, 0.4, 0.6, 0.8, 0.9 R)",
                 " > ".join(f"{c:.2f}" for c in ordered), all(np.diff(ordered) < 0))
    worst = max(abs(caps[f] / chord_capture_mps(f * CUP_RADIUS_M) - 1) for f in (0.0, 0.1, 0.2, 0.3, 0.4, 0.5))
    bounds.check("capture within 10 % of the chord model out to 0.5 R", f"worst {100 * worst:.1f} %", worst <= 0.10)
    bounds.check("a ball at 0.35 m/s drops on lines up to 52 mm from the centre",
                 f"{widths[0.35] * 1000:.1f} mm", widths[0.35] >= 0.052)
    if not args.no_figure:
        draw_capture_figure(caps)


def draw_capture_figure(caps: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.array(sorted(caps))
    fine = np.linspace(0, 1, 200)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    ax.plot(f, [caps[x] for x in f], "o-", label="simulated (0 = no drop at ≥ 0.3 m/s)")
    ax.plot(fine, [chord_capture_mps(x * CUP_RADIUS_M) for x in fine], "--",
            label="chord model, 1.63 m/s (Holmes) · √(1−(b/R)²)")
    ax.plot(fine, [free_fall_capture_mps(x * CUP_RADIUS_M) for x in fine], ":",
            label="free fall, Penner's centred condition along the chord")
    ax.set_xlabel("offset of the ball's line from the cup centre, b / R  (R = 54 mm)")
    ax.set_ylabel("capture speed (m/s)")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 2.0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title("Cup capture speed vs offset (flat green, stimp 10)")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE)
    plt.close(fig)
    print(f"figure: {FIGURE.relative_to(ROOT)}\n")


def section_fast(bounds: Bounds, args) -> None:
    sim = sim_for("long")
    a = stimp_decel_mps2(sim.green.stimp_ft)
    hole_y = sim.green.hole_m[1]
    print("Fast balls at the cup, on a 1 x 20 m flat strip (stimp 10) so that they can roll out. "
          f"'Free roll' is where the ball would stop with no cup, at the stimp deceleration {a:.3f} m/s².\n")
    rows, all_out = [], True
    for f in (0.0, 0.5):
        for v in (2.0, 2.5, 3.0, 4.0):
            result = arrive_at_cup(sim, v, f * CUP_RADIUS_M)
            outcome, deflection, hop = cup_outcome(sim, result)
            all_out &= outcome != "holed"
            past = result.final_position_m[1] - hole_y
            free = v**2 / (2 * a) - ARRIVAL_LEAD_M
            exit_speed = math.sqrt(2 * a * max(0.0, past - CUP_RADIUS_M))
            estimate = f"{1000 * back_edge_throw_m(v):.1f}" if f == 0.0 else "–"
            rows.append((f"{f:g} R", f"{v:g}", cell(outcome, deflection) if outcome != "lip" else
                         f"lip {deflection:+.2f}°", f"{hop:.1f}", estimate, f"{past:.2f}", f"{free:.2f}",
                         f"{exit_speed:.2f}", result.stop_reason.value))
    table(("offset", "entry (m/s)", "outcome", "hop (mm)", "rigid-edge throw (mm)", "stopped past cup centre (m)",
           "free roll (m)", "speed leaving the cup, from the roll-out (m/s)", "stop"), rows)
    print("Hop: the highest rise of the ball's centre above its resting height. Rigid-edge throw: "
          "putter.world.probes.back_edge_throw_m, a centred ball falling freely over the cup and meeting a "
          "rigid, frictionless far edge without restitution.\n")
    lips = []
    for f in (0.8, 0.9):
        for v in (0.8, 1.0, 1.2):
            outcome, deflection, hop = cup_outcome(sim, arrive_at_cup(sim, v, f * CUP_RADIUS_M))
            lips.append((f"{f:g} R", f"{v:g}", cell(outcome, deflection), f"{hop:.1f}"))
    print("Lip-outs on the side of the rim, above their capture speed:\n")
    table(("offset", "entry (m/s)", "outcome", "hop (mm)"), lips)
    bounds.check("balls at 2.0, 2.5, 3.0, 4.0 m/s (centred and 0.5 R) do not drop", "none holed" if all_out else
                 "some holed", all_out)


DRIFT_STARTS_CELLS = ((0.0, 0.0), (0.3, 0.7), (0.5, 0.5), (0.9, 0.2))


def section_drift(bounds: Bounds, args) -> None:
    bearings = np.arange(16) * 22.5
    print("3 m straight rolls (released at √(2·0.549·3) = 1.815 m/s) on a flat 8 x 8 m green from its centre "
          "(4, 4) m, which is a grid vertex, and from 3 points inside a 1 cm cell (offsets in cells). "
          "Drift: sideways offset of the stopping point from the line, + = left.\n")
    results = {}
    for key in ("wide", "wide_plain"):
        sim = sim_for(key)
        cell_m = 0.01
        for ox, oy in DRIFT_STARTS_CELLS:
            start = np.asarray(sim.green.start_m) + cell_m * np.array([ox, oy])
            results[key, (ox, oy)] = [straight_roll_drift_m(sim, b, start_m=start) for b in bearings]
    rows = []
    for i, b in enumerate(bearings):
        ours, plain = results["wide", (0.0, 0.0)][i], results["wide_plain", (0.0, 0.0)][i]
        rows.append((f"{b:g}", *(f"{1000 * results['wide', s][i][0]:+.1f}" for s in DRIFT_STARTS_CELLS),
                     f"{ours[1]:.3f}", f"{1000 * plain[0]:+.1f}", f"{plain[1]:.3f}"))
    table(("bearing (°)", *(f"drift (mm), start +({ox:g}, {oy:g}) cell" for ox, oy in DRIFT_STARTS_CELLS),
           "roll (m), start +(0, 0)", "heightfield roll: drift (mm), start +(0, 0)", "heightfield: roll (m)"), rows)

    def worst(key, starts):
        return max(abs(d) for s in starts for d, _ in results[key, s])

    def rolls(key):
        return np.array([r for s in DRIFT_STARTS_CELLS for _, r in results[key, s]])

    rows = []
    ours = SceneSettings()
    for key, label in (("wide", f"ours: the rolling sphere ({ours.sphere_roll_timestep_s * 1000:g} ms substeps)"),
                       ("wide_plain", 'the heightfield: roll_contact="hfield" (RK4 1 ms, crossed twin)')):
        r = rolls(key)
        rows.append((label, f"{1000 * worst(key, DRIFT_STARTS_CELLS[:1]):.1f}",
                     f"{1000 * worst(key, DRIFT_STARTS_CELLS):.1f}",
                     f"{1000 * np.sqrt(np.mean([d * d for s in DRIFT_STARTS_CELLS for d, _ in results[key, s]])):.1f}",
                     f"{r.min():.3f}–{r.max():.3f}", f"{100 * np.ptp(r) / r.mean():.1f} %"))
    table(("settings", "worst |drift|, 16 rolls from the vertex (mm)", "worst |drift|, all 64 rolls (mm)",
           "rms drift, 64 rolls (mm)", "roll distance range (m)", "roll spread / mean"), rows)
    print("Contact chatter during the roll (from release until it slows to 0.05 m/s), start +(0, 0):\n")
    rows = []
    for key, label in (("wide", "ours"), ("wide_plain", "heightfield")):
        for b in (90.0, 22.5, 45.0):
            free, vz, rise = contact_chatter(sim_for(key), b)
            rows.append((label, f"{b:g}", f"{100 * free:.0f} %", f"{1000 * vz:.1f}", f"{1e6 * rise:.0f}"))
    table(("settings", "bearing (°)", "10 ms samples with no ball contact", "rms vertical speed (mm/s)",
           "highest rise of the ball's bottom above the green (µm)"), rows)
    w = worst("wide", DRIFT_STARTS_CELLS)
    bounds.check("worst |drift| over 64 rolls ≤ 20 mm (goal ≤ 5 mm)", f"{1000 * w:.1f} mm", w <= 0.020)
    bounds.check("roll distances within 3 % of each other (64 rolls)",
                 f"{100 * np.ptp(rolls('wide')) / rolls('wide').mean():.1f} %",
                 np.ptp(rolls("wide")) < 0.03 * rolls("wide").mean())


STRIKE_WINDOW_S = 1.2  # how long after separation `strike` watches the roll
SLIP_ROLLING_MPS = 0.005  # the skid has ended when the contact point slips less than this...
SLIP_ROLLING_SHARE = 0.05  # ...or this share of the speed (MuJoCo's soft contact keeps a few % in a steady roll)
SWINGS_RADPS = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)


def strike(sim: PuttSimulator, swing_radps: float, direction_deg: float = 90.0,
           window_s: float = STRIKE_WINDOW_S) -> dict:
    """Play one stroke up to the head's separation (the simulator's own reset and swing), read the ball's
    velocity and spin there, then step the roll as `putt` does for `window_s` and watch: when the skid
    ends (contact-point slip under SLIP_ROLLING_MPS or SLIP_ROLLING_SHARE of the speed) and the speed then,
    the slip left at the end of the window, whether the head touches the ball again, the ball's peak
    speed, its hop (the highest rise of its bottom above the green), and the arm's largest yaw rate.

    The stroke is the simulator's own (`PuttSimulator.stroke`), which leaves the data at separation."""
    m, d, s = sim.model, sim.data, sim.scene
    sim.check_command(swing_radps, direction_deg)
    sim.stroke(swing_radps, direction_deg)
    radius = m.geom_size[s.ball_geom][0]
    yaw_dof = int(m.joint("yaw").dofadr[0])

    def state():  # from qpos/qvel, which are current after mj_step (cvel lags by a step)
        qvel = d.qvel[s.ball_qvel]
        omega = np.zeros(3)  # a free joint's angular velocity is in the body frame: turn it to world
        mujoco.mju_rotVecQuat(omega, qvel[3:6], d.qpos[s.ball_qpos][3:7])
        slip = qvel[:3] + np.cross(omega, [0.0, 0.0, -radius])
        return omega, float(np.hypot(*qvel[:2])), float(np.hypot(*slip[:2]))

    omega, speed, slip = state()
    launch = speed
    forward = unit(direction_deg)
    spin = float(np.cross([0.0, 0.0, 1.0], [*forward, 0.0]) @ omega) * radius / max(launch, 1e-12)
    t_sep = d.time
    sim.roll.start()  # as the putt's roll, a 10 ms sample at a time
    skid_s = rolling_mps = None
    peak, rehit_steps, first_rehit_s, yaw_rate, counts = launch, 0, None, 0.0, dict.fromkeys(PHASES, 0)
    hop = 0.0
    while d.time - t_sep < window_s:
        sim.roll.step_sample(counts)
        hop = max(hop, float(d.qpos[s.ball_qpos][2]) - radius)  # the strip is flat at height 0
        _, speed, slip = state()  # MuJoCo's soft contact leaves a few mm/s of slip even in a steady roll
        if skid_s is None and slip <= max(SLIP_ROLLING_MPS, SLIP_ROLLING_SHARE * speed):
            skid_s, rolling_mps = d.time - t_sep, speed
        if sim.head_touches_ball():
            rehit_steps += 1
            first_rehit_s = d.time - t_sep if first_rehit_s is None else first_rehit_s
        peak = max(peak, speed)
        yaw_rate = max(yaw_rate, abs(float(d.qvel[yaw_dof])))
    return {"launch_mps": launch, "spin_fraction": spin, "skid_s": skid_s, "rolling_mps": rolling_mps,
            "end_slip_share": slip / max(speed, 1e-12),
            "rehit_steps": rehit_steps, "first_rehit_s": first_rehit_s, "peak_mps": peak, "yaw_rate": yaw_rate,
            "hop_m": hop, "head_speed_mps": sim.head_speed_mps}


def section_swing(bounds: Bounds, args) -> None:
    sim = sim_for("strip")
    print("Putts straight up a flat 1 x 20 m strip (stimp 10; the cup is 18 m away, out of the way). Launch "
          "speed: the ball's speed when the head separates (PuttResult.launch_speed_mps); head speed: the face's "
          f"speed along the aim as it meets the ball (PuttResult.head_speed_mps, the swing × {SWING_PIVOT_HEIGHT_M} m). Then {STRIKE_WINDOW_S:g} s of the roll are watched as `putt` steps it: the spin at launch "
          "(ωr/v; 1 = already rolling), when the skid ends (contact-point slip < 5 mm/s or 5 % of the speed; a "
          "sphere launched without spin then rolls at 5/7 = 0.714 of its launch speed, with spin ωr/v = s at "
          "(5 + 2s)/7), whether the head touches the ball again, the ball's peak speed, and its hop (the highest "
          "rise of its bottom above the green).\n")
    swings = np.array(SWINGS_RADPS)
    results = [sim.putt(w, 90.0) for w in swings]
    speeds = np.array([r.launch_speed_mps for r in results])
    slope, intercept = np.polyfit(swings, speeds, 1)
    fit = slope * swings + intercept
    r2 = 1 - np.sum((speeds - fit) ** 2) / np.sum((speeds - speeds.mean()) ** 2)
    rows, rehits, hops = [], [], {}
    for w, r, v, f in zip(swings, results, speeds, fit):
        k = strike(sim, w)
        assert k["launch_mps"] == v  # the same stroke as the putt
        if k["rehit_steps"]:
            rehits.append(f"{w:g}")
        rolled = "–" if k["skid_s"] is None else f"{k['rolling_mps']:.3f} ({k['rolling_mps'] / v:.3f})"
        rows.append((f"{w:g}", f"{r.head_speed_mps:.4f}", f"{v:.4f}", f"{v / r.head_speed_mps:.4f}",
                     f"{1000 * (v - f):+.1f}", f"{k['spin_fraction']:+.3f}",
                     "–" if k["skid_s"] is None else f"{1000 * k['skid_s']:.0f}", rolled,
                     f"{100 * k['end_slip_share']:.1f} %",
                     f"{k['rehit_steps']} (at {1000 * k['first_rehit_s']:.0f} ms)" if k["rehit_steps"] else "0",
                     f"{k['peak_mps']:.3f}", f"{1000 * k['hop_m']:.2f}", f"{k['yaw_rate']:.0f}", r.stop_reason.value))
        hops[w] = k["hop_m"]
    table(("swing (rad/s)", "head speed (m/s)", "launch speed (m/s)", "launch / head", "fit residual (mm/s)",
           "spin at launch ωr/v", "skid (ms)", "speed when rolling (m/s) (/ launch)", f"slip / speed at {STRIKE_WINDOW_S:g} s",
           "head–ball contact steps after separation", "peak ball speed after separation (m/s)", "hop (mm)",
           "arm's peak yaw rate after separation (rad/s)", "putt stop"), rows)
    scan = np.round(np.arange(0.1, 5.0001, 0.05), 2)
    rehit_scan = [w for w in scan if strike(sim, w)["rehit_steps"]]
    ratio = speeds / np.array([r.head_speed_mps for r in results])
    free_head = free_head_launch_ratio(sim)
    hop_max = max(h for w, h in hops.items() if 1.0 <= w <= 4.0)
    monotonic = bool(np.all(np.diff(speeds) > 0))
    fine = np.concatenate([fine_launch_slopes(sim, around_radps=w, bearing=90.0) for w in FINE_SWINGS_RADPS])
    table(("quantity", "measured"), [
        ("strictly increasing", "yes" if monotonic else "NO"),
        ("linear fit: slope", f"{slope:.4f} m/s per rad/s"),
        ("linear fit: intercept", f"{intercept:+.4f} m/s"),
        ("linear fit: R²", f"{r2:.6f}"),
        ("launch / head speed: range", f"{ratio.min():.4f}–{ratio.max():.4f}"),
        ("free head (1 + e) / (1 + m/M): the strike's e, the head's effective mass M at the face, ball 45.93 g",
         f"{free_head:.4f} (e = {strike_restitution(sim.model):.3f}, M = {strike_effective_mass_kg(sim):.4f} kg)"),
        ("launch / head speed against the free head, swings ≥ 1 rad/s",
         f"{100 * (ratio[swings >= 1.0].min() / free_head - 1):+.2f} to {100 * (ratio[swings >= 1.0].max() / free_head - 1):+.2f} %"),
        (f"launch slope between swings 0.1 % apart, ±0.5 % around {', '.join(map(str, FINE_SWINGS_RADPS))} rad/s",
         f"{fine.min():.3f}–{fine.max():.3f} m/s per rad/s (the fit: {slope:.3f})"),
        (f"swings (scan 0.1–5.0 rad/s, step 0.05) where the head hits the ball again within {STRIKE_WINDOW_S:g} s",
         f"{len(rehit_scan)} of {len(scan)}: {min(rehit_scan):g}–{max(rehit_scan):g} rad/s" if rehit_scan else "none"),
    ])
    bounds.check("launch speed strictly increasing in the swing command (15 points, 0.1–5 rad/s)",
                 "yes" if monotonic else "no", monotonic)
    bounds.check("linear fit R² ≥ 0.999", f"{r2:.6f}", r2 >= 0.999)
    bounds.check("the launch slope between swings 0.1 % apart within 25 % of the fit's",
                 f"{fine.min():.3f}–{fine.max():.3f}", bool(np.all(np.abs(fine / slope - 1) <= 0.25)))
    bounds.check("launch / head speed in 1.55–1.75 (real putters ≈ 1.6; 15 swings)",
                 f"{ratio.min():.4f}–{ratio.max():.4f}", 1.55 <= ratio.min() and ratio.max() <= 1.75)
    bounds.check("hop ≤ 2 mm at swings 1–4 rad/s (real putts: a millimetre or two)", f"{1000 * hop_max:.2f} mm",
                 hop_max <= 0.002)
    bounds.check("the head does not touch the ball again after separation (15 swings)",
                 f"re-hit at swing {', '.join(rehits)} rad/s" if rehits else "never", not rehits)


ROLL_SWINGS_RADPS = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
FINE_SWINGS_RADPS = (1.0, 2.5, 3.3, 4.0)
SLIDING_FRICTION = 0.4  # models/putting_green.xml: the ball's sliding friction on the green


def section_roll(bounds: Bounds, args) -> None:
    print("The skid and the roll after it, watched a 10 ms sample at a time as `putt` steps them "
          "(putter.world.probes.watch_roll), on the flat 1 x 20 m strip. Slip: ωr/v about the axis of rolling "
          "(1 = rolling), averaged over a stimpmeter release (1.83 m/s, pure roll) once it has slowed below "
          "0.8 of that, until 0.2 m/s.\n")
    rows, slips = [], []
    for stimp in (7.0, 10.0, 13.0):
        sim = PuttSimulator(flat_green(stimp_ft=stimp, size_m=(1.0, 20.0), start_m=(0.5, 1.0), hole_m=(0.5, 19.0)))
        w = watch_roll(sim, release_mps=STIMP_LAUNCH_SPEED_MPS, min_speed_mps=0.2)
        steady = w["spin_ratio"][w["speed_mps"] < 0.8 * STIMP_LAUNCH_SPEED_MPS]
        slips.append(abs(steady.mean() - 1.0))
        rows.append((f"{stimp:g}", f"{steady.mean():.4f}", f"{steady.min():.4f}–{steady.max():.4f}",
                     f"{1e6 * np.median(w['rise_m']):+.0f}"))
    table(("stimp (ft)", "ωr/v, mean", "ωr/v, range of the samples", "ball's bottom above the green, median (µm)"),
          rows)
    bounds.check("a steady roll slips ≤ 0.5 % (|ωr/v − 1|, stimp 7, 10, 13)", f"worst {100 * max(slips):.2f} %",
                 max(slips) <= 0.005)

    sim = sim_for("strip")
    roll_decel = stimp_decel_mps2(sim.green.stimp_ft)
    mu_g = SLIDING_FRICTION * GRAVITY
    print(f"Putts up the strip (stimp 10): the skid (Roll.skidding: until the contact point slips < 1 % of the "
          f"speed) against a sphere sliding at μs g = {mu_g:.2f} m/s² and launched with spin s, which rolls "
          f"from v1 = (5 + 2s)/7 of its launch speed v0 and then brakes at the stimp's a = {roll_decel:.3f} m/s²: its "
          "skid covers d = (v0² − v1²) / (2 μs g), and its share of the putt is d / (d + v1² / (2a)).\n")
    rows, frictions, shares = [], {}, []
    for swing in ROLL_SWINGS_RADPS:
        w = watch_roll(sim, swing_radps=swing, min_speed_mps=0.005)
        skid, t, v, xy = w["skidding"], w["times_s"], w["speed_mps"], w["positions_m"]
        end = int(np.argmin(skid))
        friction = skid_friction(w, gravity_mps2=GRAVITY)
        spin = w["spin_ratio"][0]
        v1 = (5 + 2 * spin) / 7 * v[0]
        skid_m, total_m = float(np.hypot(*(xy[end] - xy[0]))), float(np.hypot(*(xy[-1] - xy[0])))
        model_skid = (v[0] ** 2 - v1**2) / (2 * mu_g)
        model_share = model_skid / (model_skid + v1**2 / (2 * roll_decel))
        frictions[swing] = friction["friction"]
        shares.append(skid_m / total_m)
        rows.append((f"{swing:g}", f"{v[0]:.3f}", f"{math.degrees(math.atan2(w['vertical_mps'][0], v[0])):.2f}",
                     f"{spin:+.3f}", f"{1000 * t[end]:.0f}", f"{friction['deceleration_mps2']:.2f}",
                     f"{friction['friction']:.4f}", f"{v[end] / v[0]:.4f} ({(5 + 2 * spin) / 7:.4f})", f"{skid_m:.3f}",
                     f"{total_m:.3f}", f"{100 * skid_m / total_m:.1f} % ({100 * model_share:.1f} %)"))
    table(("swing (rad/s)", "launch (m/s)", "launch angle (°)", "spin at launch s", "skid (ms)",
           "skid deceleration (m/s²)", "friction on the normal impulse", "speed rolling / launch (model)",
           "skid (m)", "putt (m)", "skid share (model)"), rows)
    print(f"The skid's friction on the normal impulse the ball got (probes.skid_friction: speed lost over "
          f"g T + vz(T) − vz(0); the strike launches the ball slightly upward, so it decelerates at less than "
          f"μs g = {mu_g:.2f} m/s² until it lands) {min(frictions.values()):.4f}–{max(frictions.values()):.4f} "
          f"against μs = {SLIDING_FRICTION}; skid share {100 * min(shares):.1f}–{100 * max(shares):.1f} % of the "
          "putt (published: 15–20 %).\n")
    fast = [f for swing, f in frictions.items() if swing >= 1.0]
    bounds.check("the skid's friction on its normal impulse within 1 % of μs (swings 1–4 rad/s)",
                 f"{min(fast):.4f}–{max(fast):.4f}", all(abs(f / SLIDING_FRICTION - 1) <= 0.01 for f in fast))
    bounds.check("... and within 4 % at every swing (0.5–4 rad/s)",
                 f"{min(frictions.values()):.4f}–{max(frictions.values()):.4f}",
                 all(abs(f / SLIDING_FRICTION - 1) <= 0.04 for f in frictions.values()))

    flat_decel = stimp_decel_mps2(10.0)
    print("Released in pure roll at 1.83 m/s straight up and down planes of constant slope (2 x 12 m, stimp 10), "
          "against a rolling sphere's 5/7 g (sin a ± μ cos a), μ from the flat's stimp deceleration; and the "
          "USGA's two-way stimp on the slope, 2 up down / (up + down), against the green's 10 ft.\n")
    rows, errors = [], []
    for slope in (0.01, 0.02, 0.03):
        up, down = incline_rolls_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS)
        up_model, down_model = rolling_sphere_rolls_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS,
                                                      flat_decel_mps2=flat_decel)
        two_way = 2 * up * down / (up + down) / FOOT_M
        errors += [up / up_model - 1, down / down_model - 1, two_way / 10.0 - 1]
        rows.append((f"{100 * slope:g} %", f"{up:.3f} ({up_model:.3f})", f"{100 * (up / up_model - 1):+.2f} %",
                     f"{down:.3f} ({down_model:.3f})", f"{100 * (down / down_model - 1):+.2f} %",
                     f"{two_way:.3f} ({100 * (two_way / 10 - 1):+.2f} %)"))
    table(("slope", "uphill roll (m) (closed form)", "error", "downhill roll (m) (closed form)", "error",
           "two-way stimp (ft)"), rows)
    bounds.check("inclines and two-way stimp within 1 % of the closed forms (1–3 %)",
                 f"worst {100 * max(map(abs, errors)):.2f} %", max(map(abs, errors)) <= 0.01)


def section_break(bounds: Bounds, args) -> None:
    print(f"Released in pure roll at 1.83 m/s level (+x) across planes of constant slope rising along +y "
          f"({SIDE_SLOPE_GREEN_M[0]:g} x {SIDE_SLOPE_GREEN_M[1]:g} m, from {SIDE_SLOPE_RELEASE_M} m), on the "
          "default tangent-plane roll, against a point-mass rolling sphere integrated to its stop "
          "(putter.world.probes.rolling_sphere_side_roll_m: 5/7 g sin a downhill, 5/7 g mu cos a against the "
          "velocity, mu from the flat's stimp deceleration as for the inclines). Break: how far downhill of the "
          "release it stops. Path: the largest distance between the ball and the integration at the same time, "
          "over its 10 ms samples. Last column: the break against the same integration with mu = mu_r / r, "
          "the scene's rolling friction over the ball's radius (uncalibrated theory).\n")
    rows, errors = [], []
    for stimp in (7.0, 10.0, 13.0):
        for slope in (0.01, 0.02, 0.03):
            result = side_slope_roll(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS, stimp_ft=stimp)
            path = (result.ball_positions_m[:, :2] - SIDE_SLOPE_RELEASE_M) * (1.0, -1.0)
            decel = stimp_decel_mps2(stimp)
            along, downhill = rolling_sphere_side_roll_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS, flat_decel_mps2=decel)
            reference = rolling_sphere_side_roll_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS, flat_decel_mps2=decel,
                                                   times_s=result.times_s - result.times_s[0])
            theory = rolling_sphere_side_roll_m(slope, speed_mps=STIMP_LAUNCH_SPEED_MPS,
                                                flat_decel_mps2=5 / 7 * GRAVITY * rolling_friction_for_stimp(stimp)
                                                / BALL_RADIUS_M)
            rests = result.stop_reason is StopReason.AT_REST
            break_error, along_error = path[-1, 1] / downhill - 1, path[-1, 0] / along - 1
            errors += [abs(break_error), abs(along_error)] if rests else [math.inf]
            rows.append((f"{stimp:g}", f"{100 * slope:g} %", result.stop_reason.value,
                         f"{path[-1, 1]:.4f} ({downhill:.4f})", f"{100 * break_error:+.2f} %",
                         f"{path[-1, 0]:.4f} ({along:.4f})", f"{100 * along_error:+.3f} %",
                         f"{1000 * np.hypot(*(path - reference).T).max():.1f}",
                         f"{100 * (path[-1, 1] / theory[1] - 1):+.2f} %"))
    table(("stimp (ft)", "slope", "stop", "break (m) (integration)", "error", "roll along the release (m) "
           "(integration)", "error", "path, largest gap (mm)", "break vs mu_r / r"), rows)
    bounds.check("break and roll across 1–3 % side slopes within 1 % of the integration (stimp 7, 10, 13)",
                 f"worst {100 * max(errors):.2f} %", max(errors) <= 0.01)


DIRECTIONS_DEG = (-180.0, -150.0, -120.0, -90.0, -60.0, -30.0, -5.0, 0.0, 30.0, 45.0, 60.0, 90.0, 123.07,
                  150.0, 179.0, 180.0)


def section_direction(bounds: Bounds, args) -> None:
    sim = sim_for("wide")
    print("Putts at swing 1.0 rad/s from the centre of the flat 8 x 8 m green; error = bearing of the ball's "
          "velocity at separation − direction command.\n")
    rows, errors = [], []
    for command in DIRECTIONS_DEG:
        result = sim.putt(1.0, command)
        error = wrap_deg(result.launch_direction_deg - command)
        errors.append(abs(error))
        rows.append((f"{command:g}", f"{result.launch_direction_deg:.5f}", f"{error:+.5f}"))
    table(("command (°)", "launch direction (°)", "error (°)"), rows)
    bounds.check(f"|direction error| ≤ 0.05° ({len(DIRECTIONS_DEG)} directions)", f"worst {max(errors):.5f}°",
                 max(errors) <= 0.05)


def settle(sim: PuttSimulator, position_m, seconds: float) -> dict:
    """Set the ball down at rest at `position_m`; report the putt's stop, then keep stepping
    `seconds` more and report the creep."""
    result = sim.release(position_m, (0.0, 0.0))
    s, d = sim.scene, sim.data
    before = d.qpos[s.ball_qpos][:2].copy()
    speeds, counts = [], dict.fromkeys(PHASES, 0)
    for _ in range(int(round(seconds / (10 * s.timestep_s)))):
        sim.roll.step_sample(counts)  # as the putt's roll steps it
        speeds.append(float(np.linalg.norm(d.qvel[s.ball_qvel][:3])))
    after = d.qpos[s.ball_qpos][:2].copy()
    moved = result.final_position_m[:2] - np.asarray(position_m, float)
    return {"result": result, "moved_m": float(np.hypot(*moved)), "moved_bearing": bearing_deg(moved),
            "creep_mmps": 1000 * float(np.hypot(*(after - before))) / seconds,
            "max_speed_after_mmps": 1000 * max(speeds) if speeds else 0.0}


def section_slope(bounds: Bounds, args) -> None:
    green = load_green(resolve_green("single_hill"))
    sim = PuttSimulator(green)
    n_rows, n_cols = green.heights_m.shape
    dy, dx = green.size_m[1] / (n_rows - 1), green.size_m[0] / (n_cols - 1)
    gy, gx = np.gradient(green.heights_m, dy, dx)
    slope = np.hypot(gx, gy)
    y, x = np.meshgrid(np.linspace(0, green.size_m[1], n_rows), np.linspace(0, green.size_m[0], n_cols),
                       indexing="ij")
    xy = np.stack([x, y], axis=-1)
    usable = (green.edge_distance_m(xy) > 0.5) & (np.hypot(x - green.hole_m[0], y - green.hole_m[1]) > 0.3)
    i, j = np.unravel_index(np.argmax(np.where(usable, slope, -1.0)), slope.shape)
    point = (float(x[i, j]), float(y[i, j]))
    downhill = bearing_deg((-gx[i, j], -gy[i, j]))
    hill = settle(sim, point, 1.0)
    r = hill["result"]
    print("A ball set down at rest (zero velocity) with the arm lifted clear. The simulator calls it at rest "
          f"when its speed stays under {sim.rest_speed_mps * 1000:g} mm/s for {sim.rest_duration_s:g} s; "
          "'creep' keeps stepping 5 s (single_hill: 1 s) after that and measures how far it moves.\n")
    table(("quantity", "measured"), [
        ("single_hill steepest point (≥ 0.5 m from the edge, ≥ 0.3 m from the hole)",
         f"({point[0]:.2f}, {point[1]:.2f}) m, slope {100 * slope[i, j]:.1f} %, downhill bearing {downhill:.1f}°"),
        ("outcome", f"{r.stop_reason.value} after {r.sim_time_s:.2f} s, at ({r.final_position_m[0]:.2f}, "
                    f"{r.final_position_m[1]:.2f}) m"),
        ("distance moved / bearing of the move", f"{hill['moved_m']:.3f} m / {hill['moved_bearing']:.1f}° "
                                                 f"({wrap_deg(hill['moved_bearing'] - downhill):+.1f}° from downhill)"),
        ("initial direction of travel (first 0.2 s)",
         f"{bearing_deg(r.ball_positions_m[20, :2] - r.ball_positions_m[0, :2]):.1f}°"),
    ])
    rolled = hill["moved_m"] > 0.05 and abs(wrap_deg(bearing_deg(r.ball_positions_m[20, :2] - r.ball_positions_m[0, :2])
                                                     - downhill)) < 10
    bounds.check("a ball at rest on single_hill's steepest point rolls downhill",
                 f"moved {hill['moved_m']:.2f} m", rolled)

    print("Planes of constant slope (3 x 3 m, stimp 10, uphill = +y), ball set down at rest at (1.5, 1.5) m:\n")
    rows, stays = [], {}
    for s in (0.01, 0.02, 0.03, 0.05, 0.07, 0.075, 0.08, 0.085, 0.10):
        out = settle(PuttSimulator(sloped_green(s)), (1.5, 1.5), 5.0)
        res = out["result"]
        stays[s] = res.stop_reason is StopReason.AT_REST and out["creep_mmps"] < 5.0
        rows.append((f"{100 * s:g} %", res.stop_reason.value, f"{res.sim_time_s:.2f}", f"{1000 * out['moved_m']:.2f}",
                     f"{out['creep_mmps']:.4f}" if res.stop_reason is StopReason.AT_REST else "–"))
    table(("slope", "stop", "stop time (s)", "moved before the stop (mm)", "creep over the next 5 s (mm/s)"), rows)

    low, high = 0.05, 0.12
    for _ in range(10):
        mid = 0.5 * (low + high)
        out = settle(PuttSimulator(sloped_green(mid)), (1.5, 1.5), 1.0)
        low, high = (mid, high) if out["result"].stop_reason is StopReason.AT_REST else (low, mid)
    theory = rolling_friction_for_stimp(10.0) / BALL_RADIUS_M
    print(f"Steepest slope that holds a ball at rest (bisection, stop = at_rest): {100 * low:.2f}–{100 * high:.2f} %; "
          f"MuJoCo's rolling-friction limit tan θ = μr / r = {rolling_friction_for_stimp(10.0):.5f} / "
          f"{BALL_RADIUS_M:.6f} = {100 * theory:.2f} %.\n")
    bounds.check("a ball at rest on a 2 % slope stays (at_rest, creep < 5 mm/s)",
                 "stays" if stays[0.02] else "rolls", stays[0.02])


SECTIONS = {
    "stimp": ("1. Stimp calibration", section_stimp),
    "capture": ("2. Cup capture, centred", section_capture),
    "offcentre": ("3. Cup capture off centre", section_offcentre),
    "fast": ("4. Fast balls", section_fast),
    "drift": ("5. Straight rolls on a flat green", section_drift),
    "swing": ("6. Swing command → launch speed", section_swing),
    "roll": ("6b. The skid and the roll: slip, skid share, inclines", section_roll),
    "break": ("6c. The break across a side slope", section_break),
    "direction": ("7. Direction at separation", section_direction),
    "slope": ("8. At rest on a slope", section_slope),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", choices=sorted(SECTIONS), metavar="NAME",
                        help=f"run only this section (repeatable): {', '.join(SECTIONS)}")
    parser.add_argument("--no-figure", action="store_true", help="do not draw docs/figures/physics_capture.png")
    parser.add_argument("--list", action="store_true", help="list the sections and exit")
    args = parser.parse_args(argv)
    if args.list:
        for name, (title, _) in SECTIONS.items():
            print(f"{name:10s} {title}")
        return 0
    bounds = Bounds()
    print(f"MuJoCo {mujoco.__version__}, numpy {np.__version__}\n")
    total = time.perf_counter()
    for name in args.only or SECTIONS:
        title, run = SECTIONS[name]
        print(f"### {title} (`--only {name}`)\n")
        started = time.perf_counter()
        run(bounds, args)
        print(f"(section {name}: {time.perf_counter() - started:.1f} s)\n")
    failed = [row for row in bounds.rows if not row[2]]
    print(f"{len(bounds.rows) - len(failed)}/{len(bounds.rows)} bounds pass; total {time.perf_counter() - total:.1f} s")
    for what, measured, _ in failed:
        print(f"FAILED: {what}: {measured}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
