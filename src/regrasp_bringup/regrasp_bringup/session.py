"""One simulated regrasp with the whole graph in one process: the harness of the demo, the
end-to-end tests and the sweep on the simulator.

`RegraspSession` builds the graph (regrasp_bringup.graph), optionally a recorder, and a small
client node that resets the simulator, sends the Regrasp goal and watches ground truth and the
supervisor's status. Ground truth is read for evaluation only; no controller sees it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from regrasp_common import topics
from regrasp_common.config import ConfigError
from regrasp_common.goal import regrasp_succeeded
from regrasp_common.ros_env import ensure_ros_environment
from regrasp_common.stamps import stamp_seconds

# Wall time a reset request is given before it is sent again, s.
RESET_RETRY_S = 5.0
# Sim time the bar is watched after the result, to see that it stays held and at rest.
SETTLE_AFTER_RESULT_S = 0.5
# A bar slower than this relative to the jaws, in ground truth, counts as at rest (m/s).
SIM_REST_SPEED = 1e-3
# The topics of the loop the recorder must have before a run starts.
RECORDED_LOOP_TOPICS = (
    topics.CLOCK,
    topics.JOINT_STATES,
    topics.CAMERA_IMAGE,
    topics.CAMERA_INFO,
    topics.GROUND_TRUTH,
    topics.OBJECT_STATE,
    topics.GRIPPER_STATE,
    topics.GRIPPER_ACCEL_CMD,
    topics.NORMAL_FORCE_CMD,
    topics.SUPERVISOR_STATUS,
    topics.ARM_COMMANDS,
    topics.GRIPPER_COMMANDS,
    topics.GRIPPER_DRIVER_STATUS,
    topics.ROBOT_DESCRIPTION,
    topics.TF_STATIC,
    topics.TF,
    topics.DIAGNOSTICS,
)
# How the jaws are driven (launcher.HARDWARE_GRIPPERS): the simulator's own jaw input
# (gripper_controller/commands, the jaw joints' efforts in N), or through the Dynamixel driver on
# an emulated Protocol 2.0 bus (regrasp_hardware.emulated_gripper) whose motor currents drive the
# sim.
EMULATED_MAX_COMM_FAILURES = 10
# The emulated servos answer from a thread of a process that a loaded host deschedules for tens of
# ms at a time: they are given the longest status-packet latency the section allows.
EMULATED_PACKET_LATENCY = 0.1


def emulated_gripper_rig(config_path, context, namespace="", real_time: bool = False):
    """The Dynamixel driver on an emulated bus and the bridge that turns its currents into the
    simulator's jaw efforts (N)."""
    from rclpy.parameter import Parameter

    from regrasp_common.config import load_config, ros_params_file
    from regrasp_common.sections.hardware import Hardware
    from regrasp_hardware.emulated_gripper_rig import EmulatedGripperRig

    jaws = load_config(config_path, sections=("jaws",)).jaws
    # The servos' bus watchdog stays off (the section's default: a tripped watchdog opens the jaws;
    # docs/hardware.md). A loaded host pauses the lockstep simulation now and then: more failed
    # cycles in a row, and later answers, are tolerated than on hardware before the driver calls
    # the bus lost.
    emulated = {
        "max_comm_failures": EMULATED_MAX_COMM_FAILURES,
        "packet_latency": EMULATED_PACKET_LATENCY,
    }
    params = [Parameter("use_sim_time", value=not real_time)] + [
        Parameter(f"hardware.{k}", value=v) for k, v in emulated.items()
    ]
    return EmulatedGripperRig(
        context,
        hardware=Hardware(**emulated),
        jaws=jaws,
        cli_args=["--ros-args", "--params-file", str(ros_params_file(config_path))],
        parameter_overrides=params,
        namespace=namespace,
    )


