"""Parameters at run time: a parameter a node read once at start is read-only (a `ros2 param set`
of it is refused, saying so, and the value stays), and one the node applies when set changes its
behaviour, checked against its spec like a value at start (regrasp_common.params)."""

from __future__ import annotations

import os
from dataclasses import dataclass

import pytest
from rclpy.parameter import Parameter

from regrasp_common.spec import spec

pytestmark = pytest.mark.ros
CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "sim_paper.yaml")


def section_overrides(*sections, **changes):
    """The params file's keys of `sections` as overrides (config/sim_paper.yaml), and `changes`
    ('bar__length': 0.4 for bar.length)."""
    from regrasp_common.config import load_config

    cfg = load_config(CONFIG)
    values = {
        f"{s}.{k}": v
        for s in sections
        for k, v in vars(getattr(cfg, s)).items()
        if v is not None and not isinstance(v, (tuple, dict))
    }
    values.update({k.replace("__", "."): v for k, v in changes.items()})
    return [Parameter(k, value=v) for k, v in values.items()]


@dataclass(frozen=True)
class Probe:
    rate: float = spec("a rate", unit="Hz", lo=1.0, hi=100.0, default=10.0)
    mode: str = spec("a mode", default="a", choices=("a", "b"))


def test_a_parameter_read_at_start_is_read_only(ros_context):
    import rclpy

    from regrasp_common.params import declare_parameters, declare_section

    node = rclpy.create_node(
        "ro_probe",
        context=ros_context,
        parameter_overrides=section_overrides("bar", bar__length=0.4),
    )
    try:
        bar = declare_section(node, "bar")
        own = declare_parameters(node, Probe)
        assert bar.length == 0.4 and own.rate == 10.0
        (desc,) = node.describe_parameters(["bar.length"])
        assert desc.read_only
        # what `ros2 param set /supervisor bar.length 0.5` does: refused, with the reason
        (r,) = node.set_parameters([Parameter("bar.length", value=0.5)])
        assert not r.successful and "read-only" in r.reason, r.reason
        assert node.get_parameter("bar.length").value == 0.4
        (r,) = node.set_parameters([Parameter("rate", value=20.0)])
        assert not r.successful
        assert node.get_parameter("rate").value == 10.0
    finally:
        node.destroy_node()


def test_a_live_parameter_is_checked_against_its_spec_and_applied_when_set(ros_context):
    import rclpy

    from regrasp_common.params import declare_parameters

    node = rclpy.create_node("live_probe", context=ros_context)
    applied = []
    try:
        own = declare_parameters(node, Probe, live={"mode": applied.append})
        assert own.mode == "a"
        (desc,) = node.describe_parameters(["mode"])
        assert not desc.read_only
        (r,) = node.set_parameters([Parameter("mode", value="b")])
        assert r.successful and applied == ["b"]
        # refused like a bad value at start (not one of the choices), the old value kept
        (r,) = node.set_parameters([Parameter("mode", value="c")])
        assert not r.successful and "'c'" in r.reason and "mode" in r.reason, r.reason
        assert applied == ["b"] and node.get_parameter("mode").value == "b"
        # the others stay read-only
        (r,) = node.set_parameters([Parameter("rate", value=20.0)])
        assert not r.successful and "read-only" in r.reason
        with pytest.raises(ValueError, match="speed"):
            declare_parameters(node, Probe, prefix="other", live={"speed": print})
    finally:
        node.destroy_node()


def test_the_robot_state_nodes_tf_rate_takes_effect_when_set_and_its_arm_is_read_only(
    ros_context,
):
    from regrasp_description.robot_state_node import RobotStateNode

    node = RobotStateNode(
        context=ros_context, parameter_overrides=section_overrides("bar", "camera")
    )
    try:
        assert node.throttle.min_interval == pytest.approx(1 / 100.0)
        (r,) = node.set_parameters([Parameter("tf_rate", value=20.0)])
        assert r.successful, r.reason
        assert node.throttle.min_interval == pytest.approx(1 / 20.0)
        (r,) = node.set_parameters([Parameter("tf_rate", value=0.0)])  # below its range
        assert not r.successful and node.throttle.min_interval == pytest.approx(1 / 20.0)
        (r,) = node.set_parameters([Parameter("arm", value="iiwa")])
        assert not r.successful and "read-only" in r.reason
        assert node.get_parameter("arm").value == "planar3"
    finally:
        node.destroy_node()
