"""The result producers behind the figures of README.md and docs/ (see results_registry.py).

Each registers the commands that make its figures, how to summarise their outputs and how to
render the table. To add a figure: `register(Producer(...))` below (or in a module of your own,
imported at the end of this file), put the markers in the doc, run `regrasp results --only NAME`.
"""

from __future__ import annotations

import json
from pathlib import Path

from regrasp_bringup.results_registry import (
    MISMATCH,
    REAL,
    REAL_MISMATCH,
    SEED,
    SIM_N,
    Producer,
    compact_sweep,
    failures_text,
    pct,
    register,
    sweep_table,
)
from regrasp_common.sections.realism import SWITCHES

# What the real file's campaigns draw beyond the bar (REAL_MISMATCH, realism.tolerances).
TOLD = "+-33 % camera latency, +-2 % camera rate, the arm's and the jaws' tolerances"
PLOTS = ("plots/error_distribution.png", "plots/error_vs_start_goal.png")


def real_sweep(n: str, *rest: str, plant: str = "") -> tuple[str, ...]:
    """`regrasp sweep` of the real file's campaign (REAL, SEED, REAL_MISMATCH) with n draws."""
    where = ("--plant", plant) if plant else ()
    head = ("sweep", "--config", REAL, *where, "--n", n, "--seed", SEED)
    return (*head, "--mismatch", REAL_MISMATCH, *rest)


def _sweep_collect(out: Path) -> dict:
    return compact_sweep(json.loads((out / "summary.json").read_text()))


# ---- the 1-D plant, the hardware experiment as that hardware would behave -----------------------
# The issue's 1000 draws: about 15 min on two free cores (120 draws took 109 s).
MODEL_N = "1000"
register(
    Producer(
        name="model_real",
        description="1-D plant, config/manipulator_h_real.yaml with every imperfection on, "
        f"+-30 % mass, +-20 % mu and nu, {TOLD}, {MODEL_N} draws, every controller variant on the "
        "same draws",
        commands=(
            real_sweep(
                MODEL_N,
                "--workers",
                "2",
                "--quiet",
                "--out",
                "{out}",
            ),
        ),
        collect=_sweep_collect,
        table=sweep_table,
        plots=PLOTS,
    )
)

# ---- the online estimates judged on the plant's truth --------------------------------------------
# The regrasp controller alone on model_real's draws (same file, seed and mismatch): nu/m and mu/m
# against the bar each run drew, its friction profile included (runner.estimate_report).
ESTIMATES = (
    ("nu_m_first_slide", "nu/m after the first slide"),
    ("nu_m", "nu/m at the end"),
    ("mu_m", "mu/m at the end"),
)


# The jaws' torque constant (realism.tolerances) scales the force the estimate's commands do not
# see: the second campaign shows what it costs.
ESTIMATE_CAMPAIGNS = {
    "the file": (),
    "the same, the parts' tolerances off": ("--set", "realism.tolerances=false"),
}


def _estimate_collect(out: Path) -> dict:
    rows = {}
    for k, label in enumerate(ESTIMATE_CAMPAIGNS):
        c = json.loads((out / f"c{k}" / "summary.json").read_text())["controllers"]["regrasp"]
        rows[label] = {"n": c["n"], **{key: c[key] for key, _ in ESTIMATES}}
    return {"rows": rows}


def _estimate_table(s: dict) -> str:
    head = (
        "| campaign | estimate | runs that estimate | within 10 % of the truth (of those) | "
        "\\|relative error\\| p50 / p95 | the prior within 10 % (same runs) |\n"
        "|---|---|---|---|---|---|\n"
    )
    lines = []
    for campaign, row in s["rows"].items():
        for key, label in ESTIMATES:
            e = row[key]
            err = e["abs_rel_error"]
            spread = f"{pct(err['p50'])} / {pct(err['p95'])}" if err["p50"] is not None else "–"
            lines.append(
                f"| {campaign} | {label} | {e['runs_with_estimate']} of {row['n']} "
                f"({pct(e['estimated_of_all_runs'])}) | "
                f"**{pct(e['within_10pct_of_estimated'])}** | {spread} | "
                f"{pct(e['prior_within_10pct_of_estimated'])} |"
            )
    return head + "\n".join(lines)