@dataclass
class SessionResult:
    """What one regrasp did, from the action's result and the simulator's ground truth."""

    y0: float
    y_goal: float
    success: bool  # action result success and, in ground truth, within tolerance at rest
    action_success: bool
    reason: str
    y_final_tracked: float  # the supervisor's (tracker's) final y
    y_final: float  # ground truth
    error_m: float  # ground truth y_final - y_goal
    dropped: bool
    at_rest: bool
    sim_time_s: float  # sim time from goal to result
    wall_time_s: float  # wall time from goal to result
    # the simulator's stepped sim time over wall time from the reset to the end of the watch
    stepped_real_time_factor: float = math.nan
    phases: list[dict] = field(default_factory=list)
    faults: list[dict] = field(default_factory=list)  # injected: what, when (sim time), phase
    # the supervisor's last nu/m and mu/m estimates ({key: {value, sigma}}, None while unknown)
    estimate: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


# The simulator's diagnostics task (sim_node: diagnostics.add("simulation", ...)).
SIM_STATUS = "sim: simulation"


def status_estimate(status) -> dict:
    """The nu/m and mu/m estimates of a SupervisorStatus: {key: {value, sigma}}, None where
    unknown (NaN in the message) or without a status."""
    out = {}
    for key in ("nu_over_m", "mu_over_m"):
        v = getattr(status, key, math.nan) if status is not None else math.nan
        sd = getattr(status, f"{key}_sigma", math.nan) if status is not None else math.nan
        known = math.isfinite(v) and math.isfinite(sd)
        out[key] = {"value": float(v) if known else None, "sigma": float(sd) if known else None}
    return out


def stepped_real_time_factor(samples) -> float:
    """Sim time the simulator stepped over the wall time it took, from its diagnostics samples
    (wall time, stepped_s), oldest first: stepped_s, not the sim time of the stamps, which on the
    wall clock follow the system time and jump over the lag the simulator skips (they alone would
    always say 1). The wall time is the sample's stamp in real time, its arrival in lockstep.
    nan with fewer than two samples."""
    if len(samples) < 2:
        return math.nan
    (w0, s0), (w1, s1) = samples[0], samples[-1]
    return (s1 - s0) / (w1 - w0) if w1 > w0 else math.nan


