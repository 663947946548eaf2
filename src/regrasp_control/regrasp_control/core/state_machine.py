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
from regrasp_control.core.controller_params import ControllerParams, fast_settings, jaw_force_limit
from regrasp_control.core.energy import (
    energy,
    goal_energy,
    needs_toss,
)
from regrasp_control.core.fast_plan import FastSettings
from regrasp_control.core.flight_phases import Catch, Flight
from regrasp_control.core.friction import (
    G,
    clamp_force,
)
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
from regrasp_control.core.online_estimation import (
    UNKNOWN,
    Estimate,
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


class RegraspController(PhaseKernel):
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

    @property
    def y_goal(self) -> float:
        return self._run.y_goal if self._run is not None else math.nan

    # ---- commands from outside -------------------------------------------------------------------
    def reset(self) -> None:
        """Back to IDLE with no regrasp (the bar is held where it is)."""
        self.reset_phase()
        self._run: Run | None = None
        self._pending: tuple[float, float] | None = None
        self.shell = SafetyShell(self.p)
        self._last_m: Measurement | None = None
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

    # ---- commands out ----------------------------------------------------------------------------
    def hold_force(self, accel: float, floor: float = 0.0) -> float:
        """f_N that keeps the bar fixed while the gripper accelerates at a: eq. (9) (as the variant
        reads it), at least `floor`, within gripper.max_normal_force."""
        return clamp_force(
            self.p.mass,
            accel,
            self.p.mu,
            self.safety,
            floor=floor,
            ceiling=self.p.max_normal_force,
            as_printed=self.options.hold_force_as_printed,
            scale=self._hold_scale(),
        )

    def _hold_scale(self) -> float:
        """>= 1: how much the mu/m estimate (its lower end) says the nominal hold force is short."""
        if not (self.options.use_estimates and self.p.use_estimates) or self._run is None:
            return 1.0
        e = self.mu_over_m
        lo = e.value - e.sigma if e.known else math.nan
        nominal = self.p.mu / self.p.mass
        return nominal / lo if lo > 0.0 and lo < nominal else 1.0

    def brake_accel(self, v_w: float) -> float:
        """Deceleration to rest within the braking limit, then a first-order settle (the shell's,
        no faster than the loop and the arm answer)."""
        return self.shell.brake_accel(v_w, self.arm_delay)

    @property
    def last_accel(self) -> float:
        """The acceleration sent in the last period, m/s^2 (0 before the first)."""
        return self.shell.last_accel

    @property
    def arm_delay(self) -> float:
        """How late the arm answers, s: the delay fitted on this run's toss once there is one
        (the arm measured beats its datasheet), before that its nominal figure
        (gripper.arm_delay: a downward regrasp slides without a toss to fit on)."""
        run = self._run
        if run is not None and run.arm is not None and run.arm.fitted:
            return run.arm.delay
        return self.p.arm_delay

    def terminal_hold(self, m: Measurement | None = None, reason: str = "") -> Command:
        """The hold of IDLE, DONE, ABORT and of a fault: the safe hold, its clamp good also for
        every acceleration commanded within the loop's round trip (core/safety_shell.py)."""
        now = m.t if m is not None and math.isfinite(m.t) else self.shell.last_t
        floor = self.shell.terminal_floor(now, self.arm_delay)
        return self.safe_hold_command(m, reason, floor=floor)

    def command(
        self,
        m: Measurement | None,
        accel: float,
        normal_force: float,
        friction_force: float,
        *,
        clipped: bool = False,
        energy: float | None = None,
        reason: str = "",
    ) -> Command:
        """The one Command builder: this phase, its energies (E of m unless given) and reason."""
        return Command(
            accel=accel,
            normal_force=normal_force,
            friction_force=friction_force,
            phase=self._phase,
            clipped=clipped,
            energy=self._energy_of(m) if energy is None else energy,
            goal_energy=self._goal_energy(),
            reason=reason or self._reason,
        )

    def safe_hold_command(
        self, m: Measurement | None = None, reason: str = "", floor: float = 0.0
    ) -> Command:
        """Arm brakes to rest, jaws clamp with the safety-factored holding force (never below the
        static one, nor below `floor`)."""
        v_w = m.gripper_velocity if m is not None and math.isfinite(m.gripper_velocity) else 0.0
        a, f_n, f = self.shell.safe_hold(v_w, self.arm_delay, floor)
        return self.command(m, a, f_n, f, reason=reason)

    def held_command(self, a: float, m: Measurement, run: Run) -> Command:
        """The toss's command: a within gripper.max_accel, the bar held with the no-slip force (9);
        E is the held bar's energy."""
        a = max(-self.p.max_accel, min(self.p.max_accel, a))
        return self.command(
            m,
            a,
            self.hold_force(a),
            self.p.mass * (G + a),
            energy=run.energy_toss().held_energy(m.gripper_velocity),
        )

    def clamp_stop_distance(self, y_dot: float) -> float:
        """How far the bar slides (nominal model) from y_dot < 0 until the clamp of HOLD stops it,
        m."""
        p = self.p
        f_n = self.hold_force(0.0, floor=p.catch_force)
        nu_m = self.nu_m_trusted()
        decel = (p.nu / p.mass if nu_m is None else nu_m) * f_n - G
        v = max(-y_dot, 0.0)
        return v * p.control_period + (v * v / (2.0 * decel) if decel > 0.0 else math.inf)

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

    # ---- online estimates (core/online_estimation.py) --------------------------------------------
    def nu_m_trusted(self) -> float | None:
        """nu/m from the slide once its relative sigma is below recovery.trust_sigma, else None."""
        run = self._run
        if run is None or run.slide_est is None or not self.p.use_estimates:
            return None
        if not self.options.use_estimates:
            return None
        e = run.slide_est.estimate()
        if not e.known or e.relative_sigma() > self.p.trust_sigma or e.samples < 10:
            return None
        return e.value

    @property
    def nu_over_m(self) -> Estimate:
        """The nu/m estimate of this regrasp (UNKNOWN before any slide), 1/(kg)."""
        run = self._run
        return run.slide_est.estimate() if run is not None and run.slide_est else UNKNOWN

    @property
    def first_slide_nu_over_m(self) -> Estimate:
        run = self._run
        return run.first_slide_estimate if run is not None else UNKNOWN

    @property
    def mu_over_m(self) -> Estimate:
        run = self._run
        return run.slip_est.estimate() if run is not None and run.slip_est else UNKNOWN

    @property
    def tosses(self) -> list[dict[str, int | float | str]]:
        """Each toss of this regrasp so far: start, release, apex, catch (camera y, seconds)."""
        run = self._run
        return [r.as_dict() for r in run.tosses] if run is not None else []

    @property
    def toss_efficiency(self) -> float:
        run = self._run
        return run.efficiency.value if run is not None else 1.0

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

    # ---- tosses (core/tossing.py) ----------------------------------------------------------------
    @property
    def max_tosses(self) -> int:
        """The tosses of a regrasp: recovery.max_tosses, one for a variant that does not re-toss."""
        return tossing.max_tosses(self)

    def tosses_left(self, run: Run) -> int:
        return tossing.max_tosses(self) - len(run.tosses)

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
        return self.phases[target].command(self, self._run, m)

    def abort_now(self, m: Measurement, reason: str) -> Command:
        """End the regrasp in ABORT now: the safe hold."""
        self.finish(m.t, Phase.ABORT, reason)
        return self.terminal_hold(m)

    def finish(self, t: float, target: Phase, reason: str) -> None:
        if target == Phase.ABORT and self._phase in IN_FLIGHT + (Phase.CATCH,):
            self.shell.hold_floor = self.p.catch_force
        super().finish(t, target, reason)
        self._abort_request = None

    def final_y(self) -> float:
        return self._last_m.y if self._last_m is not None else math.nan

    # ---- helpers ---------------------------------------------------------------------------------
    def _energy_of(self, m: Measurement | None) -> float:
        if m is None or not (math.isfinite(m.y) and math.isfinite(m.y_dot)):
            return math.nan
        return energy(self.p.mass, m.y, m.gripper_velocity + m.y_dot)

    def _goal_energy(self) -> float:
        run = self._run
        if run is None:
            return math.nan
        if self._phase in (Phase.SLIDE, Phase.HOLD, Phase.DONE) or run.toss is None:
            return goal_energy(self.p.mass, run.y_goal, 0.0)
        return run.toss.goal_energy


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
