"""Fault injection on the in-process graph: start a regrasp, break something at a chosen phase, and
check that the bar ends in a safe hold (see docs/faults.md).

`FaultRig` wraps regrasp_bringup.session.RegraspSession: it records every normal force command, the
supervisor's status and ground truth with sim time, can kill a node (remove it from the executor
and destroy it, as a crash would) and bring a fresh one back for the next test, and judges the end
state with `safe_hold_report`. Nothing here reads ground truth into the controllers: it is only
watched.
"""

from __future__ import annotations

import copy
import math
import os
import re
from dataclasses import dataclass, field

from regrasp_common import topics

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_CONFIG = os.path.join(REPO, "config", "sim_paper.yaml")
# The paper's case (Section 5): the bar from y0 = 0.05 m to y_d = 0.2 m.
Y0, Y_GOAL = 0.05, 0.2
# Sim time the bar must stay in the jaws after the fault was handled (the issue: at least 0.5 s).
HELD_FOR_S = 0.5
# Gripper speed (ground truth, m/s) that counts as "the arm stopped".
ARM_STOPPED_SPEED = 0.01
# Wall-time bound on one phase of a regrasp (a loaded 2-core machine runs the graph at ~0.5x real
# time).
PHASE_TIMEOUT_S = 60.0
# The state machine's reason when tracking is lost (invalid or stale object states) too long.
STALE = r"object state invalid or stale for .* > supervision\.tracking_timeout"


