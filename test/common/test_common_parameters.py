"""The one way a node reads parameters (regrasp_common.params.declare_parameters and the section
and key forms built on it) and the jaws' force model (regrasp_common.jaws)."""

from __future__ import annotations

from dataclasses import dataclass

import pytest
from rclpy.parameter import Parameter

from regrasp_common.errors import ConfigError
from regrasp_common.jaws import (
    jaw_force,
    jaw_torque,
    least_safe_force,
    normal_force_of,
    normal_force_of_pad,
    pad_force,
    pad_torque,
)
from regrasp_common.spec import spec


@dataclass(frozen=True)
class ProbeParameters:
    rate: float = spec("a rate", unit="Hz", lo=1.0, hi=100.0, default=10.0)
    mode: str = spec("a mode", default="a", choices=("a", "b"))
    names: list[str] | None = spec("optional names; unset: all", default=None)
    count: int = spec("a count", lo=0, hi=5, default=1)


def _node(ctx, name: str, **overrides):
    import rclpy

    return rclpy.create_node(
        name,
        context=ctx,
        parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()],
    )


def _declared(ctx, cls, prefix="", **overrides):
    node = _node(ctx, "params_probe", **overrides)
    try:
        from regrasp_common.params import declare_parameters

        return declare_parameters(node, cls, prefix), node.describe_parameters(
            [f"{prefix}.rate" if prefix else "rate", f"{prefix}.mode" if prefix else "mode"]
        )
    finally:
        node.destroy_node()


def test_a_nodes_own_parameters_come_with_their_spec(ros_context):
    p, (rate, mode) = _declared(ros_context, ProbeParameters)
    assert p == ProbeParameters()  # the defaults; the unset optional list is None
    assert p.names is None
    assert rate.description == "a rate [Hz]"
    assert (rate.floating_point_range[0].from_value, rate.floating_point_range[0].to_value) == (
        1.0,
        100.0,
    )
    assert mode.additional_constraints == "one of: a, b"
    p, _ = _declared(ros_context, ProbeParameters, rate=50.0, mode="b", names=["/x"])
    assert (p.rate, p.mode, p.names) == (50.0, "b", ["/x"])
    p, _ = _declared(ros_context, ProbeParameters, prefix="probe", **{"probe.count": 3})
    assert p.count == 3


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"rate": 500.0}, r"parameter 'rate'"),  # out of the range (rclpy's own refusal)
        ({"rate": "fast"}, r"parameter 'rate'"),  # the wrong type
        ({"mode": "c"}, r"mode = 'c' is not one of a, b"),
        ({"count": 9}, r"parameter 'count'"),
    ],
)
def test_a_bad_value_is_refused_naming_the_parameter(ros_context, overrides, message):
    with pytest.raises(ConfigError, match=message):
        _declared(ros_context, ProbeParameters, **overrides)


def test_one_key_of_a_section_is_declared_with_that_sections_spec(ros_context):
    from regrasp_common.params import declare_key

    node = _node(ros_context, "key_probe", **{"catch.normal_force": 3.0})
    try:
        assert declare_key(node, "catch.normal_force") == 3.0
        (desc,) = node.describe_parameters(["catch.normal_force"])
        assert desc.description.endswith("[N]")
    finally:
        node.destroy_node()
    node = _node(ros_context, "key_probe_unset")
    try:
        assert declare_key(node, "catch.normal_force") is None
    finally:
        node.destroy_node()
    node = _node(ros_context, "key_probe_bad", **{"catch.normal_force": -1.0})
    try:
        with pytest.raises(ConfigError, match="catch.normal_force"):
            declare_key(node, "catch.normal_force")
    finally:
        node.destroy_node()


def test_the_jaws_force_model_is_one_relation():
    lever = 0.05
    tau = jaw_torque(4.0, lever)
    assert tau == pytest.approx(0.1)  # each of two jaws: f_N / 2 * lever
    assert normal_force_of(tau, lever) == pytest.approx(4.0)
    assert 2.0 * pad_force(tau, lever) == pytest.approx(4.0)
    assert normal_force_of(8.4, lever) == pytest.approx(336.0)  # the largest f_N at 8.4 N m
    # the jaw joints' effort (N, what gripper_controller/commands carries): f_N / 2 per pad
    assert jaw_force(4.0) == pytest.approx(2.0) and normal_force_of_pad(2.0) == pytest.approx(4.0)
    assert pad_torque(jaw_force(4.0), lever) == pytest.approx(tau)
    assert pad_force(pad_torque(7.0, 0.04), 0.04) == pytest.approx(7.0)
    with pytest.raises(ValueError, match="lever_arm"):
        pad_torque(1.0, 0.0)


def test_the_least_safe_force_is_at_least_the_catch_force():
    assert least_safe_force(0.0, "x.safe_force", 2.5) == 2.5  # unset: the catch force
    assert least_safe_force(4.0, "x.safe_force", 2.5) == 4.0
    assert least_safe_force(4.0, "x.safe_force", None) == 4.0
    assert least_safe_force(0.0, "x.safe_force", None) == 0.0  # nothing to hold with
    with pytest.raises(ValueError, match=r"x\.safe_force = 1.0 N is below catch.normal_force"):
        least_safe_force(1.0, "x.safe_force", 2.5)
