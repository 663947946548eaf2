"""`regrasp replay BAG [--topics ...] [--rate X] [--loop] [--clock auto|generate|none]`.

Publishes a bag's messages as their recorded bytes, at their recorded times scaled by --rate, so
the tracker or the supervisor can run on a recorded run. /clock: with `auto` (default) the bag's
own /clock is republished when it has one (the simulator's time, recorded), else /clock is
generated from the bag's timestamps; `generate` always generates it; `none` publishes no clock.
Nodes that should follow the replayed time run with use_sim_time:=true.

ReplayNode is the publishing node (a steady-clock timer publishes what is due), usable in-process
next to other nodes; `run` spins it until the bag is done (or forever with --loop).
"""

from __future__ import annotations

import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from regrasp_bringup.bags import BagError, open_bag
from regrasp_bringup.bags.playback import CLOCK_MODES, CLOCK_TOPIC, PlaybackSchedule, clock_plan
from regrasp_bringup.recorder_node import message_class

NODE_NAME = "replay"
PUBLISH_DEPTH = 100  # reliable publishers: a slow reader gets time to take bursts
TICK_S = 0.001  # how often the timer looks for due messages (steady clock)
CLOCK_PERIOD_S = 0.01  # generated /clock at least this often (bag time), between messages
# Bounds of the arguments (issue #28): a thousand times real time, an hour's wait.
MAX_RATE = 1000.0
MAX_WAIT_S = 3600.0


class ReplayNode(Node):
    """Publishes `bag`'s messages (only `topics` if given) with their timing scaled by `rate`."""

    def __init__(
        self,
        bag: str | Path,
        topics: list[str] | None = None,
        rate: float = 1.0,
        loop: bool = False,
        clock: str = "auto",
        start_delay_s: float = 0.0,
        node_name: str = NODE_NAME,
        **node_kwargs,
    ):
        super().__init__(node_name, **node_kwargs)
        if not (rate > 0):
            raise BagError(f"replay of '{bag}': --rate {rate} must be positive")
        if clock not in CLOCK_MODES:
            raise BagError(
                f"replay of '{bag}': --clock '{clock}' is not one of {', '.join(CLOCK_MODES)}"
            )
        self.bag_path = Path(bag)
        self._bag = open_bag(self.bag_path)
        infos = self._bag.topics
        if topics:
            missing = [t for t in topics if t not in infos]
            if missing:
                self._bag.close()
                raise BagError(
                    f"bag '{self.bag_path}' has no topic {', '.join(missing)}; it has "
                    f"{', '.join(sorted(infos))}"
                )
        selected = [t for t in (topics or infos) if t != CLOCK_TOPIC]
        self._replay_clock, self._generate_clock = clock_plan(clock, CLOCK_TOPIC in infos)
        if self._replay_clock:
            selected.append(CLOCK_TOPIC)
        self.topics = selected
        self.rate, self.loop = rate, loop
        self._pubs = {}
        for t in selected:
            info = infos[t]
            # The recorded publishers' QoS (rosbag2 play's rule): reliable when every recorded
            # publisher was (or the bag does not say), else best effort; latched when all were.
            best_effort = info.reliable is False
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=PUBLISH_DEPTH,
                reliability=ReliabilityPolicy.BEST_EFFORT
                if best_effort
                else ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL
                if info.transient_local
                else DurabilityPolicy.VOLATILE,
            )
            self._pubs[t] = self.create_publisher(message_class(info.msgtype), t, qos)
        self._clock_pub = None
        if self._generate_clock:
            from rosgraph_msgs.msg import Clock as ClockMsg

            self._clock_msg = ClockMsg
            self._clock_pub = self.create_publisher(ClockMsg, CLOCK_TOPIC, 10)
        self.published = {t: 0 for t in selected}
        self.passes = 0
        self.finished = not selected and not self._generate_clock
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._start_after = time.monotonic() + start_delay_s
        self._iter = None
        self._pending = None
        self._schedule = None
        self._last_clock_ns = -1
        self._timer = self.create_timer(TICK_S, self.step, clock=self._steady)
        self.get_logger().info(
            f"replaying {self.bag_path}: {len(selected)} topics, "
            f"{self._bag.duration_s:.3f} s at rate {rate}"
            f"{', loop' if loop else ''}, clock {clock}"
        )

    def _begin_pass(self, now: float) -> None:
        self._iter = self._bag.messages(self.topics)
        self._pending = next(self._iter, None)
        start = self._pending.timestamp_ns if self._pending else self._bag.start_ns
        self._schedule = PlaybackSchedule(start, now, self.rate)
        self._last_clock_ns = -1

    def _publish_clock(self, bag_ns: int) -> None:
        if self._clock_pub is None or bag_ns <= self._last_clock_ns:
            return
        m = self._clock_msg()
        m.clock.sec, m.clock.nanosec = bag_ns // 1_000_000_000, bag_ns % 1_000_000_000
        self._clock_pub.publish(m)
        self._last_clock_ns = bag_ns

    def step(self) -> None:
        """Publish every message that is due now (called by the timer)."""
        now = time.monotonic()
        if self.finished or now < self._start_after:
            return
        if self._iter is None:
            self._begin_pass(now)
        while self._pending is not None and self._schedule.due_s(self._pending.timestamp_ns) <= now:
            msg = self._pending
            self._publish_clock(msg.timestamp_ns)
            self._pubs[msg.topic].publish(msg.data)
            self.published[msg.topic] += 1
            self._pending = next(self._iter, None)
        if self._pending is not None:
            reached = self._schedule.bag_time_ns(now)
            if reached - self._last_clock_ns >= CLOCK_PERIOD_S * 1e9:
                self._publish_clock(min(reached, self._pending.timestamp_ns))
            return
        self.passes += 1
        if self.loop:
            self._iter = None
        else:
            self.finished = True
            self.get_logger().info(f"replay done: {sum(self.published.values())} messages")

    def close(self) -> None:
        if self._bag is not None:
            self._bag.close()
            self._bag = None

    def destroy_node(self):
        self.close()
        return super().destroy_node()


