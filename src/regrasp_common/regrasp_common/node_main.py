"""One `main` for every node: rclpy.init(args=args) so --ros-args works, clean shutdown.

The executor is chosen by the environment variable REGRASP_EXECUTOR: `single` (rclpy's
SingleThreadedExecutor, the default) or `events` (rclpy.experimental.EventsExecutor, several times
cheaper per callback; `regrasp bringup`/`demo --real-time` start their nodes with it). The
EventsExecutor of this rclpy build fires a timer only under spin calls with a timeout, so it is
spun with `spin_once(timeout_sec=...)` in a loop; and it keeps calling callbacks of a node destroyed
while it still holds it, so it is shut down before the node is destroyed. See docs/real_time.md.

A stop (SIGINT, SIGTERM) is handled here, not by rclpy's own handlers: those shut the context
down under a running callback, whose publish then fails with "publisher's context is invalid".
Our handler only asks the spin loop to end; the loop returns between callbacks, the node is
closed and destroyed, and only then is the context shut down.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path
from typing import Callable

from regrasp_common.errors import ConfigError
from regrasp_common.ros_env import ensure_ros_environment

EXIT_BAD_INPUT = 2
EXECUTOR_VAR = "REGRASP_EXECUTOR"
# Real-time scheduling (SCHED_FIFO) priority of the node's process, 1..99; unset or 0: none.
RT_PRIORITY_VAR = "REGRASP_RT_PRIORITY"
# Nice value of the node's process (-20..19; negative: a larger share of a busy host's CPU).
NICE_VAR = "REGRASP_NICE"
EXECUTORS = ("single", "events")
# The spin timeout: the EventsExecutor's timers need one; it bounds how late a stop is noticed.
SPIN_TIMEOUT_S = 0.1
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """Set by SIGINT/SIGTERM; the spin loop ends at the next callback boundary."""

    def __init__(self) -> None:
        self.signal: int | None = None

    def __call__(self, signum, _frame) -> None:
        self.signal = signum

    def __bool__(self) -> bool:
        return self.signal is not None

    def install(self) -> dict:
        """Our handler for every stop signal; returns the old ones for `restore`."""
        return {s: signal.signal(s, self) for s in STOP_SIGNALS}

    @staticmethod
    def restore(old: dict) -> None:
        for s, h in old.items():
            signal.signal(s, h)


class Interrupt:
    """A command's Ctrl-C (SIGINT), as KeyboardInterrupt, but never inside an executor's spin.

    rclpy's EventsExecutor runs a node's callback from C++ and swallows what it raises (it logs
    "Exception in 'subscriptions' callback" with the stack and goes on), so a KeyboardInterrupt that
    lands in a callback of the command's own process is lost. While `deferring`, the handler only
    records the signal; `spin_once` raises it when the spin has returned. `regrasp` (cli.main)
    installs the process's one instance, INTERRUPT; a node's own process (run_node) takes its stop
    with StopRequest instead.
    """

    def __init__(self) -> None:
        self.signal: int | None = None  # the last one that came: the command's exit is 130
        self.pending = False  # came while deferring, not raised yet
        self.deferring = 0

    def __call__(self, signum, _frame) -> None:
        self.signal = signum
        if self.deferring:
            self.pending = True
        else:
            raise KeyboardInterrupt

    def __bool__(self) -> bool:
        return self.signal is not None

    def spin_once(self, executor, timeout_sec: float) -> None:
        """executor.spin_once with the signal held off its callbacks; KeyboardInterrupt after it
        if one came during it (raised once: the spins of the clean-up after it run)."""
        self.deferring += 1
        try:
            executor.spin_once(timeout_sec=timeout_sec)
        finally:
            self.deferring -= 1
        if self.pending:
            self.pending = False
            raise KeyboardInterrupt


INTERRUPT = Interrupt()


def executor_kind() -> str:
    """The executor named by REGRASP_EXECUTOR (default single); a bad name is a ConfigError."""

    kind = os.environ.get(EXECUTOR_VAR, "") or "single"
    if kind not in EXECUTORS:
        raise ConfigError(f"{EXECUTOR_VAR} = {kind!r} is not one of {', '.join(EXECUTORS)}")
    return kind


def make_executor(kind: str, context=None):
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)


def spin(executor, context=None, stop: StopRequest | None = None) -> None:
    """Spin until the context shuts down or `stop` is set, in timed `spin_once` calls (the
    EventsExecutor fires timers only under a spin with a timeout; either executor notices a stop
    within SPIN_TIMEOUT_S)."""
    import rclpy

    while rclpy.ok(context=context) and not stop:
        executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)


def spin_until(executor, predicate, timeout_s: float, step_s: float = 0.01, context=None) -> bool:
    """Spin `executor` a callback at a time until predicate() holds (True) or `timeout_s` wall
    seconds pass, or `context` is shut down (then predicate() once more). The one bounded wait of
    the graph, the sessions and the tests."""
    end = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() >= end or (context is not None and not context.ok()):
            return bool(predicate())
        INTERRUPT.spin_once(executor, step_s)
    return True


def priority_below(priority: int) -> int:
    """The SCHED_FIFO priority just below `priority` (what feeds a loop at `priority` runs at, so
    that the loop still preempts it), at least 1; 0 (none) for none."""
    return max(int(priority) - 1, 1) if priority > 0 else 0


def set_rt_priority(priority: int) -> str:
    """Put this process (and the threads it starts later: DDS's) under SCHED_FIFO at `priority`,
    as a robot's control processes run; returns why not, empty when done. Priority 0: no change."""
    if priority <= 0:
        return ""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (OSError, AttributeError, ValueError) as exc:
        return f"SCHED_FIFO priority {priority} refused ({exc}): running at normal priority"
    return ""


def set_nice(value: int) -> str:
    """Give this process (and the threads it starts later) the nice value `value`; returns why
    not, empty when done or when `value` is 0."""
    if value == 0:
        return ""
    try:
        os.setpriority(os.PRIO_PROCESS, 0, int(value))
    except (OSError, AttributeError, ValueError) as exc:
        return f"nice {value} refused ({exc}): running at the default priority"
    return ""


def nice_from_env() -> int:

    text = os.environ.get(NICE_VAR, "") or "0"
    try:
        value = int(text)
    except ValueError:
        value = 99
    if not -20 <= value <= 19:
        raise ConfigError(f"{NICE_VAR} = {text!r} is not a nice value -20..19")
    return value


def rt_priority_from_env() -> int:

    text = os.environ.get(RT_PRIORITY_VAR, "") or "0"
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 99:
        raise ConfigError(f"{RT_PRIORITY_VAR} = {text!r} is not a priority 0..99")
    return value


def params_files_flattened(argv: list[str]) -> list[str]:
    """`argv` with each `--params-file` that names an overlay (a config with `base:`) replaced by
    its flattened form (config.ros_params_file): rcl's parser reads one file at a time."""
    from regrasp_common.config import ros_params_file

    out = list(argv)
    for i in range(len(out) - 1):
        if out[i] == "--params-file" and out[i + 1].endswith((".yaml", ".yml")):
            path = Path(out[i + 1])
            if path.is_file():  # else rcl names the missing file
                out[i + 1] = str(ros_params_file(path))
    return out


def run_node(make_node: Callable[[], object], args: list[str] | None = None) -> int:
    """Create the node after rclpy.init, spin it until Ctrl-C or shutdown, return an exit code.

    A bad configuration (ConfigError while the node is built) is exit status 2, as for every
    `regrasp` command, with the message and no traceback. A requested stop (SIGINT, SIGTERM) is
    exit 0 even when a callback was publishing at that moment: rclpy shuts the context down under
    the running callback, which then fails with "publisher's context is invalid"; that is the stop
    arriving, not a fault of the node.
    """
    ensure_ros_environment()
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from regrasp_common.params import check_undeclared_overrides

    try:
        # before rclpy starts its threads, which inherit both
        why = set_nice(nice_from_env()) or set_rt_priority(rt_priority_from_env())
    except ConfigError as exc:
        print(f"bad configuration: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if why:
        print(f"warning: {why}", file=sys.stderr)
    from rclpy.signals import SignalHandlerOptions

    stop = StopRequest()
    old_handlers = stop.install()
    try:
        argv = params_files_flattened(list(args if args is not None else sys.argv))
    except ConfigError as exc:
        print(f"bad configuration: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    rclpy.init(
        args=argv,
        signal_handler_options=SignalHandlerOptions.NO,
    )
    node = None
    executor = None
    code = 0
    try:
        kind = executor_kind()
        node = make_node()
        check_undeclared_overrides(node)
        executor = make_executor(kind)
        executor.add_node(node)
        spin(executor, stop=stop)
    except ConfigError as exc:
        print(f"bad configuration: {exc}", file=sys.stderr)
        code = EXIT_BAD_INPUT
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:
        if node is None or rclpy.ok():
            raise  # a real fault of the node: its traceback and exit 1
        print(f"[{getattr(node, 'get_name', lambda: 'node')()}] stopped: {exc}", file=sys.stderr)
    finally:
        if node is not None:
            try:
                close = getattr(node, "close", None)
                if callable(close):
                    close()
                if executor is not None:  # before destroy_node: see the module doc
                    executor.remove_node(node)
                    executor.shutdown(timeout_sec=1.0)
                    executor = None
                node.destroy_node()
            except Exception as exc:
                if rclpy.ok():
                    raise
                print(f"closing after the stop: {exc}", file=sys.stderr)
        if executor is not None:
            # Shut down here, not at interpreter exit, where its garbage collection after the
            # context is gone prints "Exception ignored in Executor.__del__" with a traceback.
            try:
                executor.shutdown(timeout_sec=1.0)
            except Exception:
                pass
            del executor
        rclpy.try_shutdown()
        StopRequest.restore(old_handlers)
    return code