class RegraspSession:
    def __init__(
        self,
        config_path: str | Path,
        arm: str | None = None,
        overrides: Mapping[str, Mapping[str, Any]] | None = None,
        executor: str = "events",
        domain_id: int | None = None,
        record_dir: str | Path | None = None,
        record_storage: str = "mcap",
        nodes=None,
        tolerance_m: float = 0.002,
        hardware_gripper: str = "none",
        inject=None,
        namespace: str = "",
        real_time: bool = False,
        wait_topics: tuple[str, ...] | None = None,
        remote_recorder: str | None = None,
    ):
        """`inject`: a regrasp_common.inject.Injection (or None). Its kills and bus faults are
        done here when the supervisor's status first shows their phase; the plant/sensor kinds must
        already be in the simulator's overrides (`Injection.sim_parameters`, as the demo does).
        real_time: the graph runs on the system clock (graph.real_time_parameters); the
        recorder and the client take it too. wait_topics: the topics the recorder must have before
        a run (default: the loop's when this session builds the graph, none with nodes=()).
        remote_recorder: the name of a recorder node that runs in another process (composed with
        the loop's nodes, launcher.LOOP_NODES) instead of one here: the session waits for its
        subscriptions to `wait_topics` the same way."""
        ensure_ros_environment()
        import rclpy
        from rclpy.action import ActionClient

        from regrasp_bringup.graph import build_graph
        from regrasp_bringup.launcher import HARDWARE_GRIPPERS
        from regrasp_interfaces.action import Regrasp
        from regrasp_interfaces.msg import BarGroundTruth, SupervisorStatus
        from regrasp_interfaces.srv import ResetSim

        if hardware_gripper not in HARDWARE_GRIPPERS:
            raise ConfigError(
                f"hardware gripper {hardware_gripper!r} is not one of "
                f"{', '.join(HARDWARE_GRIPPERS)}"
            )
        try:
            self.namespace = topics.check_namespace(namespace)
        except ValueError as exc:
            raise ConfigError(str(exc)) from exc
        ns = self.namespace or None  # Node(namespace=None): the root
        self._Regrasp, self._ResetSim = Regrasp, ResetSim
        self.tolerance_m = tolerance_m
        from regrasp_common.inject import Injection, check_for_run

        self.injection = inject if inject is not None else Injection()
        check_for_run(self.injection, hardware_gripper=hardware_gripper)
        self.injector = FaultInjector(self, self.injection)
        self.real_time = bool(real_time)
        self.context = rclpy.Context()
        if domain_id is None:
            rclpy.init(context=self.context)
        else:
            rclpy.init(context=self.context, domain_id=int(domain_id))
        self.recorder = None
        self.rig = None
        remaps = {}
        if hardware_gripper == "emulated":
            from regrasp_hardware.emulated_gripper import SIM_REMAP_RULE

            remaps = {"sim": [SIM_REMAP_RULE]}
        try:
            self.graph = build_graph(
                config_path,
                arm=arm,
                overrides=overrides,
                executor=executor,
                context=self.context,
                nodes=nodes,
                remaps=remaps,
                namespace=self.namespace,
                real_time=real_time,
            )
            if hardware_gripper == "emulated":
                self.rig = emulated_gripper_rig(
                    config_path, self.context, self.namespace, self.real_time
                )
                for n in self.rig.nodes:
                    self.graph.executor.add_node(n)
            if record_dir is not None:
                from regrasp_bringup.recorder_node import RecorderNode

                self.recorder = RecorderNode(
                    topics=None,
                    bag_dir=str(record_dir),
                    storage=record_storage,
                    context=self.context,
                    namespace=ns,
                    parameter_overrides=[
                        rclpy.parameter.Parameter("use_sim_time", value=not self.real_time)
                    ],
                )
                self.graph.executor.add_node(self.recorder)
            self.client = rclpy.create_node("regrasp_client", context=self.context, namespace=ns)
            self.graph.executor.add_node(self.client)
            later = [self.client, self.recorder, *(self.rig.nodes if self.rig is not None else [])]
            self.graph.share_clock(*(n for n in later if n is not None))
        except BaseException:
            rclpy.try_shutdown(context=self.context)
            raise
        self.ground_truth = None
        self.status = None
        self.driver_status = None
        self.left_jaws = False  # ground truth showed the bar out of the jaws since the last goal
        self.object_state = None
        self.phase_log: list[dict] = []
        self.client.create_subscription(BarGroundTruth, topics.GROUND_TRUTH, self._on_gt, 10)
        from regrasp_interfaces.msg import ObjectState

        self.client.create_subscription(ObjectState, topics.OBJECT_STATE, self._on_object_state, 10)
        self.client.create_subscription(
            SupervisorStatus, topics.SUPERVISOR_STATUS, self._on_status, 10
        )
        from regrasp_interfaces.msg import GripperDriverStatus

        self.client.create_subscription(
            GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS, self._on_driver_status, 10
        )
        from diagnostic_msgs.msg import DiagnosticArray

        from regrasp_common.diagnostics import namespace_prefix

        self._sim_status_name = namespace_prefix(self.namespace) + SIM_STATUS
        self.sim_samples: list[tuple[float, float]] = []  # stepped_real_time_factor's
        self.client.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, 10
        )
        self.reset_client = self.client.create_client(ResetSim, topics.SIM_RESET)
        self.action = ActionClient(self.client, Regrasp, topics.REGRASP_ACTION)
        self._closed = False
        if remote_recorder is not None:
            try:
                self._wait_for_remote_recorder(remote_recorder, wait_topics or ())
            except BaseException:
                self.close()
                raise
        if self.recorder is not None:
            if wait_topics is None:
                wait_topics = RECORDED_LOOP_TOPICS if nodes is None else ()
            try:
                self._wait_for_recorder(wait_topics)
            except BaseException:
                self.close()  # a graph that did not come up: nothing of ours stays in the domain
                raise

    def _wait_for_recorder(self, wait_topics, timeout_s: float = 20.0) -> None:
        """Before anything moves, the recorder subscribes to every topic of the graph's loop, so the
        bag holds all that was sent (a topic discovered late would miss its first messages)."""
        wanted = {topics.resolve(t, self.namespace) for t in wait_topics}
        if self.real_time:  # on the system clock nobody publishes /clock
            wanted.discard(topics.resolve(topics.CLOCK, self.namespace))
        if not self.spin_until(lambda: wanted <= set(self.recorder.recorded_topics()), timeout_s):
            missing = sorted(wanted - set(self.recorder.recorded_topics()))
            raise RuntimeError(
                f"the recorder did not find the topics {missing} within {timeout_s} s"
            )

    def _wait_for_remote_recorder(self, name: str, wait_topics, timeout_s: float = 20.0) -> None:
        """As `_wait_for_recorder`, for a recorder node of another process: from the graph's
        record of its subscriptions."""
        wanted = {topics.resolve(t, self.namespace) for t in wait_topics}
        if self.real_time:
            wanted.discard(topics.resolve(topics.CLOCK, self.namespace))
        ns = self.namespace or "/"
        seen: set[str] = set()

        def subscribed() -> bool:
            try:
                found = self.client.get_subscriber_names_and_types_by_node(name, ns)
            except Exception:  # not discovered yet
                return False
            seen.clear()
            seen.update(t for t, _ in found)
            return wanted <= seen

        if not self.spin_until(subscribed, timeout_s):
            raise RuntimeError(
                f"the recorder did not find the topics {sorted(wanted - seen)} within {timeout_s} s"
            )

    # -- observation ------------------------------------------------------------------------
    def _on_gt(self, msg) -> None:
        self.ground_truth = msg
        if not msg.in_jaws:
            self.left_jaws = True

    def _on_diagnostics(self, msg) -> None:
        for st in msg.status:
            if st.name == self._sim_status_name:
                kv = {v.key: v.value for v in st.values}
                # On the wall clock the stamp is the system time at which the simulator said it:
                # an observer starved by the graph (a normal-priority process beside SCHED_FIFO
                # ones) takes the samples in a burst, and their arrival times would shrink the
                # wall time. In lockstep the stamps are sim time: there, the arrival.
                wall = stamp_seconds(msg.header.stamp) if self.real_time else time.monotonic()
                try:
                    sample = (wall, float(kv["stepped_s"]))
                except (KeyError, ValueError):
                    return
                self.sim_samples.append(sample)

    def _on_driver_status(self, msg) -> None:
        self.driver_status = msg

    def _on_object_state(self, msg) -> None:
        self.object_state = msg

    def _on_status(self, msg) -> None:
        self.status = msg
        self.injector.on_phase(msg.phase_name)
        t = stamp_seconds(msg.header.stamp)
        if not self.phase_log or self.phase_log[-1]["name"] != msg.phase_name:
            if self.phase_log:
                self.phase_log[-1]["end_s"] = t
            self.phase_log.append(
                {"name": msg.phase_name, "start_s": t, "end_s": math.nan, "reason": msg.reason}
            )

    def sim_time(self) -> float:
        gt = self.ground_truth
        return math.nan if gt is None else stamp_seconds(gt.header.stamp)

    def spin_until(self, predicate, timeout_s: float) -> bool:
        def due_then(predicate=predicate):
            self.injector.apply_due()  # between spins: never inside another node's callback
            return predicate()

        return self.graph.spin_until(due_then, timeout_s)

    @property
    def spent(self) -> bool:
        """True once an injected fault broke the graph: the next run needs a fresh session."""
        return bool(self.injector.done)

    def spin_sim(self, seconds: float, timeout_s: float = 60.0) -> None:
        """Spin until `seconds` of sim time have passed."""
        start = self.sim_time()
        if math.isnan(start):
            self.spin_until(lambda: self.ground_truth is not None, timeout_s)
            start = self.sim_time()
        self.spin_until(lambda: self.sim_time() >= start + seconds, timeout_s)

    # -- commands ---------------------------------------------------------------------------
    def reset(self, y0: float, timeout_s: float = 30.0) -> None:
        if not self.spin_until(self.reset_client.service_is_ready, timeout_s):
            raise RuntimeError("the simulator's reset service did not come up")
        # A request sent just as the service became ready can be lost while the reply's reader is
        # still being matched (Fast DDS, seen on a loaded host): ask again; a reset is idempotent.
        end = time.monotonic() + timeout_s
        while True:
            fut = self.reset_client.call_async(self._ResetSim.Request(y=float(y0)))
            wait = min(RESET_RETRY_S, max(end - time.monotonic(), 0.0))
            if self.spin_until(fut.done, wait):
                break
            self.reset_client.remove_pending_request(fut)
            if time.monotonic() >= end:
                raise RuntimeError(f"the simulator's reset did not answer within {timeout_s} s")
        res = fut.result()
        if not res.success:
            raise ConfigError(f"simulator reset refused: {res.message}")
        self.phase_log.clear()

    def wait_tracking(self, timeout_s: float = 30.0) -> None:
        """Until the tracker gives a valid object state of an image taken after the reset (a
        regrasp refuses to start from none), or `timeout_s` of wall time (then the goal aborts and
        says so)."""
        t_reset = self.sim_time()
        self.spin_until(
            lambda: (
                self.object_state is not None
                and self.object_state.valid
                and stamp_seconds(self.object_state.header.stamp) >= t_reset
            ),
            timeout_s,
        )

    def send_goal(self, y_goal: float, offset: float = -1.0, timeout_s: float = 30.0):
        """Send the Regrasp goal; returns the result future."""
        if not self.spin_until(self.action.server_is_ready, timeout_s):
            raise RuntimeError("the supervisor's Regrasp action server did not come up")
        gf = self.action.send_goal_async(
            self._Regrasp.Goal(y_goal=float(y_goal), offset=float(offset))
        )
        if not self.spin_until(gf.done, timeout_s):
            raise RuntimeError("the Regrasp goal was not answered")
        self.goal_handle = gf.result()
        if not self.goal_handle.accepted:
            raise RuntimeError("the Regrasp goal was rejected")
        return self.goal_handle.get_result_async()

    def regrasp(
        self,
        y0: float,
        y_goal: float,
        offset: float = -1.0,
        timeout_s: float = 300.0,
        settle_s: float = SETTLE_AFTER_RESULT_S,
        budget=None,
        idle_s: float = 0.0,
    ) -> SessionResult:
        """Reset to y0, regrasp to y_goal, watch the bar `settle_s` more, and judge it on ground
        truth. `budget` (a cpu_budget.CpuBudget): marked around `idle_s` of wall time with the bar
        held before the goal (idle_start, idle_end) and from the goal to the result (goal,
        result)."""
        self.reset(y0)
        first_sample = len(self.sim_samples)  # the real-time factor from here to the end
        self.spin_sim(0.02)
        self.wait_tracking()
        if budget is not None:
            budget.mark("idle_start")
            self.spin_until(lambda: False, idle_s)
            budget.mark("idle_end")
            budget.mark("goal")
        wall0 = time.monotonic()
        t0 = self.sim_time()
        self.injector.arm()
        self.left_jaws = False
        rf = self.send_goal(y_goal, offset)
        no_server = self.injector.no_result_after_s
        if not self.spin_until(lambda: rf.done() or self.injector.server_gone(), timeout_s):
            self.goal_handle.cancel_goal_async()
            self.spin_sim(0.1)
            raise TimeoutError(f"no Regrasp result within {timeout_s} s of wall time")
        if rf.done():
            result = rf.result().result
        else:  # the supervisor was killed: nobody will answer; watch what the others do
            self.spin_sim(no_server)
            result = self._Regrasp.Result(
                y_final=math.nan,
                error=math.nan,
                success=False,
                reason=self.injector.orphan_reason(),
            )
        t1 = self.sim_time()
        wall = time.monotonic() - wall0  # goal to result, as t1 - t0
        if budget is not None:
            budget.mark("result")
        self.spin_sim(settle_s)
        gt = self.ground_truth
        dropped = not gt.in_jaws or self.left_jaws
        at_rest = abs(gt.y_dot) <= SIM_REST_SPEED
        error = gt.y - y_goal
        ok = regrasp_succeeded(
            error,
            self.tolerance_m,
            dropped=dropped,
            at_rest=at_rest,
            controller_success=bool(result.success),
        )
        reason = result.reason
        if self.injector.done:
            reason = f"{reason} [injected: {self.injector.summary()}]"
        if result.success and not ok:
            reason = (
                f"ground truth: y = {gt.y:.4f} m, error {error * 1e3:+.2f} mm, "
                f"{'dropped' if dropped else 'held'}, {'at rest' if at_rest else 'moving'}"
            )
        if self.phase_log:
            self.phase_log[-1]["end_s"] = self.sim_time()
        return SessionResult(
            y0=y0,
            y_goal=y_goal,
            success=ok,
            action_success=bool(result.success),
            reason=reason,
            y_final_tracked=result.y_final,
            y_final=gt.y,
            error_m=error,
            dropped=dropped,
            at_rest=at_rest,
            sim_time_s=t1 - t0,
            wall_time_s=wall,
            stepped_real_time_factor=stepped_real_time_factor(self.sim_samples[first_sample:]),
            phases=[dict(p) for p in self.phase_log],
            faults=[dict(e) for e in self.injector.events],
            estimate=status_estimate(self.status),
        )

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        import rclpy

        if self.recorder is not None:
            self.recorder.close()
        self.injector.close()
        if self.rig is not None:
            for n in self.rig.nodes:
                self.graph.executor.remove_node(n)
            self.rig.close()
        own = [n for n in (self.recorder, self.client) if n is not None]
        for n in own:
            self.graph.executor.remove_node(n)
        self.graph.shutdown()
        # Destroyed before the context goes: a node left alive keeps its publishers and
        # subscriptions in the domain's discovery for as long as the process runs (and rclpy's
        # destroy_node leaves actions be).
        self.action.destroy()
        for n in own:
            n.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> "RegraspSession":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# Sim time the bar is watched after the supervisor was killed (no result will come), s.
