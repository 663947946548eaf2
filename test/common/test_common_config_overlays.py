"""The shipped configs are a base file and small overlays (issue #27): an overlay names its base
(`base:`) and sets only what differs; the loader merges them, the nodes get the flattened file
(config.ros_params_file), and config/ros/ holds the flattened files for other tools, current."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from regrasp_common.config import (
    BASE_KEY,
    ConfigError,
    flattened_params,
    is_overlay,
    load_config,
    read_yaml,
    read_yaml_mapping,
    ros_params_file,
)
from regrasp_common.node_main import params_files_flattened

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config"
OVERLAYS = sorted(p for p in CONFIG.glob("*.yaml") if is_overlay(p))


def _own(path: Path) -> dict:
    return read_yaml_mapping(path)["/**"]["ros__parameters"]


def test_the_shipped_scenarios_are_overlays_of_the_papers_file():
    names = {p.name for p in OVERLAYS}
    assert {"sim_camera60_latency30.yaml", "manipulator_h.yaml", "manipulator_h_real.yaml"} <= names
    assert not is_overlay(CONFIG / "sim_paper.yaml")  # the base: a whole params file


@pytest.mark.parametrize("path", OVERLAYS, ids=lambda p: p.name)
def test_an_overlay_sets_only_what_differs_from_its_base(path):
    base = read_yaml(path.parent / read_yaml_mapping(path)[BASE_KEY])
    own = _own(path)
    same = [
        f"{section}.{key}"
        for section, keys in own.items()
        for key, value in keys.items()
        if section in base and base[section].get(key, object()) == value
    ]
    assert same == [], f"{path.name} repeats its base's values"
    merged = read_yaml(path)
    for section, keys in own.items():
        for key, value in keys.items():
            assert merged[section][key] == value
    assert sum(len(v) for v in own.values()) < sum(len(v) for v in merged.values()) / 2
    load_config(path)  # and the merge is a valid config


def test_the_flattened_files_for_ros_tools_are_current():
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "flatten_configs.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    for path in OVERLAYS:
        flat = CONFIG / "ros" / path.name
        assert flat.read_text() == flattened_params(path)
        assert yaml.safe_load(flat.read_text())["/**"]["ros__parameters"] == read_yaml(path)


def _write(path: Path, base, data: dict) -> Path:
    doc = {"/**": {"ros__parameters": data}}
    if base is not None:
        doc = {BASE_KEY: base, **doc}
    path.write_text(yaml.safe_dump(doc))
    return path


def test_a_mapping_merges_key_by_key_and_a_list_is_replaced(tmp_path):
    _write(tmp_path / "b.yaml", None, {"clqr": {"q": [1.0, 2.0], "r": 1.0}, "bar": {"mass": 1.0}})
    over = _write(tmp_path / "o.yaml", "b.yaml", {"clqr": {"q": [3.0]}, "task": {"yd": 0.2}})
    assert read_yaml(over) == {
        "clqr": {"q": [3.0], "r": 1.0},
        "bar": {"mass": 1.0},
        "task": {"yd": 0.2},
    }


@pytest.mark.parametrize(
    "base, match",
    [
        ("a.yaml", r"base files go round or too deep: a.yaml -> b.yaml -> a.yaml"),
        ("missing.yaml", r"missing.yaml' does not exist"),
        (3, r"base = 3 must name a file"),
        ("", r"base = '' must name a file"),
    ],
)
def test_a_bad_base_is_refused_naming_it(tmp_path, base, match):
    _write(tmp_path / "a.yaml", "b.yaml", {"bar": {"mass": 1.0}})
    _write(tmp_path / "b.yaml", base, {"bar": {"length": 1.0}})
    with pytest.raises(ConfigError, match=match):
        read_yaml(tmp_path / "a.yaml")


def test_the_nodes_are_given_the_flattened_file(tmp_path):
    overlay = CONFIG / "sim_camera60_latency30.yaml"
    flat = ros_params_file(overlay)
    assert flat != overlay and yaml.safe_load(flat.read_text())["/**"]["ros__parameters"] == (
        read_yaml(overlay)
    )
    assert ros_params_file(CONFIG / "sim_paper.yaml") == CONFIG / "sim_paper.yaml"
    argv = ["node", "--ros-args", "--params-file", str(overlay), "-p", "x:=1"]
    assert params_files_flattened(argv) == [*argv[:3], str(flat), "-p", "x:=1"]
    plain = ["node", "--ros-args", "--params-file", str(CONFIG / "sim_paper.yaml")]
    assert params_files_flattened(plain) == plain


@pytest.mark.ros
def test_rcl_reads_an_overlay_through_its_flattened_file(ros_context):
    from rclpy.node import Node

    overlay = CONFIG / "sim_camera60_latency30.yaml"
    node = Node(
        "overlay_probe",
        context=ros_context,
        cli_args=["--ros-args", "--params-file", str(ros_params_file(overlay))],
        automatically_declare_parameters_from_overrides=True,
    )
    try:
        assert node.get_parameter("camera.rate").value == 60.0  # the overlay's
        assert node.get_parameter("bar.length").value == 0.4  # its base's
    finally:
        node.destroy_node()
