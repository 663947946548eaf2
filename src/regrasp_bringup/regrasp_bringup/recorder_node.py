"""Recorder: writes every topic of the graph (or those it is given) into a rosbag2 bag.

Subscriptions are raw (`raw=True`): the callback gets the exact wire bytes, which go into the bag
unchanged (re-serializing an rclpy message can add padding that strict readers reject). Each topic's
subscription QoS follows its publishers, as rosbag2's recorder does: reliable when every publisher
is reliable, else best effort (images from a best-effort camera driver); transient local when every
publisher is. A topic whose publishers are not known yet gets best effort for sensor types and
reliable for the rest, upgraded once its publishers appear if nothing was received yet.

Timestamps in the bag are the receive time on this node's clock (sim time when `use_sim_time` is
true, as `ros2 bag record --use-sim-time`); the messages keep their header stamps, which reports
use. `stamp_source: header` writes the header stamp instead where a message has one.

The bag is flushed every `flush_period_s` (steady clock) so a crash loses at most that much, and
`close()` (idempotent; called by run_node after Ctrl-C / SIGTERM)
writes the index and metadata.yaml.

Parameters: bag_dir, storage (mcap | sqlite3), compression (zstd | none: MCAP's chunk
compression, zstd by default), topics (names, or name:type; empty: every topic discovered),
exclude, stamp_source (receive | header), flush_period_s, discovery_period_s.
"""

from __future__ import annotations

import importlib
import struct
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from regrasp_bringup.bags import STORAGES, BagError, BagWriter, regrasp_typestore
from regrasp_bringup.bags.writer import COMPRESSIONS, offered_qos, qos_of_endpoint
from regrasp_common.diagnostics import ERROR, OK, WARN, NodeDiagnostics, Status
from regrasp_common.errors import ConfigError
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_parameters
from regrasp_common.spec import section_from_mapping, section_to_mapping, spec
from regrasp_common.topics import DIAGNOSTICS

NODE_NAME = "recorder"
# Depth of each recording subscription: room for bursts while the executor writes (an image is
# ~0.2 MB, so 100 of them are ~23 MB at worst).
RECORD_DEPTH = 100
# Types that a camera driver may publish best effort; without known publishers they are
# subscribed best effort, which matches reliable and best-effort publishers alike.
SENSOR_TYPES = frozenset(
    {
        "sensor_msgs/msg/Image",
        "sensor_msgs/msg/CompressedImage",
        "sensor_msgs/msg/CameraInfo",
        "sensor_msgs/msg/PointCloud2",
        "sensor_msgs/msg/LaserScan",
        "sensor_msgs/msg/Imu",
    }
)
DEFAULT_EXCLUDE = ("/parameter_events",)
STAMP_SOURCES = ("receive", "header")
_CDR_HEADER_BYTES = 4  # encapsulation: 2 bytes kind (0x0001 little endian CDR), 2 bytes options


def message_class(type_name: str):
    """The rclpy message class of 'pkg/msg/Name'."""
    try:
        pkg, kind, name = type_name.split("/")
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise BagError(
            f"message type '{type_name}' is not importable in this environment: {exc}"
        ) from exc


# Topics outside any namespace that a namespaced robot's bag still takes: /diagnostics is one
# topic for every robot of the host (the status names say whose: regrasp_common.diagnostics).
GLOBAL_TOPICS = frozenset({"/clock", "/rosout", DIAGNOSTICS})


def is_hidden(topic: str) -> bool:
    """Hidden topics (a name part starting with '_', e.g. actions' internals), as ROS 2 hides
    them."""
    return any(part.startswith("_") for part in topic.split("/"))


def header_stamp_ns(data: bytes) -> int:
    """The stamp of a serialized message whose first field is std_msgs/Header (0 if unreadable)."""
    if len(data) < _CDR_HEADER_BYTES + 8:
        return 0
    endian = "<" if data[1] == 1 else ">"
    sec, nsec = struct.unpack_from(endian + "iI", data, _CDR_HEADER_BYTES)
    return max(0, sec * 1_000_000_000 + nsec)


def _period(description: str):
    return spec(description, unit="s", lo=0.01, hi=60.0, default=0.5)


@dataclass(frozen=True)
class RecorderParameters:
    """The node's parameters (RecorderNode's keyword arguments, where given, take their place)."""

    bag_dir: str = spec(
        "directory of the bag to create (must not exist); empty: bag_<date>_<time>", default=""
    )
    storage: str = spec("storage plugin", default="mcap", choices=STORAGES)
    compression: str = spec(
        "MCAP chunk compression (zstd: readable by every MCAP reader; sqlite3 bags: none)",
        default="zstd",
        choices=COMPRESSIONS,
    )
    # No default: unset means every topic of the graph (rclpy cannot type an empty list).
    topics: list[str] | None = spec(
        "topics to record, 'name' or 'name:pkg/msg/Type'; unset: every topic of the graph "
        "(of a namespaced recorder: those under its namespace, /clock, /rosout and /diagnostics)",
        default=None,
    )
    exclude: list[str] = spec(
        "topics never recorded when recording the whole graph", default=list(DEFAULT_EXCLUDE)
    )
    stamp_source: str = spec(
        "bag timestamp: 'receive' (time of arrival on this node's clock) or 'header' (the "
        "message's header stamp where it has one)",
        default="receive",
        choices=STAMP_SOURCES,
    )
    flush_period_s: float = _period("how often the bag is written to disk (steady clock)")
    discovery_period_s: float = _period(
        "how often the graph is searched for new topics and publishers (steady clock)"
    )