ESTIMATE_BASE = real_sweep(
    MODEL_N,
    "--controllers",
    "regrasp",
    "--workers",
    "2",
    "--quiet",
    "--no-plots",
)
register(
    Producer(
        name="estimate",
        description="1-D plant, config/manipulator_h_real.yaml with every imperfection on, "
        f"+-30 % mass, +-20 % mu and nu, {TOLD}, {MODEL_N} draws (model_real's), the regrasp "
        "controller: its nu/m and mu/m estimates against the bar each run drew; then the same "
        "without the parts' tolerances",
        commands=tuple(
            (*ESTIMATE_BASE, *extra, "--out", f"{{out}}/c{k}")
            for k, extra in enumerate(ESTIMATE_CAMPAIGNS.values())
        ),
        collect=_estimate_collect,
        table=_estimate_table,
    )
)

# ---- the same, one imperfection at a time --------------------------------------------------------
ONE_AT_A_TIME_N = "100"  # per row: 6 rows, about 10 min on two free cores
# One part at a time (each group of switches alone); a row per switch is `SWITCHES` instead of
# these groups, at 16 sweeps instead of 6.
GROUPS: dict[str, tuple[str, ...]] = {
    "none": (),
    "arm": ("arm", "tolerances"),
    "camera": tuple(s for s in SWITCHES if s.startswith("camera_")) + ("tracker_time",),
    "jaws": tuple(s for s in SWITCHES if s.startswith("jaw_")) + ("tolerances",),
    "bar": tuple(s for s in SWITCHES if s.startswith("bar_")),
    "all": SWITCHES,
}
LABELS = tuple(GROUPS)


def _only(label: str) -> tuple[str, ...]:
    """--set arguments that leave exactly this group of imperfections on."""
    on = GROUPS[label]
    out: list[str] = []
    for s in SWITCHES:
        out += ["--set", f"realism.{s}={'true' if s in on else 'false'}"]
    return tuple(out)


def _one_collect(out: Path, n: str = ONE_AT_A_TIME_N) -> dict:
    rows = {}
    for label in LABELS:
        cs = _sweep_collect(out / label)["controllers"]
        rows[label] = {
            name: {k: c[k] for k in ("within_1mm", "within_2mm", "dropped", "n", "error_m")}
            for name, c in cs.items()
        }
    return {"n": int(n), "rows": rows}


BUDGET_CONTROLLER = "regrasp"


def _budget_table(s: dict, where: str = "the same runs") -> str:
    """The final position's error budget of BUDGET_CONTROLLER: each part's |error| percentiles
    and how far its p95 lies above the ideal parts' (the 'none' row)."""
    if BUDGET_CONTROLLER not in s["rows"]["none"]:
        return ""
    base = s["rows"]["none"][BUDGET_CONTROLLER]["error_m"]["p95"]
    lines = [
        f"Error budget of `{BUDGET_CONTROLLER}` ({where}):\n",
        "| imperfections on | within 1 mm | \\|error\\| p50 / p95 (mm) | p95 above the ideal "
        "parts' (mm) |\n|---|---|---|---|",
    ]
    for label, cs in s["rows"].items():
        c = cs[BUDGET_CONTROLLER]
        e = c["error_m"]
        extra = "–" if label == "none" else f"{1e3 * (e['p95'] - base):+.2f}"
        lines.append(
            f"| {label} | {pct(c['within_1mm'])} | {1e3 * e['p50']:.2f} / {1e3 * e['p95']:.2f} "
            f"| {extra} |"
        )
    return "\n".join(lines)


def _one_table(s: dict) -> str:
    names = list(next(iter(s["rows"].values())))
    head = (
        "| imperfections on (with the mismatch) | "
        + " | ".join(f"`{n}` 2 mm / 1 mm" for n in names)
        + " |\n|---|"
        + "---|" * len(names)
        + "\n"
    )
    lines = []
    for label, cs in s["rows"].items():
        cells = []
        for n in names:
            c = cs[n]
            drop = f", {c['dropped']} dropped" if c["dropped"] else ""
            cells.append(f"{pct(c['within_2mm'])} / {pct(c['within_1mm'])}{drop}")
        name = {"none": "none (ideal parts)", "all": "all (the file)"}.get(
            label, f"{label} (" + ", ".join(f"`{x}`" for x in GROUPS[label]) + ")"
        )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    budget = _budget_table(s)
    return head + "\n".join(lines) + (f"\n\n{budget}" if budget else "")


