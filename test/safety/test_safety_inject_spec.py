"""The `--inject` spec (regrasp_common.inject): every kind parsed, every bad spec refused naming it,
and the demo and sweep refusing a bad one with exit 2 before anything is moved or written."""

from __future__ import annotations

import os

import pytest

from regrasp_common.config import ConfigError
from regrasp_common.inject import (
    KILLABLE_NODES,
    PHASES,
    SIM_PARAMETERS,
    BusFault,
    Kill,
    SimInjection,
    check_for_run,
    parse_injections,
)

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")


@pytest.mark.parametrize("node", KILLABLE_NODES)
@pytest.mark.parametrize("phase", ["energy_pumping", "free_flight", "slide"])
def test_kill_specs(node, phase):
    inj = parse_injections([f"kill={node}@{phase}"])
    assert inj.kills == (Kill(node, phase),) and inj.bus is None and not inj.sim.active
    assert inj.specs == (f"kill={node}@{phase}",)


@pytest.mark.parametrize("mode", ["silent", "gone"])
def test_bus_specs(mode):
    inj = parse_injections([f"bus={mode}@slide"])
    assert inj.bus == BusFault(mode, "slide") and not inj.kills


def test_sim_kinds_become_the_sim_nodes_parameters():
    inj = parse_injections(["toss_scale=0.7", "frame_drop=0.2,frame_freeze=free_flight"])
    assert inj.sim == SimInjection(toss_scale=0.7, frame_drop=0.2, frame_freeze="free_flight")
    params = inj.sim_parameters()
    assert params == {
        SIM_PARAMETERS["toss_scale"]: 0.7,
        SIM_PARAMETERS["frame_drop"]: 0.2,
        SIM_PARAMETERS["frame_freeze"]: "free_flight",
    }
    assert SimInjection.from_parameters(params) == inj.sim
    assert parse_injections([]).sim_parameters() == {} and parse_injections([]).empty


@pytest.mark.parametrize(
    "spec, named",
    [
        ("kill=sim@slide", "'sim'"),
        ("kill=tracker@flying", "'flying'"),
        ("kill=tracker", "WHAT@PHASE"),
        ("kill=@slide", "WHAT@PHASE"),
        ("bus=loose@slide", "'loose'"),
        ("toss_scale=0", "toss_scale=0"),
        ("toss_scale=-1", "toss_scale=-1"),
        ("toss_scale=nan", "'nan'"),
        ("toss_scale=fast", "'fast'"),
        ("frame_drop=1.0", "frame_drop=1.0"),
        ("frame_drop=-0.1", "frame_drop=-0.1"),
        ("frame_freeze=never", "'never'"),
        ("explode=now", "'explode'"),
        ("kill", "KIND=VALUE"),
        ("toss_scale=", "KIND=VALUE"),
    ],
)
def test_bad_specs_are_refused_naming_the_value(spec, named):
    with pytest.raises(ConfigError) as e:
        parse_injections([spec])
    assert named in str(e.value) and "--inject" in str(e.value)


def test_duplicates_are_refused():
    with pytest.raises(ConfigError, match="killed twice"):
        parse_injections(["kill=tracker@slide", "kill=tracker@free_flight"])
    with pytest.raises(ConfigError, match="one bus fault"):
        parse_injections(["bus=silent@slide", "bus=gone@slide"])
    with pytest.raises(ConfigError, match="given twice"):
        parse_injections(["toss_scale=0.7", "toss_scale=0.8"])


def test_what_a_run_can_take():
    with pytest.raises(ConfigError, match="--hardware-gripper emulated"):
        check_for_run(parse_injections(["bus=silent@slide"]))
    check_for_run(parse_injections(["bus=silent@slide"]), hardware_gripper="emulated")
    with pytest.raises(ConfigError, match="--plant sim"):
        check_for_run(parse_injections(["kill=tracker@slide"]), plant="model")
    check_for_run(parse_injections(["toss_scale=0.7"]), plant="model")


def test_phases_are_the_supervisors():
    from regrasp_control.core import Phase

    names = {p.name.lower() for p in Phase}
    assert set(PHASES) <= names


@pytest.mark.parametrize(
    "argv, named",
    [
        (["demo", "--inject", "kill=sim@slide"], "'sim'"),
        (["demo", "--inject", "bus=silent@slide"], "--hardware-gripper emulated"),
        (
            # real time: the emulated bus is in a process of its own, out of the demo's reach
            [
                "demo",
                "--real-time",
                "--hardware-gripper",
                "emulated",
                "--inject",
                "bus=silent@slide",
            ],
            "not supported with --real-time",
        ),
        (
            ["demo", "--real-time", "--inject", "kill=tracker@slide"],
            "not supported with --real-time",
        ),
        (
            [
                "sweep",
                "--config",
                os.path.join(CONFIG_DIR, "sim_paper.yaml"),
                "--n",
                "1",
                "--inject",
                "kill=tracker@x",
            ],
            "'x'",
        ),
        (
            [
                "sweep",
                "--config",
                os.path.join(CONFIG_DIR, "sim_paper.yaml"),
                "--n",
                "1",
                "--inject",
                "kill=tracker@slide",
            ],
            "--plant sim",
        ),
    ],
)
def test_cli_refuses_a_bad_inject_before_writing(tmp_path, capsys, argv, named):
    from regrasp_bringup.cli import main

    out = tmp_path / "out"
    code = main(argv + ["--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and named in err and "Traceback" not in err
    assert not out.exists()


def test_the_arm_controllers_former_name_still_works():
    assert parse_injections(["kill=arm_controller@slide"]).kills == (Kill("arm_motion", "slide"),)
