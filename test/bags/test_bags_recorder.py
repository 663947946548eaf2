"""RecorderNode in an in-process graph: every message reaches the bag, readable by two readers."""

from __future__ import annotations

import pytest
from regrasp_testing.bags_graph import TOPIC_TYPES, run_graph

from regrasp_common import topics

pytestmark = pytest.mark.ros

ROUNDS = 120
IMAGE_EVERY = 2


def _record(ctx, tmp_path, storage, **kw):
    from regrasp_bringup.recorder_node import RecorderNode

    rec = RecorderNode(bag_dir=tmp_path / "bag", storage=storage, context=ctx, **kw)
    pubs = run_graph(ctx, rec, ROUNDS, IMAGE_EVERY)
    counts = rec.counts()
    rec.close()
    rec.close()  # idempotent
    rec.destroy_node()
    return tmp_path / "bag", pubs.sent, counts


@pytest.mark.parametrize("given", [True, False], ids=["given-topics", "discovered"])
def test_recorded_mcap_reads_back_with_rosbags_and_mcap(ros_context, tmp_path, given):
    topic_list = list(TOPIC_TYPES.items()) if given else None
    bag, sent, counts = _record(ros_context, tmp_path, "mcap", topics=topic_list)
    assert sent[topics.resolve(topics.CAMERA_IMAGE)] == ROUNDS // IMAGE_EVERY
    for t, n in sent.items():
        assert counts[t] == n, f"{t}: recorded {counts[t]} of {n}"

    # rosbags' reader, with only the bag's embedded definitions (no default typestore).
    from rosbags.highlevel import AnyReader

    got = {t: 0 for t in sent}
    last_y = None
    with AnyReader([bag]) as reader:
        for conn, _ts, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic in got:
                got[conn.topic] += 1
            if conn.topic == topics.resolve(topics.OBJECT_STATE):
                last_y = msg.y
            if conn.topic == topics.resolve(topics.CAMERA_IMAGE):
                assert (msg.width, msg.height, len(msg.data)) == (320, 240, 320 * 240 * 3)
        assert {c.topic: c.msgtype for c in reader.connections if c.topic in sent} == TOPIC_TYPES
    assert got == sent
    assert last_y == pytest.approx(0.1 + 0.001 * (ROUNDS - 1))

    # The independent mcap reader with its ROS 2 decoder.
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (mcap_file,) = bag.glob("*.mcap")
    got = {t: 0 for t in sent}
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        schemas = {s.name for s in reader.get_summary().schemas.values()}
        assert "regrasp_interfaces/msg/SupervisorStatus" in schemas
        # compressed by default: every chunk zstd (what both readers above decompressed)
        chunks = reader.get_summary().chunk_indexes
        assert chunks and {c.compression for c in chunks} == {"zstd"}
        assert sum(c.compressed_size for c in chunks) < sum(c.uncompressed_size for c in chunks)
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            if channel.topic in got:
                got[channel.topic] += 1
            if channel.topic == topics.resolve(topics.SUPERVISOR_STATUS):
                assert decoded.phase_name == "SLIDE"
    assert got == sent


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_compression_of_the_chunks_is_the_parameter(ros_context, tmp_path, compression):
    """`compression: none` writes plain chunks; zstd makes the synthetic camera's frames (flat
    grey with one moving row, as a rendered scene is mostly flat) many times smaller."""
    from mcap.reader import make_reader

    bag, sent, counts = _record(
        ros_context, tmp_path, "mcap", topics=list(TOPIC_TYPES.items()), compression=compression
    )
    assert counts == sent
    (mcap_file,) = bag.glob("*.mcap")
    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        chunks = reader.get_summary().chunk_indexes
        n = sum(1 for _ in reader.iter_messages())
    assert n == sum(sent.values())
    assert {c.compression for c in chunks} == {"" if compression == "none" else "zstd"}
    raw = sum(c.uncompressed_size for c in chunks)
    stored = sum(c.compressed_size for c in chunks)
    if compression == "none":
        assert stored == raw
    else:
        assert stored * 10 < raw, (stored, raw)


def test_sqlite3_storage_and_header_stamps(ros_context, tmp_path):
    from regrasp_bringup.bags import open_bag

    bag, sent, counts = _record(
        ros_context, tmp_path, "sqlite3", topics=list(TOPIC_TYPES.items()), stamp_source="header"
    )
    assert list(bag.glob("*.db3"))
    with open_bag(bag) as b:
        assert b.storage == "sqlite3"
        assert {t: i.count for t, i in b.topics.items()} == sent
        stamps = [m.timestamp_ns for m in b.messages([topics.resolve(topics.OBJECT_STATE)])]
        ys = [b.deserialize(m).y for m in b.messages([topics.resolve(topics.OBJECT_STATE)])]
    # With stamp_source=header the bag time is the message's stamp: 5 ms apart from 1 s.
    assert stamps == [1_000_000_000 + 5_000_000 * i for i in range(ROUNDS)]
    assert ys == pytest.approx([0.1 + 0.001 * i for i in range(ROUNDS)])


def test_bad_storage_and_existing_bag_are_refused(ros_context, tmp_path):
    from regrasp_bringup.bags import BagError
    from regrasp_bringup.recorder_node import RecorderNode

    with pytest.raises(BagError, match="storage = 'zip' is not one of mcap, sqlite3"):
        RecorderNode(topics=[], bag_dir=tmp_path / "a", storage="zip", context=ros_context)
    with pytest.raises(BagError, match="compression = 'gzip' is not one of zstd, none"):
        RecorderNode(topics=[], bag_dir=tmp_path / "c", compression="gzip", context=ros_context)
    (tmp_path / "b").mkdir()
    with pytest.raises(BagError, match="exists already"):
        RecorderNode(topics=[], bag_dir=tmp_path / "b", storage="mcap", context=ros_context)


def test_a_namespaced_recorder_keeps_to_its_robot(ros_context, tmp_path):
    """Recording the whole graph in /robot1 takes /robot1's topics, /clock and /diagnostics, not
    those of another robot or a tool on the same domain."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from regrasp_testing.bags_graph import spin_until
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    from regrasp_bringup.recorder_node import RecorderNode

    rec = RecorderNode(bag_dir=tmp_path / "bag", context=ros_context, namespace="robot1")
    mine = Node("mine", context=ros_context, namespace="robot1")
    other = Node("other", context=ros_context)
    pubs = [
        mine.create_publisher(String, "status_text", 10),
        other.create_publisher(String, "robot2/status_text", 10),
        other.create_publisher(String, "status_text", 10),
        other.create_publisher(Clock, "/clock", 10),
    ]
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (rec, mine, other):
        ex.add_node(n)
    try:
        everything = {"/robot1/status_text", "/robot2/status_text", "/status_text", "/clock"}
        assert spin_until(
            ex,
            lambda: (
                everything <= {n for n, _ in rec.get_topic_names_and_types()}
                and {"/robot1/status_text", "/clock", "/diagnostics"} <= set(rec.recorded_topics())
            ),
        ), rec.recorded_topics()
        rec._discover()  # a discovery round with every topic known
        got = set(rec.recorded_topics())
        assert not got & {"/robot2/status_text", "/status_text"}, (got, pubs)
        # /diagnostics is the host's one topic (the recorder's own statuses are on it)
        shared = ("/clock", "/rosout", "/diagnostics")
        assert all(t.startswith("/robot1/") or t in shared for t in got), got
    finally:
        for n in (rec, mine, other):
            ex.remove_node(n)
            n.destroy_node()
        ex.shutdown()
