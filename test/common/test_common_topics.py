"""Topic names are relative so that a namespace moves the whole graph; /clock and /diagnostics
stay absolute."""

from __future__ import annotations

import os

import pytest

from regrasp_common import topics

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

ABSOLUTE = {"CLOCK": "/clock", "DIAGNOSTICS": "/diagnostics"}
NAMES = {
    k: v
    for k, v in vars(topics).items()
    if k.isupper() and isinstance(v, str) and k not in ABSOLUTE
}


def test_every_name_but_clock_and_diagnostics_is_relative():
    assert {k: getattr(topics, k) for k in ABSOLUTE} == ABSOLUTE
    assert NAMES and all(not v.startswith("/") for v in NAMES.values()), NAMES


@pytest.mark.parametrize(
    "given, ns", [("", ""), ("robot1", "/robot1"), ("/robot1/", "/robot1"), ("/a/b_2", "/a/b_2")]
)
def test_namespaces_are_made_absolute(given, ns):
    assert topics.check_namespace(given) == ns
    assert topics.resolve(topics.JOINT_STATES, given) == f"{ns}/joint_states"
    assert topics.resolve(topics.CLOCK, given) == "/clock"


@pytest.mark.parametrize("bad", ["1robot", "robot-1", "/a//b", "a b"])
def test_a_bad_namespace_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="is not a ROS namespace") as e:
        topics.check_namespace(bad)
    assert repr(bad) in str(e.value)


def test_the_namespace_of_a_recorded_graph_is_found_from_its_names():
    assert topics.find_namespace(["/clock", "/robot1/regrasp/status", "/robot1/tf"]) == "/robot1"
    assert topics.find_namespace(["/clock", "/regrasp/status"]) == ""
    assert topics.find_namespace(["/clock"]) == ""
    assert topics.find_namespace(["/diagnostics", "/robot1/regrasp/status"]) == "/robot1"


@pytest.mark.ros
def test_a_graph_in_a_namespace_puts_its_topics_under_it():
    from regrasp_bringup.graph import build_graph

    graph = build_graph(
        os.path.join(CONFIG_DIR, "sim_paper.yaml"),
        nodes=["gripper_driver", "supervisor"],
        namespace="robot1",
    )
    try:
        for node in graph.nodes.values():
            assert node.get_namespace() == "/robot1"
        own = {
            name
            for node in graph.nodes.values()
            for name, _ in node.get_publisher_names_and_types_by_node(node.get_name(), "/robot1")
        }
        assert "/robot1/regrasp/status" in own and "/robot1/gripper_controller/commands" in own
        absolute = ("/rosout", "/parameter_events", topics.DIAGNOSTICS)
        assert all(n.startswith("/robot1/") or n in absolute for n in own), own
        assert topics.DIAGNOSTICS in own
    finally:
        graph.shutdown()


def test_a_bad_namespace_is_a_config_error_before_any_node():
    from regrasp_bringup.graph import build_graph
    from regrasp_common.config import ConfigError

    with pytest.raises(ConfigError, match="'robot-1'"):
        build_graph(
            os.path.join(CONFIG_DIR, "sim_paper.yaml"),
            nodes=["gripper_driver"],
            namespace="robot-1",
        )
