"""Bags that end badly: a recorder SIGKILLed (sqlite3 as well as MCAP), a disk that fills up
(RLIMIT_FSIZE in a child process), and a storage file damaged in the middle. `recover` brings back
every message that reached the file, up to the damage, and says where it stopped."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap

import pytest

from regrasp_bringup.bags import BagError, open_bag
from regrasp_bringup.bags.recover import recover
from regrasp_bringup.cli import main as cli

STORAGES = ["mcap", "sqlite3"]
TOPIC = "/regrasp/object_state"

# A child that writes ObjectStates through BagWriter, flushing every FLUSH_EVERY, until the file
# size limit (a full disk, as far as the writer can tell: write() fails with EFBIG) stops it. It
# prints the number of messages that were flushed (on disk) before the first failure.
FULL_DISK_CHILD = textwrap.dedent(
    """
    import json, resource, signal, sys
    from regrasp_bringup.bags.writer import BagWriter
    from regrasp_bringup.bags.typestore import regrasp_typestore
    path, storage, limit = sys.argv[1], sys.argv[2], int(sys.argv[3])
    from rclpy.serialization import serialize_message
    from regrasp_interfaces.msg import ObjectState
    store = regrasp_typestore()
    w = BagWriter(path, storage, store)
    w.add_topic("/regrasp/object_state", "regrasp_interfaces/msg/ObjectState")
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # write() then fails with EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    flushed = written = 0
    error = ""
    try:
        for i in range(1_000_000):
            msg = ObjectState(y=float(i), valid=True)
            msg.header.stamp.sec = 1 + i
            data = serialize_message(msg)
            w.write("/regrasp/object_state", (1 + i) * 10**9, data)
            written += 1
            if written % 20 == 0:
                w.flush()
                flushed = written
    except Exception as exc:
        error = repr(exc)
    try:
        w.close()
    except Exception as exc:
        error += " / close: " + repr(exc)
    print(json.dumps({"flushed": flushed, "written": written, "error": error}))
    """
)


def _ys(bag):
    with open_bag(bag) as b:
        return [b.deserialize(m).y for m in b.messages()]


def object_state_cdr(i: int) -> bytes:
    """ObjectState i (y = i, stamped 1 + i s) as the wire's CDR bytes."""
    from rclpy.serialization import serialize_message

    from regrasp_interfaces.msg import ObjectState

    msg = ObjectState(y=float(i), valid=True)
    msg.header.stamp.sec = 1 + i
    return serialize_message(msg)


def _write(path, storage, n):
    from regrasp_bringup.bags.typestore import regrasp_typestore
    from regrasp_bringup.bags.writer import BagWriter

    store = regrasp_typestore()
    w = BagWriter(path, storage, store)
    w.add_topic(TOPIC, "regrasp_interfaces/msg/ObjectState")
    for i in range(n):
        w.write(TOPIC, (1 + i) * 10**9, object_state_cdr(i))
        if (i + 1) % 50 == 0:
            w.flush()  # MCAP: one chunk per 50 messages
    w.close()
    return path


@pytest.mark.parametrize("storage", STORAGES)
def test_a_full_disk_leaves_a_bag_that_recovers_every_flushed_message(tmp_path, storage):
    bag = tmp_path / "bag"
    limit = 64 * 1024
    proc = subprocess.run(
        [sys.executable, "-c", FULL_DISK_CHILD, str(bag), storage, str(limit)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["error"], f"the size limit never stopped the writer: {out}"
    assert out["flushed"] >= 20, out
    try:
        ys = _ys(recover(bag, tmp_path / "fixed").bag)
    except BagError as exc:  # refused only when the bag as it stands is whole and undamaged
        if "needs no recovery" not in str(exc):
            raise
        ys = _ys(bag)
    # Every message that was on disk, in order; at most what was written.
    assert len(ys) >= out["flushed"] and len(ys) <= out["written"]
    assert ys == [float(i) for i in range(len(ys))]


def _damage_middle(bag, storage):
    (f,) = [p for p in bag.iterdir() if p.suffix in (".mcap", ".db3")]
    data = bytearray(f.read_bytes())
    if storage == "mcap":  # the length field of a chunk in the middle (rosbags writes no CRCs)
        from mcap.reader import make_reader

        with open(f, "rb") as fh:
            chunks = make_reader(fh).get_summary().chunk_indexes
        mid = chunks[len(chunks) // 2].chunk_start_offset + 1
        data[mid : mid + 8] = b"\xa5" * 8
    else:  # a page of the later rows zeroed (sqlite stores no checksums: junk in a row's
        # payload would pass unseen, a page that is no b-tree page does not)
        page = int.from_bytes(data[16:18], "big") or 65536
        mid = (3 * len(data) // 4) // page * page
        data[mid : mid + page] = bytes(page)
    f.write_bytes(bytes(data))
    return mid


@pytest.mark.parametrize("storage", STORAGES)
def test_a_damaged_bag_recovers_up_to_the_damage_and_says_where(tmp_path, storage, capsys):
    bag = _write(tmp_path / "bag", storage, 400)
    assert _ys(bag) == [float(i) for i in range(400)]
    _damage_middle(bag, storage)
    r = recover(bag, tmp_path / "fixed")
    ys = _ys(r.bag)
    assert r.stop.damage, f"the damage was not reported: {r.stop}"
    assert 0 < len(ys) < 400
    # everything before the damage, in order; past it (MCAP) the whole chunks that follow it
    before = next((i for i, y in enumerate(ys) if y != float(i)), len(ys))
    assert before > 0 and all(b > a for a, b in zip(ys, ys[1:], strict=False))
    if storage == "sqlite3":
        assert before == len(ys)
    # The command says it too.
    code = cli(["bag-info", str(bag), "--recover", "--out", str(tmp_path / "fixed2")])
    out = capsys.readouterr().out
    assert code == 0 and "stopped at" in out and ("byte" in out or "row" in out), out


@pytest.mark.parametrize("storage", STORAGES)
def test_an_intact_unclosed_bag_reads_to_the_end(tmp_path, storage):
    bag = _write(tmp_path / "bag", storage, 120)
    (bag / "metadata.yaml").unlink()  # as after a SIGKILL with everything flushed
    r = recover(bag, tmp_path / "fixed")
    assert r.stop.damage == "" and "end of the file" in str(r.stop)
    assert _ys(r.bag) == [float(i) for i in range(120)]


def test_a_closed_good_bag_needs_no_recovery(tmp_path):
    bag = _write(tmp_path / "bag", "mcap", 10)
    with pytest.raises(BagError, match="needs no recovery"):
        recover(bag)
    shutil.rmtree(bag)