def add_arguments(parser) -> None:
    parser.add_argument("bag", help="bag directory (or a bare .mcap / .db3 file)")
    parser.add_argument(
        "--topics", nargs="+", metavar="TOPIC", help="only these topics (default: all)"
    )
    parser.add_argument("--rate", type=float, default=1.0, help="time scale: 2 plays twice as fast")
    parser.add_argument("--loop", action="store_true", help="start over at the end, until Ctrl-C")
    parser.add_argument(
        "--clock",
        choices=CLOCK_MODES,
        default="auto",
        help="/clock: the bag's own (auto, if recorded) or generated from bag time, or none",
    )
    parser.add_argument(
        "--wait-subscribers",
        type=float,
        default=0.0,
        metavar="S",
        help="wait up to S seconds for a subscriber before starting",
    )


def run(args) -> int:
    from regrasp_common.ros_env import ensure_ros_environment

    ensure_ros_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    if not (0 < args.rate <= MAX_RATE):
        raise BagError(f"replay of '{args.bag}': --rate {args.rate} must be in (0, {MAX_RATE:g}]")
    if not (0 <= args.wait_subscribers <= MAX_WAIT_S):
        raise BagError(
            f"replay of '{args.bag}': --wait-subscribers {args.wait_subscribers} must be in "
            f"[0, {MAX_WAIT_S:g}] s"
        )
    from regrasp_bringup.bags.reader import check_readable

    check_readable(args.bag)  # damage anywhere: exit 2 before anything is published
    rclpy.init()
    node = None
    try:
        node = ReplayNode(
            args.bag,
            topics=args.topics,
            rate=args.rate,
            loop=args.loop,
            clock=args.clock,
            start_delay_s=1e9 if args.wait_subscribers > 0 else 0.0,
        )
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        if args.wait_subscribers > 0:
            end = time.monotonic() + args.wait_subscribers
            while time.monotonic() < end and not any(
                p.get_subscription_count() for p in node._pubs.values()
            ):
                ex.spin_once(timeout_sec=0.05)
            node._start_after = time.monotonic()
        while rclpy.ok() and not node.finished:
            ex.spin_once(timeout_sec=0.05)
        print(f"replayed {sum(node.published.values())} messages of {args.bag}")
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
