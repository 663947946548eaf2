"""Diagnostics of every node: diagnostic_msgs/DiagnosticArray on `/diagnostics`, once a second.

One helper for all nodes (instead of a copy per node), thin over rclpy:

    self.diagnostics = NodeDiagnostics(self)
    self.diagnostics.add("loop", self._diagnose)      # () -> Status
    ...
    self.diagnostics.publish()                        # at once, e.g. on a change of state

Each task is a function returning a `Status` (level, message, key/value pairs), named in the array
as "<node name>: <task>" (the convention of diagnostic_updater, which has no PyPI wheel). The topic
is absolute, as diagnostic_updater's is, so that one aggregator reads every robot of the host; in
a namespace the names carry it ("robot1/supervisor: loop": `qualified`). hardware_id names the
device: a hardware node gives its own (the servos' port and ids, the camera), the others report
the computer they run on (its host name). The period runs on the steady
clock: a node's health is reported in wall time, also while the simulation's clock stands still. A
task that raises is reported as ERROR with the exception, never taken down with the node.

`Status` and the levels are plain Python (unit-tested without ROS); NodeDiagnostics needs rclpy.
"""

from __future__ import annotations

import socket
from dataclasses import dataclass, field
from typing import Callable

from regrasp_common import topics

OK, WARN, ERROR, STALE = 0, 1, 2, 3  # diagnostic_msgs/DiagnosticStatus levels
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}
PERIOD_S = 1.0


@dataclass(frozen=True)
class Status:
    level: int = OK
    message: str = ""
    values: dict[str, object] = field(default_factory=dict)

    def __post_init__(self):
        if self.level not in LEVEL_NAMES:
            raise ValueError(f"diagnostic level {self.level!r} is not one of {sorted(LEVEL_NAMES)}")


def worst(*statuses: Status) -> int:
    """The highest level of several statuses (OK for none)."""
    return max((s.level for s in statuses), default=OK)


def value_text(v: object) -> str:
    """A diagnostic value as text: floats with 6 significant digits, the rest as str()."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def namespace_prefix(namespace: str) -> str:
    """'/robot1' -> 'robot1/', '/' or '' -> '': what a status name is prefixed with."""
    ns = namespace.strip("/")
    return f"{ns}/" if ns else ""


def qualified(node, name: str) -> str:
    """A status name as a node in its namespace publishes it (and a node of the same namespace
    looks for it): "robot1/<name>" under /robot1, `name` without a namespace."""
    return namespace_prefix(node.get_namespace()) + name


class NodeDiagnostics:
    """The node's diagnostics tasks, published together every `period_s` (steady clock)."""

    def __init__(self, node, period_s: float = PERIOD_S, hardware_id: str | None = None):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.clock import Clock, ClockType

        self.node = node
        self.hardware_id = hardware_id
        self._tasks: list[tuple[str | None, str, Callable[[], Status]]] = []
        self._Array = DiagnosticArray
        self.pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.timer = node.create_timer(
            period_s, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self.published = 0

    def qualified(self, name: str) -> str:
        """`name` as this node's namespace qualifies it (module function `qualified`)."""
        return qualified(self.node, name)

    def add(self, task: str, fn: Callable[[], Status], name: str | None = None) -> None:
        """A task reported as "<node>: <task>", or as `name` where others look for a fixed one."""
        self._tasks.append((name, task, fn))

    def statuses(self):
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        out = []
        name = self.node.get_name()
        hw = self.hardware_id or socket.gethostname()
        for fixed, task, fn in self._tasks:
            try:
                st = fn()
            except Exception as exc:  # a broken report must not take the node down
                st = Status(ERROR, f"diagnostics task failed: {type(exc).__name__}: {exc}")
            out.append(
                DiagnosticStatus(
                    level=bytes([st.level]),
                    name=qualified(self.node, fixed or f"{name}: {task}"),
                    message=st.message,
                    hardware_id=hw,
                    values=[
                        KeyValue(key=str(k), value=value_text(v)) for k, v in st.values.items()
                    ],
                )
            )
        return out

    def publish(self) -> None:
        if not self._tasks or not self.node.context.ok():
            return
        msg = self._Array(status=self.statuses())
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(msg)
        self.published += 1
