"""Summary and plots of a regrasp run, from a bag or from in-memory series (ROS-free).

The demo and `regrasp report BAG` write the same files: DIR/summary.json and DIR/plots/*.png.
Every stream is optional, so a hardware bag (no /sim/ground_truth) is judged on the tracker's y:

- y0, y_final: ground truth when the bag has it, else the tracker's valid states, else the
  supervisor's y (the key `y_source` says which);
- y_goal: the supervisor's y_goal (SupervisorStatus), the paper's y_d;
- error_m = |y_final - y_goal|; success: error_m <= tolerance_m, not dropped, not aborted;
- dropped: the bar left the jaws (ground truth in_jaws false); without ground truth, an ABORT whose
  reason mentions a drop; None when nothing tells;
- regrasp_time_s: from the start of the first phase after IDLE to the start of DONE;
- phases: each run of one SupervisorStatus phase, with start_s and end_s (relative to t0_s);
- max_normal_force_n: largest commanded f_N (NormalForceCommand, else SupervisorStatus);
- timing (see `timing_summary`): the supervisor's control period (p50, p99) and missed periods on
  the clock it runs on, the graph's latency on the wall clock from an image reaching the tracker to
  the first force command computed from it (p50, p99, carried in the messages), the same from the
  image's exposure (only when the stamps are on the wall clock, i.e. in real time), and the control
  steps that used a stale object state, over the regrasp (first phase after IDLE to DONE/ABORT).

Times are the messages' header stamps (the measurement time: ObjectState carries the image's
stamp), seconds after t0_s, the earliest stamp of the run; a message without a stamp uses its bag
timestamp.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from regrasp_common import topics
from regrasp_common.goal import regrasp_succeeded
from regrasp_common.stamps import stamp_nanoseconds

DEFAULT_TOLERANCE_M = 0.002
PHASE_NAMES = (
    "IDLE",
    "IMPULSE",
    "ENERGY_PUMPING",
    "RELEASE_BRAKE",
    "FREE_FLIGHT",
    "CATCH",
    "SLIDE",
    "HOLD",
    "DONE",
    "ABORT",
)
PHASE_IDLE, PHASE_DONE, PHASE_ABORT = 0, 8, 9
PLOT_FILES = (
    "y.png",
    "energy.png",
    "gripper_accel.png",
    "normal_force.png",
    "timing.png",
    "overview.png",
)
# Stamps this far apart are on different clocks (sim time starts near 0, the system clock near
# 1.7e9 s): no exposure-to-command latency can be told from them.
SAME_CLOCK_S = 1e5


@dataclass
class Stream:
    """One topic's samples: times t (s, absolute) and named columns of the same length."""

    t: list = field(default_factory=list)
    cols: dict = field(default_factory=dict)

    def add(self, t: float, **values) -> None:
        self.t.append(t)
        for k, v in values.items():
            self.cols.setdefault(k, []).append(v)

    def __len__(self) -> int:
        return len(self.t)

    def array(self, name: str) -> np.ndarray:
        return np.asarray(self.cols.get(name, []))

    def times(self, t0: float) -> np.ndarray:
        return np.asarray(self.t, dtype=float) - t0


@dataclass
class RunSeries:
    """The streams a report is made of; the demo may fill these directly instead of a bag.

    ground_truth: y, y_dot, in_jaws (and gripper_velocity from a bag) · tracked: y, y_dot, valid ·
    status: phase, phase_name, energy, goal_energy, y, y_goal, accel_cmd, normal_force_cmd,
    reason · accel_cmd: accel · force_cmd: normal_force · driver: applied_force, commanded_force.
    """

    ground_truth: Stream = field(default_factory=Stream)
    tracked: Stream = field(default_factory=Stream)
    status: Stream = field(default_factory=Stream)
    accel_cmd: Stream = field(default_factory=Stream)
    force_cmd: Stream = field(default_factory=Stream)
    driver: Stream = field(default_factory=Stream)
    counts: dict = field(default_factory=dict)  # messages per topic, informative

    def t0(self) -> float:
        starts = [s.t[0] for s in self.streams().values() if len(s)]
        return min(starts) if starts else 0.0

    def streams(self) -> dict[str, Stream]:
        return {
            "ground_truth": self.ground_truth,
            "tracked": self.tracked,
            "status": self.status,
            "accel_cmd": self.accel_cmd,
            "force_cmd": self.force_cmd,
            "driver": self.driver,
        }