register(
    Producer(
        name="model_one_at_a_time",
        description="1-D plant, config/manipulator_h_real.yaml, +-30 % mass, +-20 % mu and nu, "
        f"{TOLD}, "
        f"{ONE_AT_A_TIME_N} draws per row: no imperfection, each part's alone, all",
        commands=tuple(
            real_sweep(
                ONE_AT_A_TIME_N,
                "--workers",
                "2",
                "--quiet",
                "--no-plots",
                *_only(label),
                "--out",
                f"{{out}}/{label}",
            )
            for label in LABELS
        ),
        collect=_one_collect,
        table=_one_table,
    )
)

# ---- the simulator with the tracker in the loop --------------------------------------------------
# The error budget on the simulator, where the tracker's own errors add to the parts': 6 rows of
# SIM_BUDGET_N draws, about 8 min on two free cores.
SIM_BUDGET_N = "30"
register(
    Producer(
        name="sim_one_at_a_time",
        description="simulator with the tracker in the loop, config/manipulator_h_real.yaml, "
        f"+-30 % mass, +-20 % mu and nu, {TOLD}, {SIM_BUDGET_N} draws per row: no imperfection, "
        "each part's alone, all; regrasp",
        commands=tuple(
            real_sweep(
                SIM_BUDGET_N,
                "--workers",
                "2",
                "--quiet",
                "--no-plots",
                "--controllers",
                BUDGET_CONTROLLER,
                *_only(label),
                "--out",
                f"{{out}}/{label}",
                plant="sim",
            )
            for label in LABELS
        ),
        collect=lambda out: _one_collect(out, SIM_BUDGET_N),
        table=lambda s: _budget_table(s, f"the simulator, {SIM_BUDGET_N} draws a row"),
        heavy=True,
    )
)

register(
    Producer(
        name="sim_real",
        description="simulator with all nodes and the tracker in the loop, "
        f"config/manipulator_h_real.yaml, +-30 % mass, +-20 % mu and nu, {TOLD}, {SIM_N} draws, "
        "regrasp",
        commands=(
            real_sweep(
                SIM_N,
                "--workers",
                "2",
                "--quiet",
                "--out",
                "{out}",
                plant="sim",
            ),
        ),
        collect=_sweep_collect,
        table=sweep_table,
        heavy=True,
        plots=PLOTS,
    )
)

# ---- the paper's simulation case: model error and camera noise on ideal parts --------------------
register(
    Producer(
        name="model_floor",
        description="1-D plant, config/sim_paper.yaml (ideal parts), +-30 % mass, +-20 % mu "
        "and nu, 200 Hz camera with 0.5 mm noise, 1000 draws",
        commands=(
            (
                "sweep",
                "--config",
                "config/sim_paper.yaml",
                "--n",
                "1000",
                "--seed",
                "1",
                "--mismatch",
                MISMATCH,
                "--noise-y",
                "0.0005",
                "--camera-rate",
                "200",
                "--workers",
                "2",
                "--quiet",
                "--no-plots",
                "--out",
                "{out}",
            ),
        ),
        collect=_sweep_collect,
        table=sweep_table,
    )
)

# ---- the fast mode (issue: fast regrasp) on the 1-D plant ---------------------------------------
# The same draws for `regrasp` and `open_loop` in fast mode (the same toss laws on the nominal
# model's prediction instead of the measured state, with the same catch and slide): the model
# error and the camera, then the same with the arm's acceleration gain off by up to +-10 % and a
# 5 ms tracking lag (arm profile fast_lab; the controller is told the nominal lag).
FAST_N = "1000"
FAST_BASE = (
    "sweep",
    "--config",
    "config/sim_paper.yaml",
    "--n",
    FAST_N,
    "--seed",
    "1",
    "--mismatch",
    MISMATCH,
    "--noise-y",
    "0.0005",
    "--camera-rate",
    "200",
    "--latency",
    "0.01",
    "--velocity-window",
    "3",
    "--controllers",
    "regrasp,open_loop",
    "--set",
    "controller.mode=fast",
    "--workers",
    "2",
    "--quiet",
    "--no-plots",
)
FAST_ARM = (
    "--set",
    "realism.arm=true",
    "--set",
    "realism.arm_profile=fast_lab",
    "--set",
    "gripper.max_accel=100",
    "--set",
    "fast.arm_lag=0.005",
)
FAST_CAMPAIGNS = {
    "model error and camera": (),
    "the same, arm gain +-10 % and 5 ms lag": FAST_ARM,
}


