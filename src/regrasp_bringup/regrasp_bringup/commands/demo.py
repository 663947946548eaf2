"""`regrasp demo`: a full simulated regrasp with every node in the loop, recorded and reported.

Resets the simulator with the bar at y0 in the jaws, sends the Regrasp goal y_d to the supervisor,
waits for the result, watches the bar a little longer, and writes into DIR:
  summary.json   y0, y_goal, y_final (ground truth), error_m, success, dropped, regrasp_time_s,
                 max_normal_force_n, the phases with start and end, and how the run went
  plots/         y tracked against ground truth, energy, gripper acceleration, normal force
  frames.png     a strip of camera frames, one per phase (like the paper's Figs. 3 and 10)
  bag/           the rosbag2 bag of every topic (MCAP), unless --no-record
  logs/          with --real-time: one log file per node process
With --real-time the simulator free-runs at real-time factor 1 on the system clock and every node
runs in its own process (EventsExecutor), as on a robot; this process is the action client, the
observer and the recorder. summary.json's `timing` says whether the graph kept its deadlines.
A previous DIR is moved to DIR.prev.N first (regrasp_bringup.outdir: the one output contract of
every command), so a run never overwrites or deletes another's files; a DIR that is not a regrasp
output is refused, and nothing is moved or written before every input was checked.
`--inject KIND=VALUE` (repeatable) injects faults (regrasp_common.inject, docs/faults.md).
Exit status: 0 the regrasp succeeded, 1 it ran and failed, 2 bad input.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

from regrasp_bringup.launcher import DEFAULT_REAL_TIME_LAYOUT, LAYOUTS
from regrasp_bringup.outdir import OUTPUT_MARKER, check_out_dir, prepare_out_dir  # noqa: F401
from regrasp_bringup.rates import REAL_TIME_CONTROL_RATE_HZ, add_rate_overrides, run_rate
from regrasp_common.config import ConfigError, load_config, with_overrides
from regrasp_common.inject import KINDS, check_for_run, parse_injections
from regrasp_common.node_main import set_nice, set_rt_priority
from regrasp_common.variants import VARIANTS

REPO_ROOT = Path(__file__).resolve().parents[4]
DEFAULT_CONFIG = "config/sim_paper.yaml"
# Everything a demo run needs from the config file.
DEMO_SECTIONS = (
    "bar",
    "friction",
    "task",
    "energy",
    "catch",
    "clqr",
    "gripper",
    "loop",
    "supervision",
    "controller",
    "fast",
    "sim",
    "camera",
    "tracker",
)


# SCHED_FIFO priority of the loop's processes in real time (launcher.process_priority), as a
# robot's controllers run: a wake-up of the loop preempts the rest of the host; the camera's
# render and the tracker, which feed it, run one below and preempt everything else. The loop
# needs under a core here (docs/real_time.md); where SCHED_FIFO is not permitted the run goes on
# at the normal priority with a warning. --rt-priority 0: none.
DEFAULT_RT_PRIORITY = 20
# Real time: wall seconds the graph runs with the bar held before the goal, to measure its idle
# CPU (summary.json's `cpu`).
IDLE_WINDOW_S = 2.0
# Wall-clock limit of a real-time regrasp (it takes about as long as its sim time, a few seconds).
REAL_TIME_TIMEOUT_S = 60.0
# The longest --timeout taken (a day; issue #28: durations are bounded).
MAX_TIMEOUT_S = 86400.0


def default_config() -> str:
    here = Path(DEFAULT_CONFIG)
    return str(here if here.exists() else REPO_ROOT / DEFAULT_CONFIG)


def add_arguments(p) -> None:
    p.add_argument("--config", default=None, help=f"params file (default {DEFAULT_CONFIG})")
    p.add_argument("--y0", type=float, default=None, help="start grasp y_o, m (default: task.y0)")
    p.add_argument("--yd", type=float, default=None, help="goal grasp y_d, m (default: task.yd)")
    p.add_argument(
        "--arm", choices=("planar3", "iiwa"), default=None, help="arm (default: sim.arm)"
    )
    p.add_argument("--out", default="out/demo", help="output directory (default out/demo)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated camera's pixel noise")
    p.add_argument(
        "--controller",
        choices=VARIANTS,
        default=None,
        help="controller variant (default: controller.variant)",
    )
    p.add_argument(
        "--fast",
        action="store_true",
        help="controller.mode fast: the regrasp near the time limit (docs/control.md)",
    )
    p.add_argument("--no-record", action="store_true", help="do not keep the bag (DIR/bag)")
    p.add_argument(
        "--hardware-gripper",
        choices=("none", "emulated"),
        default="none",
        help="emulated: jaw commands go through the Dynamixel driver and an emulated bus",
    )
    p.add_argument(
        "--namespace",
        default="",
        help="put every node and topic (all but /clock) under this namespace, e.g. robot1",
    )
    p.add_argument(
        "--executor",
        choices=("single", "events"),
        default=None,
        help="executor of the graph (default: events, several times cheaper per callback)",
    )
    p.add_argument(
        "--real-time",
        action="store_true",
        help="simulator free-running at real-time factor 1 on the wall clock, the nodes in "
        "processes of their own (--layout)",
    )
    p.add_argument(
        "--layout",
        choices=LAYOUTS,
        default=None,
        help="with --real-time: which process each node runs in: composed (the default: the "
        "loop's nodes in one process, the tracker in its own) or per-node",
    )
    p.add_argument(
        "--control-rate",
        type=float,
        default=None,
        metavar="HZ",
        help=f"the control loop's rate (default: {REAL_TIME_CONTROL_RATE_HZ:g} Hz in real time, "
        "the config's loop.control_rate in lockstep); at least the camera's rate",
    )
    p.add_argument(
        "--nice",
        type=int,
        default=0,
        help="with --real-time: nice value of the node processes and of the recorder (-20..19; "
        "negative gives the graph a larger share of a busy host)",
    )
    p.add_argument(
        "--rt-priority",
        type=int,
        default=None,
        help="with --real-time: SCHED_FIFO priority of the loop's processes (default "
        f"{DEFAULT_RT_PRIORITY}; 0: none), as a robot's control processes run; the tracker and "
        "the camera's render one below it (docs/real_time.md)",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        help=f"wall-clock limit of the regrasp, s (default 600; {REAL_TIME_TIMEOUT_S:g} in real "
        "time)",
    )
    p.add_argument(
        "--inject",
        action="append",
        default=[],
        metavar="KIND=VALUE",
        help=f"inject a fault ({', '.join(KINDS)}; e.g. kill=tracker@free_flight, "
        "bus=silent@slide, toss_scale=0.7, frame_drop=0.2, frame_freeze=free_flight); "
        "repeatable; docs/faults.md",
    )


def check_inputs(args):
    config = args.config or default_config()
    cfg = load_config(config, sections=DEMO_SECTIONS)
    # The values the demo sets on the nodes are checked like the file's, before anything moves.
    with_overrides(cfg, {"sim.seed": args.seed})
    injection = parse_injections(args.inject)
    check_for_run(injection, hardware_gripper=args.hardware_gripper)
    real_time = getattr(args, "real_time", False)
    if getattr(args, "layout", None) is not None and not real_time:
        raise ConfigError(
            f"--layout {args.layout} needs --real-time (lockstep runs in this process)"
        )
    args.rate = run_rate(config, getattr(args, "control_rate", None), real_time)
    if args.rate is not None:
        cfg = with_overrides(cfg, {"loop.control_rate": args.rate})
    if real_time and injection.bus is not None:
        # the bus faults act on the emulated bus of this process; in real time it is the loop's
        raise ConfigError(
            f"--inject {injection.bus}: bus= is not supported with --real-time (the emulated bus "
            "runs in a process of its own there)"
        )
    if real_time and injection.kills:
        # the kills act on nodes of this process; in real time every node has its own
        raise ConfigError(
            f"--inject {', '.join(injection.specs)}: kill= is not supported with --real-time "
            "(every node runs in its own process there)"
        )
    args.injection = injection
    L = cfg.bar.length
    y0 = cfg.task.y0 if args.y0 is None else args.y0
    yd = cfg.task.yd if args.yd is None else args.yd
    for name, v in (("--y0", y0), ("--yd", yd)):
        if not (math.isfinite(v) and 0.0 <= v <= L):
            raise ConfigError(
                f"{name} = {v!r} m is outside the bar [0, {L}] m (bar.length in {config})"
            )
    if args.timeout is None:
        args.timeout = REAL_TIME_TIMEOUT_S if getattr(args, "real_time", False) else 600.0
    if not (math.isfinite(args.timeout) and 0.0 < args.timeout <= MAX_TIMEOUT_S):
        raise ConfigError(f"--timeout = {args.timeout} must be in (0, {MAX_TIMEOUT_S:g}] s")
    if not -20 <= getattr(args, "nice", 0) <= 19:
        raise ConfigError(f"--nice = {args.nice} is not a nice value -20..19")
    prio = getattr(args, "rt_priority", None)
    if prio is not None and not 0 <= prio <= 99:
        raise ConfigError(f"--rt-priority = {prio} is not a priority 0..99")
    check_out_dir(Path(args.out))
    from regrasp_common.topics import check_namespace

    try:
        check_namespace(args.namespace)
    except ValueError as exc:
        raise ConfigError(f"--namespace: {exc}") from exc
    return config, cfg, y0, yd


def add_estimate_truth(summary: dict, cfg) -> None:
    """The simulator's true nu/m and mu/m beside the supervisor's estimates (for judging only:
    the sim runs the config's bar and friction, the supervisor is never told them)."""
    truth = {
        "nu_over_m": cfg.friction.nu / cfg.bar.mass,
        "mu_over_m": cfg.friction.mu / cfg.bar.mass,
    }
    for key, true in truth.items():
        e = summary.setdefault("estimate", {}).setdefault(key, {"value": None, "sigma": None})
        e["truth"] = true
        v = e.get("value")
        e["relative_error"] = (v - true) / true if v is not None else None


def _normal_priority() -> None:
    import os

    try:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        os.setpriority(os.PRIO_PROCESS, 0, 0)
    except OSError:
        pass


def _start_nodes(
    config,
    arm,
    overrides,
    executor,
    hardware_gripper,
    out: Path,
    prio: int = 0,
    namespace: str = "",
    nice: int = 0,
    layout: str = "composed",
    record_dir: Path | None = None,
):
    """Real time: the graph's nodes in processes of their own (the layout), on the system
    clock."""
    from regrasp_bringup.launcher import Launcher

    names = None
    if record_dir is not None and layout != "per-node":
        # the recorder joins the loop's process (launcher.LOOP_NODES): recorded from another
        # process, every loop topic would cost its publisher a cross-process delivery per message
        from regrasp_bringup.graph import NODE_NAMES, RECORDER

        names = [*NODE_NAMES, RECORDER]
        overrides = {**overrides, RECORDER: {"bag_dir": str(record_dir)}}
    launcher = Launcher(
        config,
        arm=arm,
        nodes=names,
        overrides=overrides,
        real_time=True,
        executor=executor,
        namespace=namespace,
        log_dir=out / "logs",
        hardware_gripper=hardware_gripper,  # its driver in a process of its own
        rt_priority=prio,
        nice=nice,
        layout=layout,
    )
    launcher.start()
    return launcher


def real_time_factor(result) -> float | None:
    """Sim time stepped over wall time: from the simulator's diagnostics over the run (reset to
    the end of the watch: on the wall clock its stamps jump over the lag it skips), else sim time
    over wall time from the goal to the result."""
    f = result.stepped_real_time_factor
    if math.isfinite(f):
        return f
    return result.sim_time_s / result.wall_time_s if result.wall_time_s > 0 else None


def timing_line(timing: dict) -> str:
    """The timing of a run in one line (what the demo prints)."""

    def f(key, unit="", fmt="{:.2f}"):
        v = timing.get(key)
        return "n/a" if v is None else fmt.format(v) + unit

    return (
        f"real-time factor {f('real_time_factor', fmt='{:.3f}')}, control period p50 "
        f"{f('control_period_p50_ms', ' ms')} p99 {f('control_period_p99_ms', ' ms')}, missed "
        f"{f('missed_periods', fmt='{}')}, graph latency p50 {f('graph_latency_p50_ms', ' ms')} "
        f"p99 {f('graph_latency_p99_ms', ' ms')}, exposure to command p99 "
        f"{f('exposure_to_command_p99_ms', ' ms')}, stale object states "
        f"{f('stale_object_states', fmt='{}')}"
    )


def run(args) -> int:
    config, cfg, y0, yd = check_inputs(args)
    from regrasp_common.domains import hold_run_domain

    # one regrasp run per ROS domain on this host (issue #28): a held one is exit 2 naming its
    # holder; without ROS_DOMAIN_ID a free one is taken. Held until this process ends.
    domain_lock = hold_run_domain("regrasp demo")  # noqa: F841
    arm = args.arm or cfg.sim.arm
    out = Path(args.out)
    prepare_out_dir(out, "demo")
    bag_dir = (
        (out / "bag")
        if not args.no_record
        else Path(tempfile.mkdtemp(prefix="regrasp_demo_")) / "bag"
    )
    if args.no_record:
        import atexit

        # the temporary bag goes however the run ends (issue #28: a crash after the run left it)
        atexit.register(shutil.rmtree, bag_dir.parent, True)

    from regrasp_bringup.frames import write_frame_strip
    from regrasp_bringup.reporting import write_report
    from regrasp_bringup.session import RECORDED_LOOP_TOPICS, RegraspSession

    overrides = {"sim": {"sim.seed": int(args.seed), **args.injection.sim_parameters()}}
    add_rate_overrides(overrides, args.rate)
    if args.controller:
        overrides["supervisor"] = {"controller_variant": args.controller}
    if args.fast:
        overrides.setdefault("supervisor", {})["controller.mode"] = "fast"
    print(
        f"regrasp demo: {Path(config).name}, {arm} arm, y0 = {y0} m -> y_d = {yd} m"
        + (", emulated Dynamixel gripper" if args.hardware_gripper == "emulated" else "")
        + (f", injecting {args.injection}" if not args.injection.empty else ""),
        flush=True,
    )
    real_time = bool(getattr(args, "real_time", False))
    executor = args.executor or "events"
    launcher = None
    node_codes = None
    prio = 0
    layout = (args.layout or DEFAULT_REAL_TIME_LAYOUT) if real_time else "in-process"
    recorder_apart = real_time and layout != "per-node"
    if real_time:
        prio = DEFAULT_RT_PRIORITY if args.rt_priority is None else args.rt_priority
        launcher = _start_nodes(
            config,
            arm,
            overrides,
            executor,
            args.hardware_gripper,
            out,
            prio,
            args.namespace,
            args.nice,
            layout,
            bag_dir,
        )
        # per-node, the recorder is this process's and must keep up (below the nodes under
        # SCHED_FIFO); composed, it is the loop's, and this process is the client alone
        why = set_nice(args.nice) or set_rt_priority(max(prio - 1, 0) if not recorder_apart else 0)
        if why:
            print(f"regrasp demo: warning: {why}", file=sys.stderr)
    result, failure, session, budget = None, "", None, None
    try:
        try:
            session = RegraspSession(
                config,
                arm=arm,
                overrides=overrides,
                executor=executor,
                record_dir=None if recorder_apart else bag_dir,
                # in real time the launcher's gripper_hardware process holds the gripper's driver
                hardware_gripper="none" if real_time else args.hardware_gripper,
                tolerance_m=cfg.supervision.goal_tolerance,
                inject=args.injection,
                namespace=args.namespace,
                real_time=real_time,
                nodes=() if real_time else None,
                wait_topics=RECORDED_LOOP_TOPICS if real_time else None,
                remote_recorder="recorder" if recorder_apart else None,
            )
            if launcher is not None:
                from regrasp_bringup.cpu_budget import CpuBudget, child_processes

                procs = {p.name: p.pid for p in launcher.processes}
                for name, pid in list(procs.items()):  # the render worker beside its simulator
                    for child, cpid in child_processes(pid).items():
                        procs[f"{name}/{child}"] = cpid
                budget = CpuBudget({**procs, "demo": os.getpid()})
            result = session.regrasp(
                y0,
                yd,
                timeout_s=args.timeout,
                budget=budget,
                idle_s=IDLE_WINDOW_S if budget is not None else 0.0,
            )
        except (TimeoutError, RuntimeError) as exc:
            # Also a graph that never came up (a host too busy to start it): no regrasp began, the
            # jaws kept the bar as they start, clamped; the summary says why.
            failure = str(exc)
        finally:
            if session is not None:
                session.close()
    finally:
        if launcher is not None:
            node_codes = launcher.stop()
        if prio > 0 or args.nice != 0:
            _normal_priority()

    if bag_dir.exists():
        summary = write_report(
            bag_dir,
            out,
            tolerance_m=cfg.supervision.goal_tolerance,
            control_period_s=1.0 / cfg.loop.control_rate,
        )
    else:  # the graph never came up far enough to record: nothing observed the bar
        summary = {"bag": None, "timing": {}, "phases": [], "dropped": None}
    frames = write_frame_strip(bag_dir, summary.get("phases", []), out / "frames.png")
    summary.update(
        {
            "config": str(config),
            "arm": arm,
            "seed": args.seed,
            "controller": args.controller or cfg.controller.variant,
            "mode": "fast" if args.fast else cfg.controller.mode,
            "hardware_gripper": args.hardware_gripper,
            "inject": list(args.injection.specs),
            "namespace": args.namespace,
            "real_time": real_time,
            "executor": executor,
            "layout": layout,
            "control_rate_hz": cfg.loop.control_rate,
            "rt_priority": prio,
            "nice": getattr(args, "nice", 0),
            "y0": y0,
            "y_goal": yd,
            "frames": str(frames) if frames else None,
        }
    )
    if result is not None:
        summary.update(
            {
                "success": bool(result.success and summary.get("success", False)),
                "action_success": result.action_success,
                "reason": result.reason,
                "y_final": result.y_final,
                "error_m": result.error_m,
                "y_final_tracked": result.y_final_tracked,
                "dropped": result.dropped,
                "at_rest": result.at_rest,
                "regrasp_time_s": summary.get("regrasp_time_s", result.sim_time_s),
                "wall_time_s": result.wall_time_s,
                "faults": result.faults,
                "real_time_factor": real_time_factor(result),
            }
        )
        summary.setdefault("timing", {})["real_time_factor"] = summary["real_time_factor"]
    else:
        summary.update({"success": False, "reason": failure})
    # the lower bound for this distance and direction (core/time_limit.py) and the run against it
    from regrasp_control.core.state_machine import ControllerParams

    limit = ControllerParams.from_config(cfg).time_limit(y0, yd).seconds
    t = summary.get("regrasp_time_s")
    summary["time_limit_s"] = limit
    ok_t = isinstance(t, (int, float)) and math.isfinite(t) and limit > 0.0
    summary["time_ratio"] = t / limit if ok_t else None
    add_estimate_truth(summary, cfg)
    if node_codes is not None:
        summary["node_exit_codes"] = node_codes
    if budget is not None:
        # the CPU of each process, idle and over the regrasp (the layouts' budget: real_time.md)
        summary["cpu"] = budget.summary(1.0 / cfg.loop.control_rate)
    if args.no_record:
        shutil.rmtree(bag_dir.parent, ignore_errors=True)
        summary["bag"] = None
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    ok = bool(summary["success"])
    err = summary.get("error_m")
    err_txt = f"{err * 1e3:+.2f} mm" if isinstance(err, float) and math.isfinite(err) else "n/a"
    print(
        f"regrasp demo: {'SUCCESS' if ok else 'FAILED'}: y_final = {summary.get('y_final')} m, "
        f"error {err_txt}, dropped {summary.get('dropped')}, regrasp time "
        f"{summary.get('regrasp_time_s')} s (time ratio {summary.get('time_ratio')}); "
        f"{summary.get('reason') or ''}".rstrip("; "),
        flush=True,
    )
    print(f"regrasp demo: timing: {timing_line(summary.get('timing') or {})}", flush=True)
    print(
        f"regrasp demo: wrote {out}/summary.json, {out}/plots/"
        + (f", {out}/frames.png" if frames else "")
        + ("" if args.no_record else f", {out}/bag/")
    )
    return 0 if ok else 1