# --- from a bag ----------------------------------------------------------------------------------
def _stamp_s(msg, bag_ns: int) -> float:
    ns = stamp_nanoseconds(msg.header.stamp)
    return (ns if ns > 0 else bag_ns) * 1e-9


def _time_s(t) -> float:
    """A builtin_interfaces/Time in seconds (nan for zero: unknown)."""
    ns = stamp_nanoseconds(t)
    return ns * 1e-9 if ns > 0 else math.nan


def series_from_bag(bag_path: str | Path) -> RunSeries:
    """Read the report's streams from a bag (any topic may be missing; the graph's namespace is
    found from the topics' names)."""
    from regrasp_bringup.bags import open_bag

    s = RunSeries()
    with open_bag(bag_path) as bag:
        s.counts = {name: info.count for name, info in bag.topics.items()}
        ns = topics.find_namespace(bag.topics)
        kinds = {
            topics.resolve(t, ns): t
            for t in (
                topics.GROUND_TRUTH,
                topics.OBJECT_STATE,
                topics.SUPERVISOR_STATUS,
                topics.GRIPPER_ACCEL_CMD,
                topics.NORMAL_FORCE_CMD,
                topics.GRIPPER_DRIVER_STATUS,
            )
        }
        present = sorted(set(kinds) & set(bag.topics))
        if not present:
            return s
        for raw in bag.messages(present):
            m = bag.deserialize(raw)
            t = _stamp_s(m, raw.timestamp_ns)
            kind = kinds[raw.topic]
            if kind == topics.GROUND_TRUTH:
                s.ground_truth.add(
                    t,
                    y=m.y,
                    y_dot=m.y_dot,
                    in_jaws=bool(m.in_jaws),
                    gripper_velocity=m.gripper_velocity,
                )
            elif kind == topics.OBJECT_STATE:
                s.tracked.add(t, y=m.y, y_dot=m.y_dot, valid=bool(m.valid))
            elif kind == topics.SUPERVISOR_STATUS:
                s.status.add(
                    t,
                    phase=int(m.phase),
                    phase_name=m.phase_name,
                    energy=m.energy,
                    goal_energy=m.goal_energy,
                    y=m.y,
                    y_goal=m.y_goal,
                    accel_cmd=m.accel_cmd,
                    normal_force_cmd=m.normal_force_cmd,
                    reason=m.reason,
                    toss=int(getattr(m, "toss", 0)),
                    nu_over_m=float(getattr(m, "nu_over_m", math.nan)),
                    nu_over_m_sigma=float(getattr(m, "nu_over_m_sigma", math.nan)),
                    mu_over_m=float(getattr(m, "mu_over_m", math.nan)),
                    mu_over_m_sigma=float(getattr(m, "mu_over_m_sigma", math.nan)),
                    step_time=_time_s(m.step_time),
                    object_age=m.object_age,
                    object_stale=bool(m.object_stale),
                )
            elif kind == topics.GRIPPER_ACCEL_CMD:
                s.accel_cmd.add(t, accel=m.accel.linear.z)
            elif kind == topics.NORMAL_FORCE_CMD:
                s.force_cmd.add(
                    t,
                    normal_force=m.normal_force,
                    exposure=_time_s(m.exposure),
                    image_received=_time_s(m.image_received),
                    published=_time_s(m.published),
                )
            elif kind == topics.GRIPPER_DRIVER_STATUS:
                s.driver.add(t, applied_force=m.applied_force, commanded_force=m.commanded_force)
    return s


