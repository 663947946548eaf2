"""Time stamps: builtin_interfaces/Time to and from seconds and nanoseconds, a node's clock."""

from __future__ import annotations

import math
import time

from builtin_interfaces.msg import Time

_NS = 1_000_000_000


def stamp_seconds(stamp) -> float:
    """A builtin_interfaces/Time as seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_nanoseconds(stamp) -> int:
    """A builtin_interfaces/Time (or a bag's deserialised one) as integer nanoseconds."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def stamp_from_nanoseconds(ns: int) -> Time:
    """A Time message of `ns` nanoseconds (>= 0)."""
    return Time(sec=ns // _NS, nanosec=ns % _NS)


def stamp_from_seconds(t: float) -> Time:
    """A Time message of `t` seconds (>= 0), to the nearest nanosecond."""
    sec = math.floor(t)
    return Time(sec=int(sec), nanosec=min(int(round((t - sec) * 1e9)), _NS - 1))


def wall_stamp() -> Time:
    """The system clock (the same on every process of the host) as a Time message."""
    return stamp_from_nanoseconds(time.time_ns())


def now_seconds(node) -> float:
    """The node's clock (sim time where use_sim_time is set) in seconds."""
    return node.get_clock().now().nanoseconds * 1e-9
