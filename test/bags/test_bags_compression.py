"""Bags are compressed by default (MCAP chunks, zstd), and the size of the same bag uncompressed
is read from its chunk index (what docs/bags.md's demo_bag table shows). No ROS is started."""

from __future__ import annotations

import pytest

from regrasp_bringup.bags import BagError, BagWriter, open_bag, regrasp_typestore
from regrasp_bringup.result_producers import mcap_sizes

N = 3000


def _write(path, compression):
    ts = regrasp_typestore()
    String = ts.types["std_msgs/msg/String"]
    with BagWriter(path, "mcap", ts, compression) as w:
        w.add_topic("/chatter", "std_msgs/msg/String")
        for i in range(N):
            data = ts.serialize_cdr(
                String(data=f"message {i % 50} " + "x" * 200), String.__msgtype__
            )
            w.write("/chatter", 1_000_000_000 + i * 1_000_000, data)
            if i % 1000 == 999:
                w.flush()  # a chunk per flush, as the recorder does
    return path


def test_the_default_is_zstd_and_the_uncompressed_size_is_that_of_a_plain_bag(tmp_path):
    default = BagWriter(tmp_path / "default", "mcap")
    assert default.compression == "zstd"
    default.close()
    packed = _write(tmp_path / "zstd2", "zstd")
    plain = _write(tmp_path / "none", "none")
    a, b = mcap_sizes(packed), mcap_sizes(plain)
    assert a["compression"] == ["zstd"] and b["compression"] == ["none"]
    assert a["messages"] == b["messages"] == N
    assert a["chunks"] == b["chunks"] >= 3
    assert a["chunk_bytes_uncompressed"] == b["chunk_bytes_uncompressed"]
    # the same chunks uncompressed: the plain bag's size, but for a few bytes of records that
    # name the compression (a chunk and its index record name "zstd", the summary's offsets)
    assert 0 <= a["uncompressed_file_bytes"] - b["file_bytes"] <= 10 * a["chunks"] + 100
    assert a["file_bytes"] * 5 < b["file_bytes"]
    # both read back whole, with every message
    for bag in (packed, plain):
        with open_bag(bag) as r:
            assert r.message_count == N
            msgs = list(r.messages())
            assert r.deserialize(msgs[-1]).data.startswith(f"message {(N - 1) % 50} ")


def test_a_sqlite3_bag_is_not_compressed_and_a_bad_compression_is_refused(tmp_path):
    w = BagWriter(tmp_path / "db", "sqlite3", None, "zstd")
    assert w.compression == "none"
    w.close()
    with pytest.raises(BagError, match="unknown compression 'lz5'"):
        BagWriter(tmp_path / "x", "mcap", None, "lz5")
