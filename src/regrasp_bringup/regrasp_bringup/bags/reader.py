"""Read a rosbag2 bag (directory with metadata.yaml, or a bare .mcap / .db3 file) offline.

Every problem becomes a BagError that names the bag and what is wrong: a path that does not exist,
a directory without metadata.yaml (a recording that never closed), a storage file that is
truncated or corrupt, a topic whose type has no definition (neither embedded in the bag nor a
Jazzy / regrasp_interfaces type), a message that does not deserialize.
"""

from __future__ import annotations

import sqlite3
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, NamedTuple

from rosbags.interfaces import MessageDefinitionFormat
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import (
    Stores,
    TypesysError,
    get_types_from_idl,
    get_types_from_msg,
    get_typestore,
)

from regrasp_bringup.bags.errors import BagError
from regrasp_bringup.bags.typestore import regrasp_typestore

try:  # rosbags reads sqlite3 bags through apsw when it is installed (it is, with rosbags)
    from apsw import Error as _ApswError
except ImportError:  # pragma: no cover
    _ApswError = sqlite3.DatabaseError

# The zstd module rosbags decompresses MCAP chunks with (the stdlib's on 3.14, else its backport):
# a damaged compressed chunk raises its ZstdError.
from rosbags.rosbag2.storage_mcap import zstd as _rosbags_zstd  # noqa: E402

_ZstdError = _rosbags_zstd.ZstdError

# Errors that a cut or damaged storage file raises inside rosbags, mcap parsing or sqlite.
# apsw's errors (apsw.CorruptError ...) are not sqlite3's: found by the bag property test.
_CORRUPT = (
    _ApswError,
    ReaderError,
    struct.error,
    sqlite3.DatabaseError,
    EOFError,
    ValueError,
    KeyError,
    IndexError,
    AssertionError,
    OSError,
    # a damaged length field: rosbags reads a size of up to 2**64 and asks for that much memory
    # (MemoryError) or an offset past what a seek takes (OverflowError): found by 4 MiB of random
    # bytes in the middle of a demo bag (issue #28)
    OverflowError,
    MemoryError,
    TypeError,
    UnicodeDecodeError,
    ZeroDivisionError,
    # a damaged compressed chunk (the recorder's chunks are zstd by default)
    _ZstdError,
)
# What a message that names a damaged bag keeps of the library's own error text.
_DETAIL_CHARS = 200
RECOVER_HINT = "`regrasp bag-info BAG --recover` rebuilds what is readable into a new bag"


def detail(exc: BaseException) -> str:
    """The error's type and the start of its text, on one line of bounded length."""
    text = " ".join(str(exc).split())
    if len(text) > _DETAIL_CHARS:
        text = text[:_DETAIL_CHARS] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


class BagMessage(NamedTuple):
    topic: str
    msgtype: str
    timestamp_ns: int  # the bag's timestamp (the recorder's receive time)
    data: bytes  # serialized CDR, as on the wire


@dataclass(frozen=True)
class TopicInfo:
    name: str
    msgtype: str
    count: int
    reliable: bool | None  # from the offered QoS, None when the bag does not say
    transient_local: bool | None  # every recorded publisher latched; None when the bag does not say
    definition: str  # 'embedded' or 'typestore'


