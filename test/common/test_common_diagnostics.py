"""The shared diagnostics helper and the feedback throttle."""

from __future__ import annotations

import socket

import pytest

from regrasp_common import diagnostics as d
from regrasp_common.throttle import Throttle


def test_throttle_lets_at_most_the_rate_through_and_a_forced_event_at_once():
    th = Throttle(50.0)
    times = [i * 0.001 for i in range(1000)]  # 1 kHz for 1 s
    sent = [t for t in times if th.ready(t)]
    assert len(sent) == 50
    assert min(b - a for a, b in zip(sent[:-1], sent[1:], strict=True)) >= 0.02 - 1e-12
    assert th.ready(sent[-1] + 0.001, force=True)
    assert not th.ready(sent[-1] + 0.002)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_throttle_refuses_a_bad_rate(bad):
    with pytest.raises(ValueError, match="max_rate_hz"):
        Throttle(bad)


def test_status_levels_and_values():
    with pytest.raises(ValueError, match="diagnostic level 7"):
        d.Status(7)
    assert d.worst(d.Status(d.OK), d.Status(d.ERROR), d.Status(d.WARN)) == d.ERROR
    assert d.value_text(0.123456789) == "0.123457" and d.value_text(True) == "true"


def test_status_names_are_qualified_by_the_namespace():
    assert d.namespace_prefix("/") == "" and d.namespace_prefix("") == ""
    assert d.namespace_prefix("/robot1") == "robot1/"
    assert d.namespace_prefix("/a/b") == "a/b/"


def test_the_topic_is_absolute():
    from regrasp_common import topics

    assert topics.DIAGNOSTICS == "/diagnostics"
    assert topics.resolve(topics.DIAGNOSTICS, "/robot1") == "/diagnostics"


@pytest.mark.ros
def test_node_diagnostics_publish_every_task_and_survive_a_broken_one(ros_context):
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    node = Node("diag_test", context=ros_context, namespace="robot1")
    probe = Node("diag_probe", context=ros_context)
    got = []
    # absolute under a namespace, where a standard aggregator reads it
    probe.create_subscription(DiagnosticArray, "/diagnostics", got.append, 10)
    diag = d.NodeDiagnostics(node, period_s=0.05)
    diag.add("fine", lambda: d.Status(d.OK, "ok", {"x": 1.5}))
    diag.add("broken", lambda: 1 / 0)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(probe)
    try:
        for _ in range(400):
            ex.spin_once(timeout_sec=0.01)
            if got:
                break
        assert got, "no diagnostics on /diagnostics"
        fine, broken = got[0].status
        # the name carries the namespace; the device of a software node is its computer
        assert fine.name == "robot1/diag_test: fine" and fine.level == bytes([d.OK])
        assert fine.hardware_id == socket.gethostname()
        assert diag.qualified("regrasp_hardware: x") == "robot1/regrasp_hardware: x"
        assert [(kv.key, kv.value) for kv in fine.values] == [("x", "1.5")]
        assert broken.level == bytes([d.ERROR]) and "ZeroDivisionError" in broken.message
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()