# --- summary -------------------------------------------------------------------------------------
def _f(x) -> float | None:
    """A JSON-safe float (None for missing or non-finite)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def phase_segments(series: RunSeries) -> list[dict]:
    """Contiguous runs of one supervisor phase: phase, name, start_s, end_s (relative to t0)."""
    st = series.status
    if not len(st):
        return []
    t = st.times(series.t0())
    phase, names, reasons = st.cols["phase"], st.cols.get("phase_name"), st.cols.get("reason")
    out: list[dict] = []
    for i, p in enumerate(phase):
        if out and out[-1]["phase"] == p:
            continue
        if out:
            out[-1]["end_s"] = float(t[i])
        name = (
            names[i]
            if names and names[i]
            else PHASE_NAMES[p]
            if 0 <= p < len(PHASE_NAMES)
            else str(p)
        )
        out.append(
            {
                "phase": int(p),
                "name": name,
                "start_s": float(t[i]),
                "end_s": float(t[-1]),
                "reason": reasons[i] if reasons else "",
            }
        )
    return out


def _regrasp_window(st: Stream) -> tuple[int, int] | None:
    """Indices [first, last] of the status samples of the regrasp: from the first phase after
    IDLE to the first DONE or ABORT sample."""
    phase = st.cols.get("phase", [])
    first = next((i for i, p in enumerate(phase) if p != PHASE_IDLE), None)
    if first is None:
        return None
    last = next(
        (i for i in range(first, len(phase)) if phase[i] in (PHASE_DONE, PHASE_ABORT)),
        len(phase) - 1,
    )
    return first, last


def _ms(x) -> float | None:
    return _f(None if x is None else 1e3 * x)


def timing_summary(series: RunSeries, control_period_s: float | None = None) -> dict:
    """Timing of the regrasp from the messages (keys in ms where named so; None when unknown).

    control_period_p50_ms/p99_ms: gaps between the supervisor's control steps on its own clock
    (SupervisorStatus.step_time); missed_periods: control periods without a step (a gap of n
    periods misses n - 1), against `control_period_s` (default: the median gap).
    graph_latency_p50_ms/p99_ms: wall clock from an image reaching the tracker
    (ObjectState.received, carried in NormalForceCommand.image_received) to the first force command
    computed from it being published (NormalForceCommand.published). exposure_to_command_p99_ms:
    the same from the image's exposure stamp (real time only: in lockstep it is on sim time).
    stale_object_states: control steps whose newest object state was older than the camera's
    schedule allows (SupervisorStatus.object_stale).
    """
    out = {
        "control_period_p50_ms": None,
        "control_period_p99_ms": None,
        "missed_periods": None,
        "control_steps": 0,
        "graph_latency_p50_ms": None,
        "graph_latency_p99_ms": None,
        "graph_latency_max_ms": None,
        "exposure_to_command_p99_ms": None,
        "stale_object_states": None,
    }
    st = series.status
    win = _regrasp_window(st) if len(st) else None
    if win is None:
        return out
    i0, i1 = win
    t_lo, t_hi = st.t[i0], st.t[i1]
    steps = np.asarray(st.cols.get("step_time", [])[i0 : i1 + 1], dtype=float)
    steps = steps[np.isfinite(steps)]
    out["control_steps"] = int(len(steps))
    if len(steps) >= 2:
        gaps = np.diff(steps)
        nominal = control_period_s or float(np.median(gaps))
        out["control_period_p50_ms"] = _ms(np.percentile(gaps, 50))
        out["control_period_p99_ms"] = _ms(np.percentile(gaps, 99))
        if nominal > 0:
            out["missed_periods"] = int(np.sum(np.maximum(np.round(gaps / nominal) - 1, 0)))
    stale = st.cols.get("object_stale")
    if stale is not None:
        out["stale_object_states"] = int(np.sum(np.asarray(stale[i0 : i1 + 1], dtype=bool)))
    fc = series.force_cmd
    if len(fc) and "published" in fc.cols:
        t = np.asarray(fc.t, dtype=float)
        pub = fc.array("published").astype(float)
        rec = fc.array("image_received").astype(float)
        exp = fc.array("exposure").astype(float)
        keep = (t >= t_lo) & (t <= t_hi) & np.isfinite(pub) & np.isfinite(rec)
        pub, rec, exp = pub[keep], rec[keep], exp[keep]
        # The first command computed from each image (later ones reuse the same image).
        _, first = np.unique(rec, return_index=True)
        first.sort()
        if len(first):
            lat = pub[first] - rec[first]
            out["graph_latency_p50_ms"] = _ms(np.percentile(lat, 50))
            out["graph_latency_p99_ms"] = _ms(np.percentile(lat, 99))
            out["graph_latency_max_ms"] = _ms(np.max(lat))
            e2c = pub[first] - exp[first]
            e2c = e2c[np.isfinite(e2c)]
            if len(e2c) and np.all(np.abs(e2c) < SAME_CLOCK_S):
                out["exposure_to_command_p99_ms"] = _ms(np.percentile(e2c, 99))
    return out


def summarize(
    series: RunSeries,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    control_period_s: float | None = None,
) -> dict:
    """The run summary (see the module doc for each key)."""
    if not (tolerance_m > 0 and math.isfinite(tolerance_m)):
        from regrasp_common.config import ConfigError

        raise ConfigError(f"tolerance_m = {tolerance_m!r} must be a positive number of metres")
    t0 = series.t0()
    gt, tr, st = series.ground_truth, series.tracked, series.status
    y0 = y_final = None
    source = None
    if len(gt):
        source, y = "ground_truth", gt.array("y")
        y0, y_final = y[0], y[-1]
    elif len(tr) and tr.array("valid").any():
        source, y = "tracker", tr.array("y")[tr.array("valid").astype(bool)]
        y0, y_final = y[0], y[-1]
    elif len(st):
        source, y = "supervisor", st.array("y")
        y0, y_final = y[0], y[-1]
    y_goal = st.array("y_goal")[-1] if len(st) else None
    error = abs(y_final - y_goal) if y_final is not None and y_goal is not None else None

    phases = phase_segments(series)
    final_phase = phases[-1]["name"] if phases else None
    aborted = bool(phases) and phases[-1]["phase"] == PHASE_ABORT
    if len(gt):
        # Dropped: the bar is out of the jaws at the end (ground truth's in_jaws: 0 <= y <= L and
        # the pads touch it). The pads may lose touch for a moment in free flight, when the toss
        # opens them to f_min: that alone is no drop.
        dropped = not bool(gt.array("in_jaws")[-1])
    elif aborted:
        dropped = "drop" in phases[-1]["reason"].lower()
    else:
        dropped = None if not phases else False

    start = next((p["start_s"] for p in phases if p["phase"] != PHASE_IDLE), None)
    done = next((p["start_s"] for p in phases if p["phase"] == PHASE_DONE), None)
    regrasp_time = done - start if start is not None and done is not None else None

    if len(series.force_cmd):
        fmax = np.max(series.force_cmd.array("normal_force"))
    elif len(st):
        fmax = np.max(st.array("normal_force_cmd"))
    else:
        fmax = None
    applied = np.max(series.driver.array("applied_force")) if len(series.driver) else None

    track_rms = track_max = None
    valid = tr.array("valid").astype(bool) if len(tr) else np.zeros(0, bool)
    if len(gt) >= 2 and valid.any():
        tt = tr.times(t0)[valid]
        gtt = gt.times(t0)
        inside = (tt >= gtt[0]) & (tt <= gtt[-1])
        if inside.any():
            err = tr.array("y")[valid][inside] - np.interp(tt[inside], gtt, gt.array("y"))
            track_rms, track_max = np.sqrt(np.mean(err**2)), np.max(np.abs(err))

    success = regrasp_succeeded(
        error,
        tolerance_m,
        dropped=dropped is True,
        controller_success=False if aborted else None,
    )
    ends = [s.t[-1] for s in series.streams().values() if len(s)]
    return {
        "success": success,
        "y_source": source,
        "y0": _f(y0),
        "y_goal": _f(y_goal),
        "y_final": _f(y_final),
        "error_m": _f(error),
        "tolerance_m": float(tolerance_m),
        "dropped": dropped,
        "final_phase": final_phase,
        "regrasp_time_s": _f(regrasp_time),
        "max_normal_force_n": _f(fmax),
        "max_applied_normal_force_n": _f(applied),
        "tracking_error_rms_m": _f(track_rms),
        "tracking_error_max_m": _f(track_max),
        "t0_s": float(t0),
        "duration_s": float(max(ends) - t0) if ends else 0.0,
        "phases": phases,
        "tosses": toss_records(series, phases),
        "estimate": estimates(series),
        "counts": dict(series.counts),
        "timing": timing_summary(series, control_period_s),
    }


def _y_stream(series: RunSeries):
    """(times relative to t0, y) of the best y the run has: ground truth, else the tracker."""
    t0 = series.t0()
    gt, tr = series.ground_truth, series.tracked
    if len(gt):
        return gt.times(t0), gt.array("y"), "ground_truth"
    if len(tr):
        valid = tr.array("valid").astype(bool)
        return tr.times(t0)[valid], tr.array("y")[valid], "tracker"
    return np.zeros(0), np.zeros(0), None


def toss_records(series: RunSeries, phases: list[dict]) -> list[dict]:
    """Each toss of the run (docs/recovery.md): its start (impulse), release, apex (highest y
    between the release and the end of the catch clamp) and catch (y when the clamp closed and
    when it ended), in the y of `y_source` (ground truth when the bag has it)."""
    t, y, source = _y_stream(series)
    if not len(t):
        return []

    def y_at(ts):
        return _f(np.interp(ts, t, y)) if ts is not None else None

    out: list[dict] = []
    for k, p in enumerate(phases):
        if p["name"] != "impulse":
            continue
        rest = phases[k + 1 :]
        nxt = next((i for i, q in enumerate(rest) if q["name"] == "impulse"), len(rest))
        mine = rest[:nxt]
        release = next((q["start_s"] for q in mine if q["name"] == "release_brake"), None)
        catch = next((q for q in mine if q["name"] == "catch"), None)
        apex = None
        if release is not None:
            end = catch["end_s"] if catch is not None else mine[-1]["end_s"] if mine else t[-1]
            inside = (t >= release) & (t <= end)
            apex = _f(np.max(y[inside])) if inside.any() else None
        out.append(
            {
                "index": len(out) + 1,
                "start_s": p["start_s"],
                "y_start": y_at(p["start_s"]),
                "release_s": release,
                "y_apex": apex,
                "catch_s": catch["start_s"] if catch is not None else None,
                "y_catch": y_at(catch["start_s"]) if catch is not None else None,
                "y_caught": y_at(catch["end_s"]) if catch is not None else None,
                "y_source": source,
            }
        )
    return out


def estimates(series: RunSeries) -> dict:
    """The supervisor's last nu/m and mu/m estimates (None while unknown)."""
    st = series.status
    out = {}
    for key in ("nu_over_m", "mu_over_m"):
        v = st.array(key) if len(st) else np.zeros(0)
        s = st.array(f"{key}_sigma") if len(st) else np.zeros(0)
        finite = np.isfinite(v) if len(v) else np.zeros(0, bool)
        i = int(np.nonzero(finite)[0][-1]) if finite.any() else None
        out[key] = {
            "value": _f(v[i]) if i is not None else None,
            "sigma": _f(s[i]) if i is not None else None,
        }
    return out


