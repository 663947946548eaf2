"""The regrasp algorithm of Section 4.3 as a pure state machine: one `step` per control period.

Measurement in (gripper height and velocity fresh every step, the object state (y, y_dot) with its
stamp and validity, as the camera delivers it), Command out (gripper acceleration a, normal force
f_N, friction force f, phase, ...). No clock, no threads, no globals: the caller owns time.

Phases: IDLE -> IMPULSE -> ENERGY_PUMPING -> RELEASE_BRAKE -> FREE_FLIGHT -> CATCH -> SLIDE -> HOLD
-> DONE, or IDLE -> SLIDE when the goal has less potential energy than the start (no toss), and
ABORT from any active phase. Every transition carries a reason. DONE and ABORT are terminal and hold
the bar. Faults (object state invalid or stale for longer than supervision.tracking_timeout,
non-finite inputs, out-of-order stamps, the bar near an end of the jaws, a phase that takes too
long) end in a safe hold: the arm brakes to rest and the jaws clamp with the no-slip force (9) times
the safety factor.

RegraspController is the combined controller: it checks the inputs, keeps the state filter, plans
the toss when a regrasp begins and switches between the phase controllers of core.phases, each of
which reads like its part of the paper. The types it exchanges live in core.messages, the variants'
switches in regrasp_common.variants, its model of the world in core.controller_params.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

from regrasp_common.goal import goal_refusal
from regrasp_common.variants import (
    PRESETS,
    ControllerOptions,
    controller_options,
    replace_options,
)
from regrasp_control.core import clqr as clqr_mod
from regrasp_control.core import estimator_inputs, fast_phases, fast_run, tossing
from regrasp_control.core.command_builder import CommandBuilder
from regrasp_control.core.controller_params import ControllerParams, fast_settings, jaw_force_limit
from regrasp_control.core.energy import (
    needs_toss,
)
from regrasp_control.core.fast_plan import FastSettings
from regrasp_control.core.flight_phases import Catch, Flight
from regrasp_control.core.hold_phase import Hold
from regrasp_control.core.kernel import PhaseKernel
from regrasp_control.core.messages import (
    IN_FLIGHT,
    TERMINAL,
    TOSSING,
    Command,
    Measurement,
    Outcome,
    Phase,
    Transition,
)
from regrasp_control.core.phases import GRIPPER_REST_SPEED, PhaseController, Run, start_run
from regrasp_control.core.safety_shell import SafetyShell
from regrasp_control.core.slide_phase import Slide
from regrasp_control.core.time_limit import TimeLimit
from regrasp_control.core.toss_phases import EnergyPumping, Impulse


def phase_controllers() -> dict[Phase, PhaseController]:
    """The active phases and their controllers (IDLE, DONE and ABORT are the safe hold)."""
    handlers: list[PhaseController] = [
        Impulse(),
        EnergyPumping(),
        Flight(Phase.RELEASE_BRAKE),
        Flight(Phase.FREE_FLIGHT),
        Catch(),
        Slide(),
        Hold(),
    ]
    return {h.phase: h for h in handlers}


class RegraspController(CommandBuilder):
    """The supervisor's brain: call `start(y_goal)`, then `step(measurement)` once per control
    period."""

    def __init__(self, params: ControllerParams, options: ControllerOptions | str = "regrasp"):
        self.p = params
        self.options = controller_options(options) if isinstance(options, str) else options
        self.safety = (
            self.options.hold_safety_factor
            if self.options.hold_safety_factor is not None
            else params.hold_safety_factor
        )
        if self.options.discrete_lqr:
            k = clqr_mod.discrete_lqr_gains(params.mass, params.q, params.r, params.object_period)
        else:
            k = clqr_mod.lqr_gains(params.mass, params.q, params.r)
        self.gains = (float(k[0]), float(k[1]))
        if not (self.gains[0] > 0.0 and self.gains[1] > 0.0):
            raise ValueError(
                f"cLQR gains K = {self.gains} must be positive; check clqr.q and clqr.r"
            )
        self.phases = phase_controllers()
        # The bus-health gate (issue #28): while set, no toss is released into free flight; see
        # set_flight_veto.
        self.flight_veto = ""
        self.fast_settings: FastSettings | None = None
        if params.mode == "fast":
            if self.options.name not in ("regrasp", "open_loop"):
                raise ValueError(
                    f"controller.mode = fast runs the regrasp or open_loop variant, not "
                    f"{self.options.name!r}"
                )
            if not self.options.filter_state:  # its catch and stop are judged on the filter
                raise ValueError("controller.mode = fast needs the state filter (filter_state)")
            self.fast_settings = params.fast
        elif params.mode != "paper":
            raise ValueError(f"controller.mode = {params.mode!r} is not one of paper, fast")
        self.time_limit: TimeLimit | None = None  # of the regrasp started last
        PhaseKernel.__init__(self)
        self.reset()

    # ---- public state ----------------------------------------------------------------------------
    @property
    def active(self) -> bool:
        return self._run is not None and self._phase not in TERMINAL

    @property
    def abort_pending(self) -> bool:
        """An abort was asked for and the next step takes it (the regrasp still runs)."""
        return self._abort_request is not None and self.active

    @property
    def last_time(self) -> float:
        """Time of the newest step, s (-inf before the first)."""
        return self.shell.last_t

    # ---- commands from outside -------------------------------------------------------------------
    def reset(self) -> None:
        """Back to IDLE with no regrasp (the bar is held where it is)."""
        self.reset_phase()
        self._run = None
        self._pending: tuple[float, float] | None = None
        self.shell = SafetyShell(self.p)
        self._last_m = None
        self._abort_request: str | None = None

    def check_goal(self, y_goal: float, offset: float | None = None) -> str:
        """Why this goal cannot be accepted (empty when it can): regrasp_common.goal's rule."""
        return goal_refusal(y_goal, self.p.length, self.p.end_margin, offset)

    def start(self, y_goal: float, offset: float | None = None) -> None:
        """Accept a regrasp to y_goal (offset None: the configured lambda). Raises ValueError on a
        bad goal."""
        why = self.check_goal(y_goal, offset)
        if why:
            raise ValueError(why)
        if self.active and self._phase != Phase.IDLE:
            raise ValueError(f"a regrasp is running (phase {self._phase.name})")
        self.reset()
        self._pending = (float(y_goal), float(self.p.offset if offset is None else offset))

    def abort(self, reason: str) -> None:
        """End the regrasp now in a safe hold; takes effect at the next step (or at once if
        idle)."""
        self._abort_request = reason or "aborted"
        if self._run is None and self._pending is None and self._phase not in TERMINAL:
            self.finish(
                self.shell.last_t if math.isfinite(self.shell.last_t) else 0.0,
                Phase.ABORT,
                self._abort_request,
            )

    def cancel(self) -> None:
        self.abort("cancelled")

    # ---- the step --------------------------------------------------------------------------------
    def step(self, m: Measurement) -> Command:
        self.shell.arrived(m)
        cmd = self._step(m)
        self.shell.sent(m.t, cmd.accel)
        return cmd

    def _step(self, m: Measurement) -> Command:
        fault = self.shell.input_fault(m)
        if (
            fault
            and (self._run is not None or self._pending is not None)
            and self._phase not in TERMINAL
        ):
            self.finish(m.t if math.isfinite(m.t) else self.shell.last_t, Phase.ABORT, fault)
        self.shell.taken(m, fault)
        if fault:
            return self.terminal_hold(m)
        self._last_m = m
        run = self._run
        if run is not None and run.arm is not None:
            m = self._predict_arm(run, m)
        cmd = self._dispatch(m)
        run = self._run
        if run is not None and run.arm is not None:
            if self._phase not in TOSSING:
                run.arm.stop_fit()  # the fit needs the gripper accelerating
            run.arm.command(cmd.accel)
        return cmd

    @staticmethod
    def _predict_arm(run: Run, m: Measurement) -> Measurement:
        """predict_arm: fit the arm on the measured speed; the phases see the speed the gripper
        will have once the commands already sent have acted (core/arm_observer.py)."""
        arm = run.arm
        assert arm is not None
        v = m.gripper_velocity
        if math.isfinite(run.v_raw):
            run.a_raw = (v - run.v_raw) / arm.period
        run.v_raw = v
        arm.observe(v)
        return dataclasses.replace(m, gripper_velocity=arm.velocity_ahead(v))

    def _dispatch(self, m: Measurement) -> Command:
        """The command of this period from the phase (or the start, the abort, the safe hold)."""
        shell = self._shell(m)
        if shell is not None:
            return shell
        run = self._run
        assert run is not None  # _shell answered every step without a regrasp
        phase = self._phase
        handler = self._handler(run, m, phase)
        if m.object_valid and math.isfinite(m.y) and m.object_stamp > run.sample[0]:
            run.sample = (m.object_stamp, m.y)
        if run.filter is None:
            cmd = handler(run, m)
            estimator_inputs.online_estimates(self.p, run, m, m.y_dot, phase, self._phase, cmd)
            return cmd
        if run.fast is not None:
            fast_run.revise_filter_input(self, run)
        if m.object_valid:
            run.filter.update(m.object_stamp, m.y)
        y_f, y_dot_f = run.filter.estimate(m.t)
        cmd = handler(run, dataclasses.replace(m, y=y_f, y_dot=y_dot_f))
        estimator_inputs.filter_input(self.p, run.filter, run, m, cmd, y_dot_f, self._phase)
        estimator_inputs.online_estimates(self.p, run, m, y_dot_f, phase, self._phase, cmd)
        if run.fast is not None:
            fast_run.remember_input(self, run, m, cmd, y_dot_f)
        return cmd

    def _shell(self, m: Measurement) -> Command | None:
        """The steps no phase commands: an abort asked for, a terminal phase or IDLE (the safe
        hold), a goal to begin, an object state stale past supervision.tracking_timeout (ABORT);
        None: the phase's controller commands."""
        if self._abort_request is not None and self._phase not in TERMINAL:
            self.finish(m.t, Phase.ABORT, self._abort_request)
        if self._phase in TERMINAL:
            return self.terminal_hold(m)
        if self._pending is not None:
            return self._begin(m)
        if self._run is None:
            return self.terminal_hold(m)  # IDLE: hold the bar, keep the arm at rest
        stale = self.shell.stale_for(m.t)
        if stale > self.p.tracking_timeout:
            return self.abort_now(
                m,
                f"object state invalid or stale for {stale:.3f} s > "
                f"supervision.tracking_timeout {self.p.tracking_timeout} s",
            )
        return None

    def _handler(
        self, run: Run, m: Measurement, phase: Phase
    ) -> Callable[[Run, Measurement], Command]:
        """The phase's controller: the mode's (core.phases) or the fast mode's (core.fast_phases,
        which first measures the arm)."""
        if run.fast is None:
            controller = self.phases[phase]
            return lambda run, m: controller.command(self, run, m)
        fast_handler = fast_phases.HANDLERS[phase]
        fast_run.measure_arm(run, m)
        return lambda run, m: fast_handler(self, run, m)

    # ---- the start of a regrasp: the plan of the toss --------------------------------------------
    def _begin(self, m: Measurement) -> Command:
        if self._pending is None:
            raise RuntimeError("no regrasp to begin")
        y_goal, offset = self._pending
        fresh = (
            m.object_valid
            and math.isfinite(m.y)
            and m.t - m.object_stamp <= self.p.tracking_timeout
        )
        if not fresh:
            if self._phase_since == -math.inf:
                self._phase_since = m.t
            if m.t - self._phase_since > self.p.tracking_timeout:
                self._pending = None
                self._run = Run(y_goal=y_goal, offset=offset, t_start=m.t)
                self.finish(m.t, Phase.ABORT, "no valid object state to start from")
            return self.terminal_hold(m)
        self._pending = None
        run = self._run = start_run(
            self.p, self.options, self.gains, m, y_goal, offset, arm=self.fast_settings is None
        )
        p = self.p
        self.time_limit = p.time_limit(m.y, y_goal)
        if self.fast_settings is not None:
            y0 = m.y if run.filter is None else run.filter.estimate(m.t)[0]
            return fast_phases.begin(
                self, run, dataclasses.replace(m, y=y0, y_dot=0.0), self.time_limit
            )
        if not needs_toss(m.y, y_goal):
            return self.enter(
                m if run.filter is None else dataclasses.replace(m, y_dot=0.0),
                Phase.SLIDE,
                f"goal y_d = {y_goal:.4f} m is not above the start y_o = {m.y:.4f} m: "
                "lower potential energy, toss skipped",
            )
        return tossing.first_toss(self, run, m)

    def retoss(self, run: Run, m: Measurement, why: str) -> Command | None:
        """Toss again from where the bar is, if tosses are left and a plan exists; None if not."""
        return tossing.retoss(self, run, m, why)

    def after_catch(self, run: Run, m: Measurement) -> Command | None:
        """At the end of the catch clamp: the next toss, a re-toss, an abort, or None (slide)."""
        return tossing.after_catch(self, run, m)

    # ---- switching between the phases ------------------------------------------------------------
    def set_flight_veto(self, reason: str) -> None:
        """Non-empty: the gripper's link may not last a flight (the Dynamixel driver's recent bus
        health: failed cycles, slow cycles), so no toss is released: the release aborts into the
        safe hold with the bar still clamped, naming `reason`. Empty: tosses are released. A bar
        in free flight when the bus dies is lost (the servos keep f_min; docs/faults.md)."""
        self.flight_veto = str(reason or "")

    def flight_vetoed(self) -> str:
        """The abort reason when a release must not happen now, else ''."""
        if not self.flight_veto:
            return ""
        return (
            f"toss not released: the gripper's bus may not last the flight ({self.flight_veto}); "
            "the bar stays clamped"
        )

    def enter(self, m: Measurement, target: Phase, reason: str) -> Command:
        """Switch to `target` and let its controller command this period."""
        if target == Phase.RELEASE_BRAKE:
            veto = self.flight_vetoed()
            if veto:
                return self.abort_now(m, veto)
        self.go(m.t, target, reason)
        if self._phase != target:  # refused by the table: the safe hold
            return self.terminal_hold(m)
        if self._run is None:
            raise RuntimeError(f"no regrasp to enter {target.name} in")
        phase = self.phases[target]
        phase.on_enter(self, self._run, m)
        return phase.command(self, self._run, m)

    def abort_now(self, m: Measurement, reason: str) -> Command:
        """End the regrasp in ABORT now: the safe hold."""
        self.finish(m.t, Phase.ABORT, reason)
        return self.terminal_hold(m)

    def finish(self, t: float, target: Phase, reason: str) -> None:
        if target == Phase.ABORT and self._phase in IN_FLIGHT + (Phase.CATCH,):
            self.shell.hold_floor = self.p.catch_force
        super().finish(t, target, reason)
        self._abort_request = None


__all__ = [
    "Phase",
    "Measurement",
    "Command",
    "Transition",
    "Outcome",
    "ControllerOptions",
    "PRESETS",
    "controller_options",
    "replace_options",
    "ControllerParams",
    "fast_settings",
    "jaw_force_limit",
    "RegraspController",
    "GRIPPER_REST_SPEED",
]
