"""A recorder process killed midway (SIGINT, SIGTERM) leaves a bag that reads back to the kill."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from regrasp_testing.bags_graph import spin_until

from regrasp_common import qos, topics
from regrasp_common.ros_env import child_environment

pytestmark = pytest.mark.ros

RECORDER = Path(sys.executable).with_name("regrasp-recorder")
BEFORE_KILL = 150  # messages published (and given time to arrive) before the signal


def _run_and_kill(ctx, bag: Path, sig: int, storage: str):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from regrasp_interfaces.msg import ObjectState

    node = Node("bags_kill_publisher", context=ctx)
    pub = node.create_publisher(ObjectState, topics.resolve(topics.OBJECT_STATE), qos.CONTROL)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    # Another test's node may still listen on the topic in this domain (rclpy keeps a node that was
    # not destroyed on the domain while the process lives): wait for the recorder's subscription,
    # not for any.
    topic = topics.resolve(topics.OBJECT_STATE)

    def recorder_listens() -> bool:
        return any(e.node_name == "recorder" for e in node.get_subscriptions_info_by_topic(topic))

    proc = subprocess.Popen(
        [
            str(RECORDER),
            "--ros-args",
            "-p",
            f"bag_dir:={bag}",
            "-p",
            f"storage:={storage}",
            "-p",
            f"topics:=['{topics.resolve(topics.OBJECT_STATE)}']",
            "-p",
            "flush_period_s:=0.1",
        ],
        env=child_environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    sent = 0
    try:
        assert spin_until(
            ex, lambda: recorder_listens() and pub.get_subscription_count() > 0, timeout_s=20.0
        ), "recorder process never subscribed"

        def publish():
            nonlocal sent
            m = ObjectState(y=float(sent), valid=True)
            m.header.stamp.sec = 1 + sent
            pub.publish(m)
            sent += 1

        for _ in range(BEFORE_KILL):
            publish()
            time.sleep(0.002)
        time.sleep(1.0)  # delivered and flushed (generous: the machine is shared)
        proc.send_signal(sig)
        # Keep the stream going while it shuts down, as a live graph would.
        end = time.monotonic() + 10.0
        while proc.poll() is None and time.monotonic() < end:
            publish()
            time.sleep(0.002)
        out, _ = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        node.destroy_node()
        ex.shutdown()
    return proc.returncode, out, sent


@pytest.mark.parametrize(
    "sig,storage",
    [(signal.SIGINT, "mcap"), (signal.SIGTERM, "mcap"), (signal.SIGTERM, "sqlite3")],
    ids=["sigint-mcap", "sigterm-mcap", "sigterm-sqlite3"],
)
def test_killed_recorder_leaves_readable_bag(ros_context, tmp_path, sig, storage):
    from regrasp_bringup.bags import open_bag

    bag = tmp_path / "bag"
    rc, out, sent = _run_and_kill(ros_context, bag, sig, storage)
    assert rc == 0, out
    assert "closed" in out, out
    assert (bag / "metadata.yaml").exists()
    with open_bag(bag) as b:
        ys = [b.deserialize(m).y for m in b.messages()]
        assert b.topics[topics.resolve(topics.OBJECT_STATE)].count == len(ys)
    # Everything up to the kill, in order, nothing lost; then at most what came in while closing.
    assert len(ys) >= BEFORE_KILL
    assert ys == [float(i) for i in range(len(ys))]
    assert len(ys) <= sent


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_sigkilled_recorder_bag_is_refused_clearly_and_recovers(ros_context, tmp_path, storage):
    from regrasp_bringup.bags import BagError, open_bag, recover_bag

    bag = tmp_path / "bag"
    rc, out, sent = _run_and_kill(ros_context, bag, signal.SIGKILL, storage)
    assert rc == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"bag '.*bag' has no metadata.yaml.*never closed"):
        open_bag(bag)
    fixed, counts = recover_bag(bag)
    with open_bag(fixed) as b:
        ys = [b.deserialize(m).y for m in b.messages()]
    # Flushed every 0.1 s and killed 1 s after the first BEFORE_KILL messages: all of them kept.
    assert counts == {topics.resolve(topics.OBJECT_STATE): len(ys)}
    assert len(ys) >= BEFORE_KILL
    assert ys == [float(i) for i in range(len(ys))]