def _fast_collect(out: Path) -> dict:
    rows = {}
    for k, label in enumerate(FAST_CAMPAIGNS):
        s = json.loads((out / f"c{k}" / "summary.json").read_text())
        cs = compact_sweep(s)["controllers"]
        rows[label] = {
            name: {
                **{f: c[f] for f in ("n", "within_1mm", "within_2mm", "dropped")},
                "time_ratio": s["controllers"][name]["time_ratio"],
                "failures": c["failures"],
            }
            for name, c in cs.items()
        }
    return {"n": int(FAST_N), "rows": rows}


def _fast_table(s: dict) -> str:
    head = (
        "| campaign | controller | within 2 mm | within 1 mm | dropped | time ratio p50 / p95 | "
        "failures |\n|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for label, cs in s["rows"].items():
        for name, c in cs.items():
            t = c["time_ratio"]
            lines.append(
                f"| {label} | `{name}` | **{pct(c['within_2mm'])}** | {pct(c['within_1mm'])} | "
                f"{c['dropped']} | {t['p50']:.2f} / {t['p95']:.2f} | "
                f"{failures_text(c['failures'])} |"
            )
        if {"regrasp", "open_loop"} <= set(cs):
            gain = 100.0 * (cs["regrasp"]["within_2mm"] - cs["open_loop"]["within_2mm"])
            lines.append(f"| {label} | feedback's worth | {gain:+.1f} points | | | | |")
    return head + "\n".join(lines)


register(
    Producer(
        name="model_fast",
        description="1-D plant, config/sim_paper.yaml in fast mode, +-30 % mass, +-20 % mu and "
        f"nu, 200 Hz camera with 0.5 mm noise and 10 ms latency, {FAST_N} draws: regrasp and "
        "open_loop on the same draws, without and with the arm's gain error and lag",
        commands=tuple(
            (*FAST_BASE, *extra, "--out", f"{{out}}/c{k}")
            for k, extra in enumerate(FAST_CAMPAIGNS.values())
        ),
        collect=_fast_collect,
        table=_fast_table,
    )
)

# ---- the fast mode in the simulator with the tracker in the loop (issue: fast regrasp) ----------
# The paper's case, its downward case and the experiment's, on both arms: one `regrasp demo --fast`
# each (lockstep, no bag).
FAST_DEMOS = {
    "paper": ("--config", "config/sim_paper.yaml"),
    "downward": ("--config", "config/sim_paper.yaml", "--y0", "0.3", "--yd", "0.12"),
    "manipulator_h": ("--config", "config/manipulator_h.yaml"),
}
FAST_ARMS = ("planar3", "iiwa")


def _fast_demo_collect(out: Path) -> dict:
    rows = {}
    for case in FAST_DEMOS:
        for arm in FAST_ARMS:
            d = json.loads((out / f"{case}_{arm}" / "summary.json").read_text())
            rows[f"{case} / {arm}"] = {
                k: d.get(k)
                for k in (
                    "success",
                    "y0",
                    "y_goal",
                    "error_m",
                    "dropped",
                    "regrasp_time_s",
                    "time_limit_s",
                    "time_ratio",
                    "final_phase",
                )
            }
    return {"rows": rows}


def _fast_demo_table(s: dict) -> str:
    head = (
        "| case / arm | y_o → y_d | result | error | dropped | regrasp time | time limit | "
        "time ratio |\n|---|---|---|---|---|---|---|---|\n"
    )

    def num(x, fmt):
        return format(x, fmt) if isinstance(x, (int, float)) else "n/a"

    lines = []
    for label, r in s["rows"].items():
        err = r["error_m"]
        lines.append(
            f"| {label} | {num(r['y0'], '.3f')} → {num(r['y_goal'], '.3f')} m | "
            f"{'**done**' if r['success'] else 'failed'} | "
            f"{num(err * 1e3 if isinstance(err, (int, float)) else None, '+.2f')} mm | "
            f"{'yes' if r['dropped'] else 'no'} | {num(r['regrasp_time_s'], '.3f')} s | "
            f"{num(r['time_limit_s'], '.4f')} s | **{num(r['time_ratio'], '.2f')}** |"
        )
    return head + "\n".join(lines)


register(
    Producer(
        name="sim_fast",
        description="simulator with all nodes and the tracker in the loop, `regrasp demo --fast`: "
        "the paper's case, its downward case and config/manipulator_h.yaml, on planar3 and iiwa",
        commands=tuple(
            ("demo", "--fast", *args, "--arm", arm, "--no-record", "--out", f"{{out}}/{case}_{arm}")
            for case, args in FAST_DEMOS.items()
            for arm in FAST_ARMS
        ),
        collect=_fast_demo_collect,
        table=_fast_demo_table,
        heavy=True,
    )
)


# ---- the demo's bag: its size on disk, compressed by default ------------------------------------
def mcap_sizes(bag_dir: Path) -> dict:
    """The size of a bag's MCAP file and of its chunks as written and uncompressed (the chunk
    index holds both), so the same bag without compression is `file - compressed + uncompressed`
    bytes: only the chunks' payload differs (and 4 bytes of each chunk's compression name)."""
    from mcap.reader import make_reader

    (mcap_file,) = sorted(Path(bag_dir).glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        summary = make_reader(f).get_summary()
    chunks = summary.chunk_indexes if summary is not None else []
    stored = sum(c.compressed_size for c in chunks)
    raw = sum(c.uncompressed_size for c in chunks)
    size = mcap_file.stat().st_size
    return {
        "file_bytes": size,
        "chunks": len(chunks),
        "compression": sorted({c.compression or "none" for c in chunks}),
        "chunk_bytes_stored": stored,
        "chunk_bytes_uncompressed": raw,
        "uncompressed_file_bytes": size - stored + raw,
        "messages": summary.statistics.message_count if summary and summary.statistics else 0,
    }


def _bag_collect(out: Path) -> dict:
    from regrasp_bringup.bags import open_bag

    d = json.loads((out / "demo" / "summary.json").read_text())
    with open_bag(out / "demo" / "bag") as b:
        duration = b.duration_s
        images = b.topics["/camera/image_raw"].count if "/camera/image_raw" in b.topics else 0
    return {
        "success": d.get("success"),
        "bag_duration_s": duration,
        "images": images,
        **mcap_sizes(out / "demo" / "bag"),
    }


def _bag_table(s: dict) -> str:
    mb = 1e6
    ratio = s["uncompressed_file_bytes"] / s["file_bytes"]
    return (
        "| bag | chunks | messages (images) | sim time | size on disk | uncompressed | ratio |\n"
        "|---|---|---|---|---|---|---|\n"
        f"| `regrasp demo`'s `bag/` ({', '.join(s['compression'])}) | {s['chunks']} | "
        f"{s['messages']} ({s['images']}) | {s['bag_duration_s']:.2f} s | "
        f"**{s['file_bytes'] / mb:.1f} MB** | {s['uncompressed_file_bytes'] / mb:.1f} MB | "
        f"**{ratio:.1f}×** |"
    )


register(
    Producer(
        name="demo_bag",
        description="the bag of `regrasp demo` (the paper's case, every topic, the recorder's "
        "defaults): its MCAP file's size, and the same chunks uncompressed from the chunk index",
        commands=(("demo", "--out", "{out}/demo"),),
        collect=_bag_collect,
        table=_bag_table,
        heavy=True,
    )
)

__all__ = ["REAL", "LABELS"]

# The producers of real time (docs/real_time.md and docs/evaluation.md's rate table).
from regrasp_bringup import result_producers_real_time  # noqa: E402, F401
