"""Numbers come from commands: the registry of result producers behind every figure in README.md
and docs/, and the tables between markers that are written from their files.

A producer has a name, the command lines that make its figures (`regrasp ...`, run in order into a
scratch directory), a `collect` that turns their outputs into one small JSON summary
(`results/<name>.json`, committed, with the commands in it), and a `table` that renders that
summary as a markdown table. Each table stands in the docs between

    <!-- results:<name> -->
    ...generated, do not edit...
    <!-- /results:<name> -->

`regrasp results` (`make results`) reruns the producers and rewrites the tables; `regrasp results
--tables` only rewrites the tables from results/; `regrasp results --check` exits 1 when a table
in the docs differs from its results/ file (the test suite does the same), and names every result
whose sources changed since it ran (each results/<name>.json records them: results_code);
`--check --strict` exits 1 on such a stale result too. Add a producer with
`register(Producer(...))` in regrasp_bringup/result_producers.py (or in a module of your own
listed in PRODUCER_MODULES there).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from regrasp_bringup.results_code import RESULTS_DIR, code_record

# Files whose tables are generated (relative to the repository root).
DOC_FILES = ("README.md", "docs/evaluation.md", "docs/bags.md", "docs/real_time.md")
MARK_BEGIN = "<!-- results:{name} -->"

# What the campaigns share (result_producers*.py): the hardware experiment's file, its seed, the
# bar's mismatch, and for the real file the camera's latency and rate around what the controller
# is told (docs/hardware_models.md, "What the controller is told"); the arm's and the jaws'
# tolerances are the file's own (realism.tolerances).
REAL = "config/manipulator_h_real.yaml"
SEED = "12"
MISMATCH = "mass=0.3,mu=0.2,nu=0.2"
REAL_MISMATCH = MISMATCH + ",latency=0.33,camera_rate=0.02"
# The simulator campaigns' draws (issue #30's 100): a simulated draw of that file takes 5-30 s of
# wall time here (graph start, re-tosses), one worker per core.
SIM_N = "100"
MARK_END = "<!-- /results:{name} -->"


@dataclass(frozen=True)
class Producer:
    name: str
    description: str
    # regrasp command lines (argv after `regrasp`); "{out}" is replaced by a scratch directory
    commands: tuple[tuple[str, ...], ...]
    collect: Callable[[Path], dict]  # scratch directory -> summary (JSON-able)
    table: Callable[[dict], str]  # summary -> markdown table
    heavy: bool = False  # the simulator: skipped by `regrasp results --light`
    plots: tuple[str, ...] = ()  # files under the scratch directory copied to results/<name>/
    tags: tuple[str, ...] = field(default_factory=tuple)


REGISTRY: dict[str, Producer] = {}


def register(p: Producer) -> Producer:
    if p.name in REGISTRY:
        raise ValueError(f"result producer {p.name!r} registered twice")
    if not re.fullmatch(r"[a-z0-9_]+", p.name):
        raise ValueError(f"result producer name {p.name!r}: use a-z, 0-9 and _")
    REGISTRY[p.name] = p
    return p


# ---- rendering helpers ---------------------------------------------------------------------------
def pct(x) -> str:
    return "–" if x is None else f"{100.0 * x:.1f} %"


def mm(x) -> str:
    return "–" if x is None else f"{1e3 * x:.2f}"


def secs(x) -> str:
    return "–" if x is None else f"{x:.2f}"


def failures_text(f: dict, top: int = 3) -> str:
    if not f:
        return "–"
    items = sorted(f.items(), key=lambda kv: (-kv[1], kv[0]))
    text = ", ".join(f"{k} {v}" for k, v in items[:top])
    rest = sum(v for _, v in items[top:])
    return text + (f", {rest} more" if rest else "")


def compact_sweep(summary: dict) -> dict:
    """What a table needs of a sweep's summary.json."""
    out = {
        k: summary.get(k)
        for k in (
            "config",
            "plant",
            "n",
            "seed",
            "mismatch",
            "camera_rate_hz",
            "latency_s",
            "noise_y_m",
            "overrides",
            "workers",
            "wall_time_s",
        )
    }
    out["controllers"] = {}
    for name, c in summary["controllers"].items():
        out["controllers"][name] = {
            "n": c["n"],
            "within_1mm": c.get("within_1mm_rate"),
            "within_2mm": c["success_rate"],
            "error_m": c["error_m"],
            "regrasp_time_s": c["regrasp_time_s"],
            "dropped": c["dropped"],
            "failures": c["failures"],
        }
    return out


