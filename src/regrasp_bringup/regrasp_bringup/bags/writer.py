"""Write a rosbag2 bag (MCAP or sqlite3) of serialized CDR messages, with definitions embedded.

A thin layer over rosbags' Writer that adds what a recorder needs: topics by name, a count per
topic, `flush()` so that what was written survives a crash of the process, and an idempotent
`close()` that writes metadata.yaml (the bag is complete only after it).

MCAP bags are compressed by default: each chunk with zstd (MCAP's own chunk compression, what
`ros2 bag record --storage-preset-profile zstd_fast` writes; read by the mcap and rosbags readers,
Foxglove and rosbag2 without a flag). sqlite3 bags are written as they come.
"""

from __future__ import annotations

from pathlib import Path

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys.store import Typestore

from regrasp_bringup.bags.errors import BagError
from regrasp_bringup.bags.typestore import regrasp_typestore

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
# MCAP chunk compression: zstd (the default), or none.
COMPRESSIONS = ("zstd", "none")
BAG_VERSION = 9  # rosbag2's format of Jazzy
_NO_TIME = QosTime(sec=0, nsec=0)


def offered_qos(reliable: bool = True, transient_local: bool = False, depth: int = 10) -> Qos:
    """A publisher's QoS profile in rosbag2's metadata terms (replay offers it again)."""
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=_NO_TIME,
        lifespan=_NO_TIME,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_NO_TIME,
        avoid_ros_namespace_conventions=False,
    )


def _qos_time(duration) -> QosTime:
    ns = int(getattr(duration, "nanoseconds", 0))
    return QosTime(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def qos_of_endpoint(profile) -> Qos:
    """A discovered publisher's QoS (rclpy's TopicEndpointInfo.qos_profile) in rosbag2's metadata
    terms, as `ros2 bag record` writes it: history and depth as discovery reports them (DDS does
    not send them: UNKNOWN and 0), reliability, durability, deadline, lifespan, liveliness."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


class BagWriter:
    """One bag being written. Not thread-safe: call it from one thread (an executor's callbacks)."""

    def __init__(
        self,
        path: str | Path,
        storage: str = "mcap",
        typestore: Typestore | None = None,
        compression: str = "zstd",
    ):
        if storage not in STORAGES:
            raise BagError(
                f"bag '{path}': unknown storage '{storage}'; use one of {', '.join(STORAGES)}"
            )
        if compression not in COMPRESSIONS:
            raise BagError(
                f"bag '{path}': unknown compression '{compression}'; use one of "
                f"{', '.join(COMPRESSIONS)}"
            )
        # chunk compression is MCAP's; a sqlite3 bag is never compressed
        self.compression = compression if storage == "mcap" else "none"
        self.path = Path(path)
        self.storage = storage
        if self.path.exists():
            raise BagError(
                f"bag '{self.path}' exists already; give a new directory "
                "(a bag is never overwritten)"
            )
        self.typestore = typestore if typestore is not None else regrasp_typestore()
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
        if self.compression == "zstd":
            # rosbags' STORAGE mode: the MCAP chunks zstd-compressed, the messages as they are
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        try:
            self._writer.open()
        except (WriterError, OSError) as exc:
            raise BagError(f"bag '{self.path}': cannot create it: {exc}") from exc
        self._connections: dict[str, object] = {}
        self._counts: dict[str, int] = {}
        self._closed = False

    # --- topics -------------------------------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, qos: list[Qos] | None = None) -> None:
        """Register a topic before writing to it; the type's definition goes into the bag."""
        self._check_open()
        if topic in self._connections:
            return
        if msgtype not in self.typestore.fielddefs:
            raise BagError(
                f"bag '{self.path}': topic '{topic}' has type '{msgtype}', which has no "
                "definition in the typestore (not a Jazzy type nor regrasp_interfaces)"
            )
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self.typestore, offered_qos_profiles=qos or ()
        )
        self._counts[topic] = 0

    def has_topic(self, topic: str) -> bool:
        return topic in self._connections

    def topic_types(self) -> dict[str, str]:
        """Topic -> type of every topic added."""
        return {t: c.msgtype for t, c in self._connections.items()}

    # --- messages -----------------------------------------------------------------------------
    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Append one serialized (CDR) message at `timestamp_ns` (nanoseconds)."""
        self._check_open()
        conn = self._connections.get(topic)
        if conn is None:
            raise BagError(f"bag '{self.path}': topic '{topic}' was not added before writing")
        if timestamp_ns < 0:
            raise BagError(f"bag '{self.path}': negative timestamp {timestamp_ns} ns on '{topic}'")
        self._writer.write(conn, int(timestamp_ns), data)
        self._counts[topic] += 1

    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return dict(self._counts)

    def flush(self) -> None:
        """Put everything written so far on disk, so a crash loses at most what came after.

        rosbags buffers MCAP messages in a chunk in memory and sqlite3 rows in a transaction; both
        are written out here. (This uses the storage objects of rosbags' Writer, which it does not
        expose as API; checked with rosbags 0.11.)
        """
        if self._closed:
            return
        st = self._writer.storage
        if st is None:
            return
        close_chunk = getattr(st, "close_chunk", None)
        if close_chunk is not None:  # MCAP
            if st.chunk.bio.tell():
                close_chunk()
            st.bio.flush()
        conn = getattr(st, "conn", None)
        if conn is not None:  # sqlite3
            conn.commit()

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Finish the bag (index, summary, metadata.yaml). Safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        self._writer.close()

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"bag '{self.path}' is closed")

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