# --- plots ---------------------------------------------------------------------------------------
_PHASE_COLOURS = (
    "#ffffff",
    "#fde0dd",
    "#fcc5c0",
    "#fa9fb5",
    "#deebf7",
    "#c6dbef",
    "#c7e9c0",
    "#fff7bc",
    "#d9d9d9",
    "#ff6666",
)


def _mark_phases(ax, phases: list[dict], label: bool = False) -> None:
    for p in phases:
        if p["phase"] == PHASE_IDLE:
            continue
        ax.axvspan(
            p["start_s"],
            max(p["end_s"], p["start_s"]),
            alpha=0.35,
            lw=0,
            color=_PHASE_COLOURS[p["phase"] % len(_PHASE_COLOURS)],
        )
        if label:
            ax.text(
                p["start_s"],
                1.0,
                p["name"].lower(),
                transform=ax.get_xaxis_transform(),
                rotation=90,
                va="top",
                ha="left",
                fontsize=7,
            )


def _plot_y(ax, s: RunSeries, t0: float) -> None:
    if len(s.ground_truth):
        ax.plot(
            s.ground_truth.times(t0), s.ground_truth.array("y"), "k-", lw=1.2, label="ground truth"
        )
    if len(s.tracked):
        v = s.tracked.array("valid").astype(bool)
        ax.plot(
            s.tracked.times(t0)[v],
            s.tracked.array("y")[v],
            ".",
            ms=2,
            label="tracked (ObjectState)",
        )
    if len(s.status):
        ax.plot(s.status.times(t0), s.status.array("y_goal"), "g--", lw=1, label="y goal")
    ax.set_ylabel("y [m]")