def sweep_table(s: dict) -> str:
    head = (
        "| controller | within 1 mm | within 2 mm | \\|error\\| p50 / p95 / max (mm) | "
        "regrasp time p50 / p95 (s) | dropped | failures |\n|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for name, c in s["controllers"].items():
        e, t = c["error_m"], c["regrasp_time_s"]
        rows.append(
            f"| `{name}` | {pct(c['within_1mm'])} | **{pct(c['within_2mm'])}** "
            f"({round(c['within_2mm'] * c['n'])}/{c['n']}) | {mm(e['p50'])} / {mm(e['p95'])} / "
            f"{mm(e['max'])} | {secs(t['p50'])} / {secs(t['p95'])} | {c['dropped']} | "
            f"{failures_text(c['failures'])} |"
        )
    return head + "\n".join(rows)


def _load_summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


# ---- running -------------------------------------------------------------------------------------
def repo_root() -> Path:
    here = Path.cwd()
    for d in (here, *here.parents):
        if (d / "README.md").is_file() and (d / "config").is_dir() and (d / "src").is_dir():
            return d
    raise FileNotFoundError("run `regrasp results` inside the repository (README.md, config/)")


def run_producer(p: Producer, root: Path, log=sys.stderr) -> dict:
    """Run a producer's commands into a scratch directory; write results/<name>.json (+ plots)."""
    code = code_record(p, root)  # the sources as they run (results_code)
    scratch = Path(tempfile.mkdtemp(prefix=f"regrasp-results-{p.name}-"))
    t0 = time.monotonic()
    try:
        for argv in p.commands:
            argv = [a.replace("{out}", str(scratch)) for a in argv]
            log.write(f"regrasp results: {p.name}: regrasp {' '.join(argv)}\n")
            log.flush()
            r = subprocess.run(
                [sys.executable, "-m", "regrasp_bringup.cli", *argv], cwd=root, check=False
            )
            if r.returncode not in (0, 1):  # 1: ran, below --min-success: still a figure
                raise RuntimeError(f"{p.name}: `regrasp {' '.join(argv)}` exited {r.returncode}")
        summary = p.collect(scratch)
        summary = {
            "producer": p.name,
            "description": p.description,
            "commands": [
                "regrasp " + " ".join(a.replace("{out}", "OUT") for a in argv)
                for argv in p.commands
            ],
            "wall_time_s": round(time.monotonic() - t0, 1),
            **summary,
            "code": code,
        }
        dst = root / RESULTS_DIR
        dst.mkdir(exist_ok=True)
        (dst / f"{p.name}.json").write_text(json.dumps(_round(summary), indent=1) + "\n")
        if p.plots:
            pd = dst / p.name
            pd.mkdir(exist_ok=True)
            for rel in p.plots:
                src = scratch / rel
                if src.is_file():
                    shutil.copy2(src, pd / Path(rel).name)
        return summary
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _round(x):
    if isinstance(x, float):
        return float(f"{x:.6g}")
    if isinstance(x, dict):
        return {k: _round(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_round(v) for v in x]
    return x


def load_result(root: Path, name: str) -> dict:
    path = root / RESULTS_DIR / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `regrasp results --only {name}`")
    return json.loads(path.read_text())


def rendered(root: Path, name: str) -> str:
    """The table of a producer as it stands in the docs: its markdown and the command line."""
    s = load_result(root, name)
    cmds = "; ".join(f"`{c}`" for c in s["commands"][:2])
    if len(s["commands"]) > 2:
        cmds += f" and {len(s['commands']) - 2} more like them (listed in the file)"
    return (
        f"{REGISTRY[name].table(s)}\n\n"
        f"*Generated by `regrasp results --only {name}` from `results/{name}.json` "
        f"({cmds}; {s['wall_time_s']:.0f} s on the machine that ran it).*"
    )


_BLOCK = re.compile(r"<!-- results:([a-z0-9_]+) -->\n(.*?)<!-- /results:\1 -->", re.S)


def doc_blocks(text: str) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in _BLOCK.finditer(text)]


def rewrite_tables(root: Path, missing: list[str] | None = None) -> list[str]:
    """Write every marked table from its results/ file; returns the files changed. A table whose
    results/ file does not exist yet is left as it is and named in `missing` ('file: name')."""
    changed = []
    for rel in DOC_FILES:
        path = root / rel
        text = path.read_text()

        def sub(m, rel=rel):
            name = m.group(1)
            if name not in REGISTRY:
                raise KeyError(f"{rel}: table marker for unknown result producer {name!r}")
            if not (root / RESULTS_DIR / f"{name}.json").is_file():
                if missing is not None:
                    missing.append(f"{rel}: {name}")
                return m.group(0)
            return (
                MARK_BEGIN.format(name=name)
                + "\n"
                + rendered(root, name)
                + "\n"
                + MARK_END.format(name=name)
            )

        new = _BLOCK.sub(sub, text)
        if new != text:
            path.write_text(new)
            changed.append(rel)
    return changed


def stale_tables(root: Path) -> list[str]:
    """'file: name' for every marked table that differs from what its results/ file gives."""
    bad = []
    for rel in DOC_FILES:
        for name, body in doc_blocks((root / rel).read_text()):
            if name not in REGISTRY:
                bad.append(f"{rel}: {name} (no such producer)")
                continue
            try:
                want = rendered(root, name) + "\n"
            except FileNotFoundError:
                bad.append(f"{rel}: {name} (results/{name}.json is missing)")
                continue
            if body != want:
                bad.append(f"{rel}: {name}")
    return bad


__all__ = [
    "Producer",
    "REGISTRY",
    "register",
    "run_producer",
    "rewrite_tables",
    "stale_tables",
    "rendered",
    "load_result",
    "doc_blocks",
    "compact_sweep",
    "sweep_table",
    "repo_root",
]
