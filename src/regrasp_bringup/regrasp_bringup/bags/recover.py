"""Rebuild a bag whose recorder never closed it (SIGKILL, power loss, a full disk): no
metadata.yaml, or one next to a storage file that is cut short or damaged; an MCAP file without
its summary and footer, or a sqlite3 file with its last transaction open.

Everything that reached the file is kept: the MCAP file is read record by record (each chunk's CRC
checked) up to the first incomplete or damaged one; the sqlite3 file is read row by row in id order
up to the first row sqlite cannot read (sqlite rolls an open transaction back). `recover` says
where it stopped: at the end of the file, or at which byte offset (MCAP) or row (sqlite3) and why.
The result is a new, complete bag; the original is left untouched.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from regrasp_bringup.bags.errors import BagError
from regrasp_bringup.bags.reader import detail
from regrasp_bringup.bags.typestore import regrasp_typestore
from regrasp_bringup.bags.writer import BagWriter
from regrasp_common.errors import ConfigError


def _storage_file(src: Path) -> Path:
    files = (
        sorted(p for p in src.iterdir() if p.suffix in (".mcap", ".db3")) if src.is_dir() else [src]
    )
    if not files:
        raise BagError(f"bag '{src}' holds no .mcap or .db3 file to recover")
    if len(files) > 1:
        raise BagError(
            f"bag '{src}' holds several storage files ({', '.join(p.name for p in files)}); "
            "recover them one at a time"
        )
    return files[0]


@dataclass
class Stop:
    """Where reading a storage file stopped: at its end (damage empty), else where and why."""

    where: str = "the end of the file"
    damage: str = ""
    # past the damage: (byte offset, messages) of each whole chunk found further on
    resumed: list = field(default_factory=list)
    # messages left out: they do not deserialize (damaged inside a chunk that has no CRC) or
    # their type has no readable definition
    skipped: int = 0

    def __str__(self) -> str:
        if not self.damage:
            return f"read to {self.where}"
        text = f"stopped at {self.where}: {self.damage}"
        if self.resumed:
            n = sum(k for _, k in self.resumed)
            text += (
                f"; read on past it from byte {self.resumed[0][0]}: {n} more messages in "
                f"{len(self.resumed)} whole chunks"
            )
        else:
            text += "; nothing whole after it"
        if self.skipped:
            text += f"; {self.skipped} damaged or untyped messages left out"
        return text


# A chunk found by the scan past a damage must be at least this long (its fixed fields).
_CHUNK_MIN = 8 + 8 + 8 + 4 + 4 + 8
_COMPRESSIONS = ("", "lz4", "zstd")


def _chunk_at(buf, pos: int, size: int, channels: dict):
    """The records of a whole chunk that starts at `pos` (its opcode byte), or None: the scan past
    a damage takes only a chunk whose fields all agree (length within the file, a known
    compression, the uncompressed size, every inner record read to its end, messages on known
    channels), so random bytes are not taken for one."""
    import io

    from mcap.data_stream import ReadDataStream
    from mcap.records import Channel, Chunk, Message
    from mcap.stream_reader import breakup_chunk

    if pos + 9 > size:
        return None
    length = int.from_bytes(buf[pos + 1 : pos + 9], "little")
    if length < _CHUNK_MIN or pos + 9 + length > size:
        return None
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(buf[pos + 9 : pos + 9 + length])))
        if chunk.compression not in _COMPRESSIONS:
            return None
        if chunk.compression == "" and chunk.uncompressed_size != len(chunk.data):
            return None
        if 8 + 8 + 8 + 4 + 4 + len(chunk.compression) + 8 + len(chunk.data) != length:
            return None
        inner = breakup_chunk(chunk, validate_crc=True)
    except Exception:
        return None
    if not inner:
        return None
    known = set(channels) | {r.id for r in inner if isinstance(r, Channel)}
    msgs = [r for r in inner if isinstance(r, Message)]
    if msgs and not any(r.channel_id in known for r in msgs):
        return None
    return pos + 9 + length, inner


def _mcap_records(path: Path, stop: Stop):
    """(topic, type, definition, timestamp_ns, data) of every complete message in an MCAP file:
    read record by record up to the first incomplete or damaged record or chunk (`stop` says where
    and why), then past a damage the file is scanned for the next whole chunk, and read on from
    each one found (`stop.resumed` says where and how many messages came back)."""
    import mmap

    from mcap.records import Channel, Chunk, Message, Schema
    from mcap.stream_reader import StreamReader, breakup_chunk

    schemas, channels = {}, {}
    size = path.stat().st_size

    def messages(inner):
        for r in inner:
            if isinstance(r, Schema):
                schemas[r.id] = r
            elif isinstance(r, Channel):
                channels[r.id] = r
            elif isinstance(r, Message) and r.channel_id in channels:
                ch = channels[r.channel_id]
                sc = schemas.get(ch.schema_id)
                yield (
                    ch.topic,
                    sc.name if sc else "",
                    sc.data.decode("utf-8", "replace") if sc else "",
                    r.log_time,
                    r.data,
                )

    damaged_at = None
    with open(path, "rb") as f:
        it = StreamReader(f, emit_chunks=True, record_size_limit=size).records
        while True:
            at = f.tell()
            try:
                rec = next(it)
                inner = breakup_chunk(rec, validate_crc=True) if isinstance(rec, Chunk) else [rec]
            except StopIteration:
                return
            except Exception as exc:  # the cut or the damage: what came before is kept
                stop.where = f"byte {at} of {size} ({path.name})"
                stop.damage = (
                    "the file ends inside this record (cut short: a killed recorder or a full "
                    "disk; or its length field is damaged)"
                    if f.tell() >= size
                    else f"a damaged record or chunk ({detail(exc)})"
                )
                damaged_at = at
                break
            yield from messages(inner)
        if damaged_at is None or size == 0:
            return
        # Past the damage: every whole chunk further on (a chunk's own fields must agree).
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as buf:
            pos = damaged_at + 1
            while True:
                pos = buf.find(b"\x06", pos)
                if pos < 0:
                    return
                found = _chunk_at(buf, pos, size, channels)
                if found is None:
                    pos += 1
                    continue
                end, inner = found
                n = 0
                for m in messages(inner):
                    n += 1
                    yield m
                if n:
                    stop.resumed.append((pos, n))
                pos = end


# Ids probed past the last row found before a damaged sqlite3 table counts as read to its end.
MAX_ID_GAP = 1000


def _sqlite_records(path: Path, stop: Stop):
    """The rows of a rosbag2 sqlite3 file in id order, up to the first that cannot be read."""
    import sqlite3

    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    except sqlite3.Error as exc:
        stop.where, stop.damage = f"the start of {path.name}", f"sqlite cannot open it: {exc}"
        return
    try:
        try:
            topics = {
                tid: (name, typ)
                for tid, name, typ in conn.execute("SELECT id, name, type FROM topics")
            }
            defs = {}
            try:
                for typ, text in conn.execute(
                    "SELECT topic_type, encoded_message_definition FROM message_definitions"
                ):
                    defs[typ] = text
            except sqlite3.Error:
                pass  # older bags: no definitions table; the typestore knows the types
        except sqlite3.Error as exc:
            stop.where = f"the tables of {path.name}"
            stop.damage = f"sqlite cannot read them: {exc}"
            return

        def every_id():  # the table's b-tree is damaged: probe ids in turn up to a long gap
            rid, misses = 0, 0
            while misses < MAX_ID_GAP:
                rid += 1
                yield rid
                misses += 1  # reset by the caller's hit (see below)

        try:
            ids = [r[0] for r in conn.execute("SELECT id FROM messages ORDER BY id")]
            probing = False
        except sqlite3.Error:
            ids, probing = every_id(), True
        gap = 0
        for n, rid in enumerate(ids, start=1):
            if probing and gap >= MAX_ID_GAP:
                return
            try:
                row = conn.execute(
                    "SELECT topic_id, timestamp, data FROM messages WHERE id = ?", (rid,)
                ).fetchone()
            except sqlite3.Error as exc:
                total = "?" if probing else str(len(ids))  # type: ignore[arg-type]
                stop.where = f"message row {n} of {total} (id {rid}, {path.name})"
                stop.damage = f"sqlite cannot read it: {exc}"
                return
            if row is None:
                gap += 1
                continue
            gap = 0
            if row[0] not in topics:
                continue
            name, typ = topics[row[0]]
            yield name, typ, defs.get(typ, ""), row[1], bytes(row[2])
    finally:
        conn.close()


def _needs_recovery(src: Path) -> bool:
    """A bag with metadata.yaml needs none when it opens, every message reads, and (MCAP) every
    chunk's CRC is right: a reader that trusts the index skips neither a cut nor a damaged chunk."""
    from regrasp_bringup.bags.reader import open_bag

    try:
        with open_bag(src) as b:
            for m in b.messages():
                b.deserialize(m)
    except BagError:
        return True
    storage_file = _storage_file(src)
    if storage_file.suffix == ".mcap":
        stop = Stop()
        for _ in _mcap_records(storage_file, stop):
            pass
        return bool(stop.damage)
    return False