class BagReader:
    """An open bag. Use as a context manager, or call close()."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f"bag '{self.path}' does not exist")
        if self.path.is_dir() and not (self.path / "metadata.yaml").exists():
            storage = sorted(p.name for p in self.path.iterdir() if p.suffix in (".mcap", ".db3"))
            hint = (
                (
                    f"; it holds {', '.join(storage)}: the recording never closed (killed with "
                    "SIGKILL or crashed). `regrasp bag-info --recover` rebuilds it"
                )
                if storage
                else ": not a rosbag2 bag"
            )
            raise BagError(f"bag '{self.path}' has no metadata.yaml{hint}")
        try:
            self._reader = Reader(self.path)
            self._reader.open()
        except FileNotFoundError as exc:
            raise BagError(f"bag '{self.path}': a file is missing: {exc}") from exc
        except _CORRUPT as exc:
            raise BagError(
                f"bag '{self.path}' is truncated or corrupt, cannot open it ({detail(exc)}); "
                f"{RECOVER_HINT}"
            ) from None
        self.storage = self._storage_name()
        try:
            self.typestore, self._origin = self._build_typestore()
        except BaseException:
            self._reader.close()
            raise

    # --- what the bag holds -------------------------------------------------------------------
    def _storage_name(self) -> str:
        files = [self.path] if self.path.is_file() else list(self.path.iterdir())
        return "mcap" if any(p.suffix == ".mcap" for p in files) else "sqlite3"

    def _build_typestore(self):
        """A typestore with each topic's type: embedded definitions first, else the known types."""
        known = regrasp_typestore()
        store = get_typestore(Stores.EMPTY)
        types: dict = {}
        origin: dict[str, str] = {}
        for conn in self._reader.connections:
            if conn.msgtype in origin:
                continue
            try:
                if conn.msgdef.format == MessageDefinitionFormat.MSG and conn.msgdef.data:
                    types.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
                    origin[conn.msgtype] = "embedded"
                    continue
                if conn.msgdef.format == MessageDefinitionFormat.IDL and conn.msgdef.data:
                    sep = "=" * 80 + "\n"
                    parts = (
                        conn.msgdef.data.split(sep)[1:]
                        if conn.msgdef.data.startswith(sep)
                        else ["IDL: x\n" + conn.msgdef.data]
                    )
                    for part in parts:
                        types.update(get_types_from_idl(part.split("\n", 1)[1]))
                    origin[conn.msgtype] = "embedded"
                    continue
            except TypesysError as exc:
                raise BagError(
                    f"bag '{self.path}': the embedded definition of '{conn.msgtype}' "
                    f"(topic '{conn.topic}') does not parse: {exc}"
                ) from exc
            if conn.msgtype not in known.fielddefs:
                raise BagError(
                    f"bag '{self.path}': topic '{conn.topic}' has type '{conn.msgtype}' "
                    "with no type definition: none is embedded in the bag and it is "
                    "neither a ROS 2 Jazzy type nor a regrasp_interfaces message"
                )
            origin[conn.msgtype] = "typestore"
        # Types a definition refers to (std_msgs/Header, ...) come from the known store.
        for name, fields in known.fielddefs.items():
            types.setdefault(name, fields)
        try:
            store.register(types)
        except TypesysError as exc:
            raise BagError(f"bag '{self.path}': its type definitions conflict: {exc}") from exc
        for conn in self._reader.connections:
            if conn.digest and origin[conn.msgtype] == "embedded":
                have = store.hash_rihs01(conn.msgtype)
                if have != conn.digest:
                    raise BagError(
                        f"bag '{self.path}': type '{conn.msgtype}' of topic '{conn.topic}'"
                        f" has hash {conn.digest} but its definition hashes to {have}"
                    )
        return store, origin

    @property
    def topics(self) -> dict[str, TopicInfo]:
        out: dict[str, TopicInfo] = {}
        for conn in self._reader.connections:
            qos = getattr(conn.ext, "offered_qos_profiles", None) or []
            reliable = latched = None
            if qos:
                reliable = all(q.reliability.name == "RELIABLE" for q in qos)
                latched = all(q.durability.name == "TRANSIENT_LOCAL" for q in qos)
            prev = out.get(conn.topic)
            count = conn.msgcount + (prev.count if prev else 0)
            out[conn.topic] = TopicInfo(
                conn.topic, conn.msgtype, count, reliable, latched, self._origin[conn.msgtype]
            )
        return out

    @property
    def message_count(self) -> int:
        return self._reader.message_count

    @property
    def start_ns(self) -> int:
        return self._reader.start_time if self.message_count else 0

    @property
    def end_ns(self) -> int:
        # rosbags reports end as last timestamp + 1 ns.
        return self._reader.end_time - 1 if self.message_count else 0

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) * 1e-9 if self.message_count else 0.0

    # --- messages -----------------------------------------------------------------------------
    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """The messages in timestamp order, optionally only those of `topics`."""
        wanted = None if topics is None else set(topics)
        if wanted is not None:
            unknown = wanted - set(self.topics)
            if unknown:
                raise BagError(
                    f"bag '{self.path}' has no topic {', '.join(sorted(unknown))}; it has "
                    f"{', '.join(sorted(self.topics))}"
                )
        conns = [c for c in self._reader.connections if wanted is None or c.topic in wanted]
        try:
            for conn, ts, data in self._reader.messages(connections=conns):
                yield BagMessage(conn.topic, conn.msgtype, ts, bytes(data))
        except _CORRUPT as exc:
            raise BagError(
                f"bag '{self.path}' is truncated or corrupt: reading failed ({detail(exc)}); "
                f"{RECOVER_HINT}"
            ) from None

    def deserialize(self, msg: BagMessage):
        """The message as a rosbags dataclass (fields named as in the .msg)."""
        try:
            return self.typestore.deserialize_cdr(msg.data, msg.msgtype)
        except (SerdeError, *_CORRUPT) as exc:
            raise BagError(
                f"bag '{self.path}': a message on '{msg.topic}' ({msg.msgtype}) at "
                f"{msg.timestamp_ns} ns does not deserialize ({detail(exc)}); {RECOVER_HINT}"
            ) from None

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    def __enter__(self) -> "BagReader":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_bag(path: str | Path) -> BagReader:
    return BagReader(path)


def bag_info(path: str | Path) -> dict:
    """Topics, types, counts, time span of a bag, as a JSON-able dict."""
    with BagReader(path) as bag:
        return {
            "path": str(bag.path),
            "storage": bag.storage,
            "message_count": bag.message_count,
            "start_ns": bag.start_ns,
            "end_ns": bag.end_ns,
            "duration_s": bag.duration_s,
            "topics": [
                {
                    "name": t.name,
                    "type": t.msgtype,
                    "count": t.count,
                    "reliable": t.reliable,
                    "definition": t.definition,
                }
                for t in sorted(bag.topics.values(), key=lambda t: t.name)
            ],
        }


def check_readable(path: str | Path) -> None:
    """Open the bag and read every message once (not deserialized): a BagError with a pointer to
    `bag-info --recover` for damage anywhere in it, before a command moves or publishes
    anything."""
    with BagReader(path) as bag:
        for _ in bag.messages():
            pass
