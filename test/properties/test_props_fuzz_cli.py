"""Issue #28's fuzz suite: hostile input through the `regrasp` command itself, as a user gives it.

Whatever the config file's bytes, the command's arguments or the damage in a bag, a command ends
with exit 0 or 1 (it ran), or exit 2 with one line on stderr (at most cli.MAX_MESSAGE_CHARS) and no
traceback; and a user's file beside or inside --out is never changed. Bounded: derandomized
(regrasp_testing.properties.PROPS), a few dozen examples each, under a minute in all.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from regrasp_testing.properties import CONFIG, PROPS

from regrasp_bringup.cli import MAX_MESSAGE_CHARS, main

FUZZ = settings(
    PROPS,
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
PAPER = Path(CONFIG).read_text()


def _judge(capfd, code, user_files: dict[Path, bytes]):
    cap = capfd.readouterr()
    err = cap.err
    assert code in (0, 1, 2), (code, err[-2000:])
    assert "Traceback" not in err, err[-3000:]
    if code == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        # argparse's own refusals print the usage line first; ours are one line
        msg = [ln for ln in lines if not ln.startswith("usage:") and not ln.startswith("  ")]
        assert len(msg) >= 1 and len(msg[-1]) <= MAX_MESSAGE_CHARS, err[:3000]
    for p, content in user_files.items():
        assert p.read_bytes() == content, f"{p} changed"


def _sentinel(root: Path) -> dict[Path, bytes]:
    mine = root / "mine"
    mine.mkdir(exist_ok=True)
    files = {mine / "summary.json": b'{"mine": 1}', root / "notes.txt": b"my notes"}
    for p, c in files.items():
        p.write_bytes(c)
    return files


# --- the config file's bytes --------------------------------------------------------------------
def _mutate_text(draw) -> bytes:
    kind = draw(st.sampled_from(["bytes", "splice", "value", "anchor"]))
    if kind == "bytes":
        return draw(st.binary(max_size=4096))
    if kind == "splice":  # a run of random bytes into the real file
        data = PAPER.encode()
        at = draw(st.integers(0, len(data)))
        return data[:at] + draw(st.binary(min_size=1, max_size=64)) + data[at:]
    if kind == "value":  # one value of bar: replaced by any text YAML may read
        v = draw(
            st.one_of(
                st.text(max_size=40),
                st.integers().map(str),
                st.sampled_from(
                    [
                        "1" + "0" * 400,
                        "1" + "0" * 5000,
                        "-1e400",
                        ".nan",
                        "[",
                        "{a: *b}",
                        "!!binary x",
                    ]
                ),
            )
        )
        return PAPER.replace("length: 0.4", "length: " + v.replace("\n", " "), 1).encode()
    n = draw(st.integers(1, 12))  # a small alias bomb of n levels in bar.mass
    lines = ["      _a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    for i in range(1, n):
        lines.append(f"      _a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    text = PAPER.replace("    bar:\n", "    zz:\n" + "\n".join(lines) + "\n    bar:\n", 1)
    return text.replace("      mass: 0.156", f"      mass: *a{n - 1}", 1).encode()


@FUZZ
@given(data=st.data(), command=st.sampled_from(["model", "sweep", "bringup"]))
def test_any_config_bytes(tmp_path_factory, capfd, data, command):
    root = tmp_path_factory.mktemp("cfg")
    files = _sentinel(root)
    cfg = root / "c.yaml"
    cfg.write_bytes(data.draw(st.composite(lambda d: _mutate_text(d))()))
    argv = [command, "--config", str(cfg)]
    if command == "bringup":
        if cfg.read_bytes() == PAPER.encode():
            return
        argv += ["--duration", "0.01", "--nodes", "robot_state"]
    else:
        argv += ["--out", str(root / "out")] + (
            ["--n", "1", "--no-plots", "--quiet"] if command == "sweep" else ["--no-plots"]
        )
    try:
        code = main(argv)
    except SystemExit as e:  # argparse
        code = e.code
    _judge(capfd, code, files)
    shutil.rmtree(root, ignore_errors=True)


# --- the arguments ------------------------------------------------------------------------------
ARG_VALUES = st.one_of(
    st.text(max_size=30).filter(lambda s: "\0" not in s),
    st.integers(min_value=-(10**40), max_value=10**40).map(str),
    st.sampled_from(["nan", "inf", "-inf", "1e400", "-0", "", " ", "/", "..", "~", "--out"]),
)
OPTIONS = {
    "model": ["--y0", "--yd", "--seed", "--controller", "--set", "--out"],
    "sweep": ["--n", "--seed", "--workers", "--latency", "--camera-rate", "--tolerance",
              "--mismatch", "--toss-error", "--velocity-window", "--set", "--inject", "--out"],
    "report": ["--tolerance", "--out"],
    "bag-info": ["--out"],
}  # fmt: skip


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    from regrasp_testing.bags_synthetic import write_run_bag

    p = tmp_path_factory.mktemp("fuzz_bag") / "bag"
    write_run_bag(p)
    return p


@FUZZ
@given(
    command=st.sampled_from(sorted(OPTIONS)),
    edits=st.lists(st.tuples(st.integers(0, 20), ARG_VALUES), min_size=1, max_size=3),
    out_kind=st.sampled_from(["new", "user_dir", "file", "root", "symlink", "user_file_path"]),
)
def test_any_arguments(tmp_path_factory, capfd, small_bag, command, edits, out_kind):
    root = tmp_path_factory.mktemp("args")
    files = _sentinel(root)
    out = {
        "new": root / "out",
        "user_dir": root / "mine",
        "file": root / "notes.txt",
        "root": Path("/"),
        "symlink": root / "link",
        "user_file_path": root / "mine" / "summary.json",
    }[out_kind]
    if out_kind == "symlink":
        (root / "link").symlink_to(root / "mine")
    if command == "model":
        argv = ["model", "--config", CONFIG, "--no-plots"]
    elif command == "sweep":
        argv = ["sweep", "--config", CONFIG, "--n", "1", "--controllers", "regrasp", "--quiet",
                "--no-plots"]  # fmt: skip
    elif command == "report":
        argv = ["report", str(small_bag)]
    else:
        argv = ["bag-info", str(small_bag), "--recover"]
    opts = OPTIONS[command]
    given_out = False
    for i, v in edits:
        opt = opts[i % len(opts)]
        if opt == "--out":
            given_out = True
            v = str(out)
        argv += [opt, v]
    if not given_out:
        argv += ["--out", str(out)]
    had_root_summary = os.path.lexists("/summary.json")
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code
    _judge(capfd, code, files)
    assert os.path.lexists("/summary.json") == had_root_summary
    if out_kind in ("user_dir", "symlink"):
        assert sorted(p.name for p in (root / "mine").iterdir()) == ["summary.json"]
    shutil.rmtree(root, ignore_errors=True)


# --- damaged bags through the commands ----------------------------------------------------------
@FUZZ
@given(
    where=st.floats(min_value=0.0, max_value=1.0),
    size=st.integers(min_value=1, max_value=1 << 16),
    insert=st.booleans(),
    seed=st.integers(0, 2**16),
    command=st.sampled_from(["report", "recover", "info"]),
)
def test_any_damage_in_a_bag(
    tmp_path_factory, capfd, small_bag, where, size, insert, seed, command
):
    root = tmp_path_factory.mktemp("dmg")
    files = _sentinel(root)
    bag = root / "bag"
    shutil.copytree(small_bag, bag)
    f = next(bag.glob("*.mcap"))
    data = f.read_bytes()
    at = int(where * len(data))
    junk = np.random.default_rng(seed).bytes(size)
    f.write_bytes(data[:at] + junk + data[at + (0 if insert else size) :])
    argv = {
        "report": ["report", str(bag), "--out", str(root / "out")],
        "recover": ["bag-info", str(bag), "--recover", "--out", str(root / "rec")],
        "info": ["bag-info", str(bag)],
    }[command]
    code = main(argv)
    _judge(capfd, code, files)
    if command == "recover" and code == 0:  # what recovery wrote is a whole bag that reads
        from regrasp_bringup.bags import open_bag

        with open_bag(root / "rec") as b:
            for m in b.messages():
                b.deserialize(m)
    shutil.rmtree(root, ignore_errors=True)