def _plot_energy(ax, s: RunSeries, t0: float) -> None:
    if len(s.status):
        ax.plot(s.status.times(t0), s.status.array("energy"), lw=1, label="energy (10)")
        ax.plot(s.status.times(t0), s.status.array("goal_energy"), "r--", lw=1, label="goal energy")
    ax.set_ylabel("energy [J]")


def _plot_accel(ax, s: RunSeries, t0: float) -> None:
    if len(s.accel_cmd):
        ax.plot(
            s.accel_cmd.times(t0), s.accel_cmd.array("accel"), lw=1, label="command (AccelStamped)"
        )
    elif len(s.status):
        ax.plot(s.status.times(t0), s.status.array("accel_cmd"), lw=1, label="command (status)")
    ax.set_ylabel("gripper accel [m/s²]")


def _plot_force(ax, s: RunSeries, t0: float) -> None:
    if len(s.force_cmd):
        ax.plot(s.force_cmd.times(t0), s.force_cmd.array("normal_force"), lw=1, label="f_N command")
    elif len(s.status):
        ax.plot(
            s.status.times(t0),
            s.status.array("normal_force_cmd"),
            lw=1,
            label="f_N command (status)",
        )
    if len(s.driver):
        ax.plot(
            s.driver.times(t0), s.driver.array("applied_force"), lw=1, label="f_N applied (driver)"
        )
    ax.set_ylabel("normal force [N]")