NO_SUPERVISOR_WATCH_S = 1.0


class FaultInjector:
    """Does a run's injected kills and bus faults (regrasp_common.inject) on an in-process graph.

    A fault is due when the supervisor's status first shows its phase after `arm()` (the goal);
    it is done between two spins of the executor (never inside a callback): a kill removes the node
    from the executor and destroys it, as a crash would; a bus fault makes the emulated bus silent
    or takes its pseudo-terminal away. `events` lists what was done, with the sim time and phase.
    """

    no_result_after_s = NO_SUPERVISOR_WATCH_S

    def __init__(self, session: "RegraspSession", injection):
        self.session = session
        self.injection = injection
        self.armed = False
        self.pending: list = []
        self.due: list = []
        self.done: list = []
        self.events: list[dict] = []

    def arm(self) -> None:
        if self.armed:
            return
        self.armed = True
        self.pending = list(self.injection.kills) + (
            [self.injection.bus] if self.injection.bus is not None else []
        )

    def on_phase(self, phase: str) -> None:
        if not self.armed:
            return
        for f in list(self.pending):
            if f.phase == phase:
                self.pending.remove(f)
                self.due.append((f, phase))

    def apply_due(self) -> None:
        while self.due:
            fault, phase = self.due.pop(0)
            from regrasp_common.inject import Kill

            if isinstance(fault, Kill):
                self._kill(fault.node)
            else:
                self._bus(fault.mode)
            self.done.append(fault)
            self.events.append(
                {"fault": str(fault), "phase": phase, "sim_time_s": self.session.sim_time()}
            )

    def _kill(self, name: str) -> None:
        graph = self.session.graph
        node = graph.nodes.pop(name, None)
        if node is None:
            return
        graph.executor.remove_node(node)
        # rclpy's EventsExecutor still runs events it queued for a removed node: let them run out.
        for _ in range(5):
            graph.spin_once(0.001)
        close = getattr(node, "close", None)
        if callable(close):
            close()
        node.destroy_node()

    def _bus(self, mode: str) -> None:
        rig = self.session.rig
        if rig is None:
            raise ConfigError(f"bus={mode}: no emulated gripper bus in this session")
        if mode == "silent":
            rig.emulated.bus.go_silent()
        else:
            rig.emulated.bus.vanish()

    def server_gone(self) -> bool:
        return any(getattr(f, "node", "") == "supervisor" for f in self.done)

    def orphan_reason(self) -> str:
        d = self.session.driver_status
        held = (
            "no gripper driver status"
            if d is None
            else f"the gripper driver {'holds' if d.holding_on_silence else 'sends'} "
            f"{d.applied_force:.2f} N"
            + (" on the supervisor's silence" if d.holding_on_silence else "")
        )
        return f"the supervisor died: no Regrasp result; {held}"

    def summary(self) -> str:
        return ", ".join(f"{e['fault']} at {e['sim_time_s']:.3f} s" for e in self.events)

    def close(self) -> None:
        self.pending.clear()
        self.due.clear()