def stamp_s(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


@dataclass
class Sample:
    t: float
    value: object


@dataclass
class HoldReport:
    """What happened after a fault, judged from what the rig recorded."""

    result_success: bool
    reason: str
    phase: str
    t_abort: float
    min_force_after_abort: float  # N, smallest normal force commanded after the abort
    held_from: float  # sim time from which ground truth was watched
    held_until: float  # last ground truth sample
    in_jaws_throughout: bool
    gripper_speed_end: float  # |ground truth gripper velocity| at the end, m/s
    bar_speed_end: float  # |ground truth y_dot| at the end, m/s
    notes: list[str] = field(default_factory=list)


class FaultRig:
    def __init__(self, overrides=None, executor: str = "events", config: str = SIM_CONFIG):
        from regrasp_bringup.session import RegraspSession
        from regrasp_control.core.friction import no_slip_normal_force
        from regrasp_interfaces.msg import GripperDriverStatus, NormalForceCommand

        self.config = config
        self.overrides = overrides
        self.s = RegraspSession(config, overrides=overrides, executor=executor)
        sup = self.s.graph.nodes["supervisor"]
        p = sup.controller.p
        # The holding force of a bar at rest: the static no-slip force (9) with the safety factor.
        self.holding_force = no_slip_normal_force(p.mass, 0.0, p.mu, max(p.hold_safety_factor, 1.0))
        self.params = p
        self._pubs: dict = {}
        self.forces: list[Sample] = []
        self.driver: list[Sample] = []
        self.truth: list[Sample] = []
        self.s.client.create_subscription(
            NormalForceCommand, topics.NORMAL_FORCE_CMD, self._on_force, 100
        )
        self.s.client.create_subscription(
            GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS, self._on_driver, 100
        )
        from regrasp_interfaces.msg import BarGroundTruth

        self.s.client.create_subscription(BarGroundTruth, topics.GROUND_TRUTH, self._on_truth, 100)

    # -- recording -----------------------------------------------------------------------------
    def _on_force(self, msg) -> None:
        self.forces.append(Sample(stamp_s(msg.header.stamp), msg.normal_force))

    def _on_driver(self, msg) -> None:
        self.driver.append(Sample(self.sim_time(), msg))

    def _on_truth(self, msg) -> None:
        self.truth.append(Sample(stamp_s(msg.header.stamp), msg))

    def sim_time(self) -> float:
        return self.s.sim_time()

    @property
    def phase(self) -> str:
        st = self.s.status
        return "" if st is None else st.phase_name

    # -- driving -------------------------------------------------------------------------------
    def start(self, y0: float = Y0, y_goal: float = Y_GOAL):
        """Reset the bar to y0 and send the goal; returns the result future."""
        self.s.reset(y0)
        self.s.spin_sim(0.02)
        self.forces.clear()
        self.driver.clear()
        self.truth.clear()
        rf = self.s.send_goal(y_goal)
        # The status of the last test's end (abort) lingers until the supervisor takes the new goal.
        assert self.s.spin_until(
            lambda: self.phase not in ("abort", "done") or rf.done(), PHASE_TIMEOUT_S
        )
        return rf

    def spin_to_phase(self, name: str, timeout_s: float = PHASE_TIMEOUT_S) -> float:
        """Spin until the supervisor reports this phase; returns the sim time it was seen."""
        ok = self.s.spin_until(lambda: self.phase in (name, "abort", "done"), timeout_s)
        assert ok and self.phase == name, f"never reached phase {name!r} (now {self.phase!r})"
        return self.sim_time()

    def spin_sim(self, seconds: float) -> None:
        self.s.spin_sim(seconds, timeout_s=PHASE_TIMEOUT_S)

    def result(self, future, timeout_s: float = PHASE_TIMEOUT_S):
        assert self.s.spin_until(future.done, timeout_s), "no Regrasp result"
        return future.result().result

    def publisher(self, msg_type, topic: str):
        """A publisher of the client's for injecting messages (kept for the rig's life: destroying
        one while the executor spins is not safe in this rclpy)."""
        key = (msg_type, topic)
        if key not in self._pubs:
            self._pubs[key] = self.s.client.create_publisher(msg_type, topic, 10)
        return self._pubs[key]

    def node(self, name: str):
        return self.s.graph.nodes[name]

    def kill(self, name: str) -> None:
        """A crash of one node: it leaves the executor and is destroyed (its publishers go with
        it)."""
        node = self.s.graph.nodes.pop(name)
        self.s.graph.executor.remove_node(node)
        # rclpy's EventsExecutor still runs events it queued for a removed node: let them run out
        # before the node is destroyed (its "last words"), else they hit destroyed handles.
        for _ in range(5):
            self.s.graph.executor.spin_once(timeout_sec=0.001)
        close = getattr(node, "close", None)
        if callable(close):
            close()
        node.destroy_node()

    def revive(self, name: str) -> None:
        """A fresh node in place of a killed one, built as regrasp_bringup.graph builds it."""
        from rclpy.parameter import Parameter

        from regrasp_bringup.graph import arm_of, load_class, node_parameters, spec_of

        if name in self.s.graph.nodes:
            return
        spec = spec_of(name)
        arm = arm_of(self.config, None)
        params = [
            Parameter(k, value=v) for k, v in node_parameters(name, arm, self.overrides).items()
        ]
        node = load_class(spec)(
            context=self.s.context,
            cli_args=["--ros-args", "--params-file", self.config],
            parameter_overrides=params,
        )
        self.s.graph.nodes[name] = node
        self.s.graph.executor.add_node(node)

    def settle_idle(self) -> None:
        """Between tests: the graph whole again and the supervisor idle (holding)."""
        for name in ("tracker", "arm_motion"):
            self.revive(name)
        self.spin_sim(0.05)

    # -- judging -------------------------------------------------------------------------------
    def watch_hold(self, result, held_for: float = HELD_FOR_S) -> HoldReport:
        """After the result: watch `held_for` s of sim time more and report the hold."""
        st = self.s.status
        t_abort = self._abort_time()
        self.spin_sim(held_for)
        after = [f.value for f in self.forces if f.t >= t_abort]
        low = [
            f"{f.t:.3f}:{f.value:.3f}"
            for f in self.forces
            if f.t >= t_abort and f.value < self.holding_force
        ]
        notes = [
            " ".join(f"{e['name']}@{e['start_s']:.3f}" for e in self.s.phase_log),
            "low: " + " ".join(low[:10]),
        ]
        truth = [g for g in self.truth if g.t >= t_abort]
        gt = self.truth[-1].value
        return HoldReport(
            result_success=bool(result.success),
            reason=result.reason,
            phase=self.phase if st else "",
            t_abort=t_abort,
            min_force_after_abort=min(after) if after else math.nan,
            held_from=truth[0].t if truth else math.nan,
            held_until=truth[-1].t if truth else math.nan,
            in_jaws_throughout=bool(truth) and all(g.value.in_jaws for g in truth),
            gripper_speed_end=abs(gt.gripper_velocity),
            bar_speed_end=abs(gt.y_dot),
            notes=notes,
        )

    def _abort_time(self) -> float:
        for entry in reversed(self.s.phase_log):
            if entry["name"] == "abort":
                return entry["start_s"]
        return self.sim_time()


def last_object_state(rig: FaultRig):
    """A copy of the newest object state the supervisor has (a copy: injections must not edit
    it)."""
    return copy.deepcopy(rig.s.graph.nodes["supervisor"].object_states.newest)


def assert_safe_hold(
    rig: FaultRig, report: HoldReport, reason_pattern: str, held_for: float = HELD_FOR_S
) -> None:
    """The issue's safe hold: the goal failed naming the fault, the supervisor aborted, the jaws
    clamp with at least the holding force, the arm stopped, and the bar stayed in the jaws for
    held_for s."""
    assert not report.result_success, f"the regrasp succeeded despite the fault: {report.reason}"
    assert re.search(reason_pattern, report.reason), (
        f"reason {report.reason!r} does not name the fault ({reason_pattern!r})"
    )
    assert report.phase == "abort", f"supervisor phase {report.phase!r}, expected abort"
    assert report.min_force_after_abort >= rig.holding_force - 1e-9, (
        f"f_N fell to {report.min_force_after_abort:.3f} N after the abort < holding force "
        f"{rig.holding_force:.3f} N; {report.notes}"
    )
    assert report.held_until - report.held_from >= held_for - 2e-3, (
        f"bar watched only {report.held_until - report.held_from:.3f} s of sim time after the abort"
    )
    assert report.in_jaws_throughout, "ground truth: the bar left the jaws after the fault"
    assert report.gripper_speed_end <= ARM_STOPPED_SPEED, (
        f"the arm still moves at {report.gripper_speed_end:.4f} m/s after the hold"
    )


def inject_object_state(rig: FaultRig, make, phase: str) -> HoldReport:
    """Start a regrasp, and at `phase` publish `make(last object state)` as the tracker would;
    the hold that follows, judged."""
    from regrasp_interfaces.msg import ObjectState

    pub = rig.publisher(ObjectState, topics.OBJECT_STATE)
    rf = rig.start()
    rig.spin_to_phase(phase)
    rig.spin_sim(0.01)
    pub.publish(make(last_object_state(rig)))
    return rig.watch_hold(rig.result(rf))
