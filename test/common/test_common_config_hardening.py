"""Issue #28: the config loader and the commands' bounds refuse hostile input with exit 2 and one
short line naming the key (or the file), no traceback, and nothing written.

Rows: an integer 10**400 (file and --set), 4 KiB of random bytes as --config, a YAML anchor bomb as
bar.mass, a misspelled key in a multi-process bringup, `sweep --n 10**30`, bounds of --workers and
of the durations.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from regrasp_bringup.cli import MAX_MESSAGE_CHARS, main
from regrasp_common.config import (
    MAX_ALIASES,
    MAX_EXPANDED_NODES,
    ConfigError,
    load_config,
    parse_override,
    read_yaml_mapping,
)
from regrasp_common.spec import SHOW_CHARS, show

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "config" / "sim_paper.yaml"


def _variant(tmp_path, old, new, name="c.yaml"):
    text = PAPER.read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


def _bomb(levels=9, width=9) -> str:
    lines = ["      _a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels):
        refs = ", ".join([f"*a{i - 1}"] * width)
        lines.append(f"      _a{i}: &a{i} [{refs}]")
    return "\n".join(lines)


def _bomb_config(tmp_path):
    # the anchors in a section the loader reads first; bar.mass is the expanded alias
    text = PAPER.read_text()
    assert "      mass: 0.156" in text and "    bar:\n" in text
    text = text.replace("    bar:\n", "    aaa_bomb:\n" + _bomb() + "\n    bar:\n", 1)
    text = text.replace("      mass: 0.156", "      mass: *a8", 1)
    p = tmp_path / "bomb.yaml"
    p.write_text(text)
    return p


def _one_line_exit_2(capsys, argv, *named, tmp_path=None):
    t0 = time.monotonic()
    code = main(argv)
    cap = capsys.readouterr()
    err = cap.err
    assert code == 2, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and len(lines[0]) <= MAX_MESSAGE_CHARS, err[:2000]
    for n in named:
        assert n in lines[0], lines[0]
    assert time.monotonic() - t0 < 30.0
    if tmp_path is not None:
        assert not (tmp_path / "out").exists()
    return lines[0]


# --- huge integers ---
def test_an_integer_of_401_digits_names_the_key(tmp_path):
    p = _variant(tmp_path, "length: 0.4", "length: 1" + "0" * 400)
    with pytest.raises(ConfigError, match=r"bar\.length .*401 digits") as e:
        load_config(p)
    assert len(str(e.value)) < 200


@pytest.mark.parametrize("command", ["model", "sweep", "demo"])
def test_an_integer_of_401_digits_any_command(tmp_path, capsys, command):
    p = _variant(tmp_path, "length: 0.4", "length: 1" + "0" * 400)
    argv = [command, "--config", str(p), "--out", str(tmp_path / "out")]
    if command == "sweep":
        argv += ["--n", "2"]
    _one_line_exit_2(capsys, argv, "bar.length", tmp_path=tmp_path)


@pytest.mark.parametrize("command", ["model", "sweep"])
def test_an_integer_of_401_digits_by_set(tmp_path, capsys, command):
    argv = [command, "--config", str(PAPER), "--set", "bar.length=1" + "0" * 400]
    argv += ["--out", str(tmp_path / "out")] + (["--n", "2"] if command == "sweep" else [])
    _one_line_exit_2(capsys, argv, "bar.length", tmp_path=tmp_path)


def test_an_integer_past_pythons_digit_limit_is_named(tmp_path):
    p = _variant(tmp_path, "length: 0.4", "length: 1" + "0" * 5000)
    with pytest.raises(ConfigError, match="cannot be read"):
        read_yaml_mapping(p)


def test_an_int_key_out_of_int64(tmp_path):
    with pytest.raises(ConfigError, match=r"sim\.seed .*2\*\*63"):
        from regrasp_common.config import with_overrides

        with_overrides(load_config(PAPER, sections=("sim",)), {"sim.seed": 2**70})


# --- binary files ---
@pytest.mark.parametrize("command", ["model", "sweep", "demo", "bringup"])
def test_random_bytes_as_the_config(tmp_path, capsys, command):
    p = tmp_path / "random.yaml"
    p.write_bytes(b"\xff" + os.urandom(4095))  # 0xff never starts UTF-8
    argv = [command, "--config", str(p)]
    if command == "bringup":
        argv += ["--duration", "0.1"]
    else:
        argv += ["--out", str(tmp_path / "out")] + (["--n", "2"] if command == "sweep" else [])
    _one_line_exit_2(capsys, argv, "UTF-8", str(p), tmp_path=tmp_path)


def test_a_nul_byte_and_a_huge_file(tmp_path):
    p = tmp_path / "nul.yaml"
    p.write_text("bar:\n  length: 0.4\0\n")
    with pytest.raises(ConfigError, match="NUL"):
        read_yaml_mapping(p)
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * (2 << 20))
    with pytest.raises(ConfigError, match="over the"):
        read_yaml_mapping(big)
    with pytest.raises(ConfigError, match="does not exist or is not a regular file"):
        read_yaml_mapping(tmp_path)


# --- anchor bombs ---
@pytest.mark.parametrize("command", ["model", "sweep", "demo", "bringup"])
def test_an_anchor_bomb_as_bar_mass(tmp_path, capsys, command):
    p = _bomb_config(tmp_path)
    argv = [command, "--config", str(p)]
    if command == "bringup":
        argv += ["--duration", "0.1"]
    else:
        argv += ["--out", str(tmp_path / "out")] + (["--n", "2"] if command == "sweep" else [])
    line = _one_line_exit_2(capsys, argv, "alias", tmp_path=tmp_path)
    assert len(line) < 400


def test_a_small_bomb_under_the_limit_is_shown_short(tmp_path):
    # 4 levels of 9: 6561 lols, under MAX_EXPANDED_NODES: the loader reads it, the key refuses it
    text = PAPER.read_text().replace(
        "    bar:\n", "    aaa_bomb:\n" + _bomb(levels=4) + "\n    bar:\n", 1
    )
    text = text.replace("      mass: 0.156", "      mass: *a3", 1)
    p = tmp_path / "small.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_config(p)
    assert len(str(e.value)) < 300


def test_too_many_aliases_and_a_recursive_one(tmp_path):
    many = "a: &a 1\nb: [" + ", ".join(["*a"] * (MAX_ALIASES + 1)) + "]\n"
    p = tmp_path / "many.yaml"
    p.write_text(many)
    with pytest.raises(ConfigError, match=f"more than {MAX_ALIASES} YAML aliases"):
        read_yaml_mapping(p)
    p.write_text("a: &a [1, *a]\n")
    with pytest.raises(ConfigError, match="recursive"):
        read_yaml_mapping(p)
    p.write_text("a: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError):
        read_yaml_mapping(p)
    assert MAX_EXPANDED_NODES >= 1000


def test_an_override_bomb_is_refused():
    with pytest.raises(ConfigError, match="alias"):
        parse_override("bar.mass=" + "[" + ", ".join(["*x"] * 200) + "]")


def test_show_is_bounded():
    deep = ["lol"] * 9
    for _ in range(9):
        deep = [deep] * 9  # 9**10 leaves, shared: repr would be gigabytes
    assert len(show(deep)) <= SHOW_CHARS
    assert show(10**400) == "an integer of 401 digits"
    assert len(show("x" * 10**6)) <= SHOW_CHARS


# --- bringup, multi-process ---
def test_bringup_refuses_a_misspelled_key_before_any_node_starts(tmp_path, capsys, monkeypatch):
    from regrasp_bringup import launcher

    def no_start(*a, **k):
        raise AssertionError("a node was started with a bad config")

    monkeypatch.setattr(launcher.Launcher, "start", no_start)
    p = _variant(tmp_path, "length: 0.4", "lenght: 0.4")
    _one_line_exit_2(capsys, ["bringup", "--config", str(p), "--duration", "1"], "bar.lenght")


# --- bounds of the arguments ---
@pytest.mark.parametrize(
    "extra, named",
    [
        (["--n", str(10**30)], "--n"),
        (["--n", "0"], "--n"),
        (["--workers", str(10**9)], "--workers"),
        (["--latency", "1e300"], "--latency"),
        (["--camera-rate", "1e9"], "--camera-rate"),
        (["--velocity-window", str(10**12)], "--velocity-window"),
    ],
)
def test_sweep_bounds(tmp_path, capsys, extra, named):
    argv = ["sweep", "--config", str(PAPER), "--out", str(tmp_path / "out")]
    argv += extra if "--n" in extra else extra + ["--n", "2"]
    _one_line_exit_2(capsys, argv, named, tmp_path=tmp_path)


@pytest.mark.parametrize(
    "argv, named",
    [
        (["demo", "--timeout", "1e12"], "--timeout"),
        (["bringup", "--duration", "1e12"], "--duration"),
        (["bringup", "--grace", "-1"], "--grace"),
        (["demo", "--seed", str(10**30)], "sim.seed"),
        (["replay", "no_bag", "--rate", "1e9"], "--rate"),
        (["replay", "no_bag", "--wait-subscribers", "1e9"], "--wait-subscribers"),
    ],
)
def test_duration_bounds(tmp_path, capsys, argv, named):
    if argv[0] == "demo":
        argv = argv + ["--out", str(tmp_path / "out")]
    _one_line_exit_2(capsys, argv, named, tmp_path=tmp_path)


@pytest.mark.parametrize(
    "old, new",
    [
        ("loop.object_state_rate", "camera.rate"),
        ("loop.object_state_latency", "camera.latency"),
        ("plant.camera_rate", "camera.rate"),
        ("plant.camera_latency", "camera.latency"),
        ("hardware.camera_fps", "camera.rate"),
    ],
)
def test_the_cameras_rate_and_latency_are_one_fact(old, new, tmp_path):
    """One camera, one set of keys (config.ONE_CAMERA_FACT): a file or an override that says it
    again under an earlier key is refused, naming both keys and the values it gave."""
    import yaml

    from regrasp_common.config import load_config, read_yaml, with_overrides

    src = ROOT / "config" / "sim_camera60_latency30.yaml"
    section, key = old.split(".")
    data = read_yaml(src)
    data.setdefault(section, {})[key] = 1000.0 if key.endswith("rate") else 0.0
    path = tmp_path / "twice.yaml"
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": data}}))
    with pytest.raises(ConfigError, match=rf"{old} = .* and {new} = .*set {new} only"):
        load_config(path)
    with pytest.raises(ConfigError, match=rf"{old} = .*set {new} only"):
        with_overrides(load_config(src), {old: 1000.0})
    cfg = load_config(src)  # the shipped file says it once: every reader sees 60 Hz and 30 ms
    assert (cfg.camera.rate, cfg.camera.latency) == (60.0, 0.03)