def _default_bag_dir() -> str:
    return time.strftime("bag_%Y%m%d_%H%M%S")


class RecorderNode(Node):
    """Records raw messages of `topics` ([(name, type)], names with type None, or None: all)."""

    def __init__(
        self,
        topics: list[tuple[str, str | None]] | None = None,
        bag_dir: str | Path | None = None,
        storage: str | None = None,
        *,
        compression: str | None = None,
        stamp_source: str | None = None,
        exclude: list[str] | None = None,
        flush_period_s: float | None = None,
        discovery_period_s: float | None = None,
        node_name: str = NODE_NAME,
        **node_kwargs,
    ):
        super().__init__(node_name, **node_kwargs)
        given = {
            k: v
            for k, v in dict(
                storage=storage,
                compression=compression,
                stamp_source=stamp_source,
                exclude=exclude,
                flush_period_s=flush_period_s,
                discovery_period_s=discovery_period_s,
            ).items()
            if v is not None
        }
        try:
            p = declare_parameters(self, RecorderParameters)
            p = section_from_mapping(RecorderParameters, "", {**section_to_mapping(p), **given})
        except ConfigError as exc:
            raise BagError(f"recorder: {exc}") from exc
        self.bag_dir = Path(bag_dir if bag_dir is not None else (p.bag_dir or _default_bag_dir()))
        self.storage = p.storage
        self.stamp_source = p.stamp_source
        self.exclude = {t for t in p.exclude if t}
        wanted = [t for t in p.topics or [] if t]
        if topics is None and wanted:
            topics = [tuple(t.split(":", 1)) if ":" in t else (t, None) for t in wanted]
        # Wanted topics -> type (None: take it from the graph). None as a whole: everything.
        self._wanted: dict[str, str | None] | None = (
            None if topics is None else {name: typ for name, typ in topics}
        )
        self._typestore = regrasp_typestore()
        self._writer = BagWriter(self.bag_dir, self.storage, self._typestore, p.compression)
        self._subs: dict[str, object] = {}
        self._fallback_qos: set[str] = set()  # subscribed before any publisher was known
        self._has_header: dict[str, bool] = {}
        self._received: dict[str, int] = {}
        self._write_errors: dict[str, str] = {}
        self.skipped: dict[str, str] = {}  # topic -> why it is not recorded
        self._closed = False

        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._flush_timer = self.create_timer(
            p.flush_period_s,
            self.flush,
            clock=steady,
        )
        self._discovery_timer = self.create_timer(
            p.discovery_period_s,
            self._discover,
            clock=steady,
        )
        if self._wanted is not None:
            for name, typ in self._wanted.items():
                if typ is not None:
                    self._subscribe(name, typ)
        self.diagnostics = NodeDiagnostics(self, hardware_id=str(self.bag_dir))
        self.diagnostics.add("bag", self.status)
        self._discover()
        self.get_logger().info(
            f"recording into {self.bag_dir} ({self.storage}, compression "
            f"{self._writer.compression}); topics: "
            f"{'all' if self._wanted is None else ', '.join(self._wanted)}"
        )

    # --- subscriptions ------------------------------------------------------------------------
    def _publisher_qos(self, topic: str) -> tuple[bool, bool] | None:
        """(all reliable, all transient local) over the topic's publishers; None if none known."""
        infos = self.get_publishers_info_by_topic(topic)
        if not infos:
            return None
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return reliable, latched

    def _subscribe(self, topic: str, msgtype: str) -> None:
        if self._closed:
            return
        if msgtype not in self._typestore.fielddefs:
            if topic not in self.skipped:
                self.skipped[topic] = f"type '{msgtype}' has no definition"
                self.get_logger().warning(
                    f"not recording '{topic}': type '{msgtype}' has no "
                    "definition (not Jazzy, not regrasp_interfaces)"
                )
            return
        try:
            cls = message_class(msgtype)
        except BagError as exc:
            self.skipped[topic] = str(exc)
            self.get_logger().warning(f"not recording '{topic}': {exc}")
            return
        offered = self._publisher_qos(topic)
        reliable, latched = offered if offered else (msgtype not in SENSOR_TYPES, False)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=RECORD_DEPTH,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )
        if not self._writer.has_topic(topic):
            # Each publisher's own QoS, as discovery reports it (rosbag2's offered_qos_profiles);
            # a topic given by name before any publisher is known gets the profile it was
            # subscribed with.
            infos = self.get_publishers_info_by_topic(topic)
            offered_list = [qos_of_endpoint(i.qos_profile) for i in infos] or [
                offered_qos(reliable, latched)
            ]
            self._writer.add_topic(topic, msgtype, offered_list)
            fields = self._typestore.fielddefs[msgtype][1]
            self._has_header[topic] = (
                bool(fields) and fields[0][1][0] == 2 and fields[0][1][1] == "std_msgs/msg/Header"
            )
            self._received.setdefault(topic, 0)
        old = self._subs.get(topic)
        self._subs[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic: self._on_message(t, data), qos, raw=True
        )
        if old is not None:
            self.destroy_subscription(old)
        if offered is None:
            self._fallback_qos.add(topic)
        else:
            self._fallback_qos.discard(topic)

    def _in_scope(self, topic: str) -> bool:
        """Whether the whole-graph recording takes `topic`: a namespaced recorder keeps to its
        robot's topics (another robot, or a tool, on the same domain is not this robot's bag)."""
        ns = self.get_namespace()
        return ns == "/" or topic.startswith(ns + "/") or topic in GLOBAL_TOPICS

    def _discover(self) -> None:
        """Subscribe to new topics of the graph; fit the QoS of topics whose publishers appeared."""
        if self._closed:
            return
        for name, types in self.get_topic_names_and_types():
            if self._wanted is None:
                if name in self.exclude or is_hidden(name) or not self._in_scope(name):
                    continue
            elif name not in self._wanted:
                continue
            if name in self._subs:
                if (
                    name in self._fallback_qos
                    and self._received.get(name, 0) == 0
                    and self._publisher_qos(name) is not None
                ):
                    self._subscribe(name, self._writer.topic_types()[name])
                continue
            if name in self.skipped:
                continue
            want = self._wanted.get(name) if self._wanted is not None else None
            if want is not None and want not in types:
                continue  # subscribed at construction with the given type
            if self._wanted is None and not self.get_publishers_info_by_topic(name):
                continue  # no publisher yet: subscribe once its QoS can be recorded
            if len(types) != 1:
                self.skipped[name] = f"several types on one topic: {', '.join(types)}"
                self.get_logger().warning(f"not recording '{name}': {self.skipped[name]}")
                continue
            self._subscribe(name, types[0])

    # --- messages -----------------------------------------------------------------------------
    def _on_message(self, topic: str, data: bytes) -> None:
        if self._closed:
            return
        stamp = self.get_clock().now().nanoseconds
        if self.stamp_source == "header" and self._has_header.get(topic):
            stamp = header_stamp_ns(data) or stamp
        try:
            self._writer.write(topic, stamp, data)
        except Exception as exc:  # keep recording the other topics; report once per topic
            if topic not in self._write_errors:
                self._write_errors[topic] = str(exc)
                self.get_logger().error(f"cannot write a message of '{topic}': {exc}")
            return
        self._received[topic] += 1

    def status(self) -> Status:
        """ERROR once a message could not be written, WARN for a topic it cannot record."""
        values = {
            "topics": len(self._received),
            "messages": sum(self._received.values()),
            "not_recorded": ", ".join(sorted(self.skipped)),
            "write_errors": "; ".join(f"{t}: {e}" for t, e in sorted(self._write_errors.items())),
        }
        if self._closed:
            return Status(OK, "bag closed", values)
        if self._write_errors:
            return Status(ERROR, "messages could not be written", values)
        if self.skipped:
            return Status(WARN, "some topics are not recorded", values)
        return Status(OK, "recording", values)

    def counts(self) -> dict[str, int]:
        """Messages received and written, per recorded topic."""
        return dict(self._received)

    def recorded_topics(self) -> dict[str, str]:
        """Topic -> type of everything subscribed so far."""
        return self._writer.topic_types()

    def flush(self) -> None:
        """Put what was written on disk; a failure (a full disk) is reported once, not raised:
        what reached the file stays recoverable (`regrasp bag-info --recover`)."""
        if self._closed:
            return
        try:
            self._writer.flush()
        except Exception as exc:
            if "flush" not in self._write_errors:
                self._write_errors["flush"] = str(exc)
                self.get_logger().error(
                    f"cannot write the bag {self.bag_dir} to disk: {exc} (disk full?); what "
                    "reached the file is recoverable with `regrasp bag-info --recover`"
                )

    def close(self) -> None:
        """Stop recording and finish the bag (readable with any rosbag2 reader). Idempotent."""
        if self._closed:
            return
        self._closed = True
        for sub in self._subs.values():
            self.destroy_subscription(sub)
        self._subs.clear()
        total = sum(self._received.values())
        try:
            self._writer.close()
            text = f"bag {self.bag_dir} closed: {total} messages on {len(self._received)} topics"
        except Exception as exc:  # a full disk: the bag stays as far as it got, recoverable
            text = (
                f"bag {self.bag_dir} could not be closed ({exc}): {total} messages received; "
                "`regrasp bag-info --recover` rebuilds what reached the file"
            )
        if self.context.ok():
            self.get_logger().info(text)
        else:  # after Ctrl-C / SIGTERM the context is down and /rosout cannot take it
            print(f"[recorder] {text}", file=sys.stderr, flush=True)

    def destroy_node(self):
        self.close()
        return super().destroy_node()


def main(args=None) -> int:
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
