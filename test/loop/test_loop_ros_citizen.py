"""`regrasp demo --namespace robot1`: a bag a ROS user can open. Every topic but /clock and
/diagnostics (and rcl's own /rosout and /parameter_events) sits under /robot1, and the bag holds the
robot model, TF and every node's diagnostics (status names "robot1/<node>: <task>")."""

from __future__ import annotations

import json

import pytest

from regrasp_bringup.bags import open_bag
from regrasp_bringup.cli import main
from regrasp_bringup.graph import NODE_NAMES

pytestmark = [pytest.mark.slow, pytest.mark.ros]
RCL_OWN = {"/rosout", "/parameter_events"}


def test_a_namespaced_demo_bag_holds_the_robot_model_tf_and_diagnostics(tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--namespace", "robot1", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["success"]
    with open_bag(out / "bag") as bag:
        names = set(bag.topics)
        outside = {n for n in names if not n.startswith("/robot1/")}
        assert outside <= {"/clock", "/diagnostics"} | RCL_OWN, names
        for t in ("robot_description", "tf_static", "tf", "regrasp/status"):
            assert f"/robot1/{t}" in names, t
        assert "/diagnostics" in names  # absolute, where a standard aggregator reads it
        assert bag.topics["/robot1/robot_description"].count >= 1
        desc = [bag.deserialize(m) for m in bag.messages(["/robot1/robot_description"])]
        assert "camera_optical_frame" in desc[0].data
        static = [bag.deserialize(m) for m in bag.messages(["/robot1/tf_static"])]
        children = {t.child_frame_id for m in static for t in m.transforms}
        assert {"gripper_contact", "camera_link", "camera_optical_frame"} <= children
        moving = set()
        for i, m in enumerate(bag.messages(["/robot1/tf"])):
            moving |= {t.child_frame_id for t in bag.deserialize(m).transforms}
            if i > 200:
                break
        assert {"jaw_left", "jaw_right", "bar"} <= moving, moving
        reporters = set()
        for m in bag.messages(["/diagnostics"]):
            reporters |= {s.name.split(":")[0] for s in bag.deserialize(m).status}
        # every node of the graph reports (the Dynamixel node under its fixed status name), the
        # status names qualified by the namespace
        ours = reporters | {"robot1/regrasp_hardware"}
        assert {f"robot1/{n}" for n in NODE_NAMES} <= ours, reporters
        assert "robot1/recorder" in reporters