@dataclass
class Recovery:
    """What `recover` did: the new bag, messages per topic, and where reading stopped."""

    bag: Path
    counts: dict
    stop: Stop

    def __str__(self) -> str:
        return f"recovered {sum(self.counts.values())} messages into {self.bag}; {self.stop}"


def recover_bag(src: str | Path, dst: str | Path | None = None) -> tuple[Path, dict[str, int]]:
    """Write the recoverable messages of `src` into a new bag `dst` (default: SRC_recovered)."""
    r = recover(src, dst)
    return r.bag, r.counts


def recover(src: str | Path, dst: str | Path | None = None) -> Recovery:
    """`recover_bag` with where it stopped (Recovery.stop)."""
    src = Path(src)
    if not src.exists():
        raise BagError(f"bag '{src}' does not exist")
    if src.is_dir() and (src / "metadata.yaml").exists() and not _needs_recovery(src):
        raise BagError(f"bag '{src}' has its metadata.yaml: it was closed and needs no recovery")
    storage_file = _storage_file(src)
    dst = Path(dst) if dst is not None else src.with_name(src.name + "_recovered")
    from regrasp_bringup.outdir import check_out_dir, mark_out_dir, prepare_out_dir

    # the one output contract (regrasp_bringup.outdir): a user's directory is refused, an old
    # recovery moved to DST.prev.N
    check_out_dir(dst, "--out")
    if dst.resolve() == src.resolve() or src.resolve() in dst.resolve().parents:
        raise BagError(f"--out {dst}: is the bag '{src}' or inside it; give a new directory")
    storage = "mcap" if storage_file.suffix == ".mcap" else "sqlite3"
    stop = Stop()
    records = (
        _mcap_records(storage_file, stop)
        if storage == "mcap"
        else _sqlite_records(storage_file, stop)
    )
    known = regrasp_typestore()
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register({k: v for k, v in known.fielddefs.items()})
    writer = None
    untyped: set[str] = set()
    try:
        for topic, msgtype, definition, ts, data in records:
            if topic in untyped:
                stop.skipped += 1
                continue
            if msgtype not in store.fielddefs:
                try:
                    if not definition:
                        raise ValueError("no definition")
                    store.register(get_types_from_msg(definition, msgtype))
                except Exception:  # a type nobody can read: its topic is left out, and said
                    untyped.add(topic)
                    stop.skipped += 1
                    continue
            try:  # a message the damage reached inside a chunk without a CRC: left out
                store.deserialize_cdr(data, msgtype)
            except Exception:
                stop.skipped += 1
                continue
            if writer is None:
                prepare_out_dir(dst, "bag-info --recover", "--out", create=False)
                writer = BagWriter(dst, storage, store)
                mark_out_dir(dst, "bag-info --recover")
            if not writer.has_topic(topic):
                writer.add_topic(topic, msgtype)
            writer.write(topic, max(int(ts), 0), data)
    except ConfigError:
        raise
    except Exception as exc:  # never a traceback: the damage is named, what was written is kept
        from regrasp_bringup.bags.reader import detail

        raise BagError(
            f"bag '{src}': recovery failed in {storage_file.name} ({detail(exc)})"
        ) from None
    finally:
        if writer is not None:
            writer.close()
    if writer is None:
        raise BagError(
            f"bag '{src}': no complete message in {storage_file.name}; nothing to recover ({stop})"
        )
    return Recovery(dst, writer.counts(), stop)