def _plot_timing(ax, s: RunSeries, t0: float) -> None:
    st = s.status
    if len(st) >= 2 and "step_time" in st.cols:
        steps = st.array("step_time").astype(float)
        ok = np.isfinite(steps[1:]) & np.isfinite(steps[:-1])
        ax.plot(
            st.times(t0)[1:][ok],
            1e3 * np.diff(steps)[ok],
            lw=0.8,
            label="control period (supervisor's clock)",
        )
    fc = s.force_cmd
    if len(fc) and "published" in fc.cols:
        pub, rec = fc.array("published").astype(float), fc.array("image_received").astype(float)
        ok = np.isfinite(pub) & np.isfinite(rec)
        if ok.any():
            _, first = np.unique(rec[ok], return_index=True)
            first.sort()
            ax.plot(
                fc.times(t0)[ok][first],
                1e3 * (pub[ok][first] - rec[ok][first]),
                ".",
                ms=2,
                label="graph latency: image at tracker -> force command",
            )
    ax.set_ylabel("time [ms]")


_PANELS = (
    ("y.png", "y: tracked and ground truth", _plot_y),
    ("energy.png", "energy and goal energy", _plot_energy),
    ("gripper_accel.png", "gripper acceleration command", _plot_accel),
    ("normal_force.png", "normal force", _plot_force),
    ("timing.png", "timing: control period and graph latency (wall clock)", _plot_timing),
)


def write_plots(series: RunSeries, plots_dir: str | Path) -> list[Path]:
    """One PNG per quantity and an overview of all, with the phases shaded and named."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plots_dir = Path(plots_dir)
    plots_dir.mkdir(parents=True, exist_ok=True)
    t0, phases = series.t0(), phase_segments(series)
    written = []

    def finish(ax):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
        else:
            ax.text(0.5, 0.5, "no data in this run", transform=ax.transAxes, ha="center")

    for name, title, draw in _PANELS:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        draw(ax, series, t0)
        _mark_phases(ax, phases, label=True)
        ax.set_title(title)
        ax.set_xlabel("time [s]")
        finish(ax)
        fig.tight_layout()
        fig.savefig(plots_dir / name, dpi=100)
        plt.close(fig)
        written.append(plots_dir / name)
    fig, axes = plt.subplots(len(_PANELS), 1, figsize=(9, 10), sharex=True)
    for ax, (_, _title, draw) in zip(axes, _PANELS, strict=True):
        draw(ax, series, t0)
        _mark_phases(ax, phases, label=ax is axes[0])
        finish(ax)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(plots_dir / "overview.png", dpi=100)
    plt.close(fig)
    written.append(plots_dir / "overview.png")
    return written


# --- entry points --------------------------------------------------------------------------------
def summarize_bag(bag_path: str | Path, tolerance_m: float = DEFAULT_TOLERANCE_M) -> dict:
    """The summary of a recorded run (no ROS graph needed)."""
    summary = summarize(series_from_bag(bag_path), tolerance_m)
    summary["bag"] = str(bag_path)
    return summary


def write_series_report(
    series: RunSeries, out_dir: str | Path, tolerance_m: float = DEFAULT_TOLERANCE_M
) -> dict:
    """DIR/summary.json and DIR/plots/ from in-memory series; returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = summarize(series, tolerance_m)
    write_plots(series, out / "plots")
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def write_report(
    bag_path: str | Path,
    out_dir: str | Path,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    control_period_s: float | None = None,
) -> dict:
    """DIR/summary.json and DIR/plots/ of a bag; returns the summary."""
    series = series_from_bag(bag_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = summarize(series, tolerance_m, control_period_s)
    summary["bag"] = str(bag_path)
    write_plots(series, out / "plots")
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
