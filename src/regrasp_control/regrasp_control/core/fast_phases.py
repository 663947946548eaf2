"""The fast mode's phase handlers (`controller.mode: fast`): core/fast_plan.py's laws as steps.

They run inside RegraspController (state_machine.py) in its phases, so the supervisor, its status
and the reports need nothing new:
  IMPULSE        the clamped push at +A to the release speed (then -A, still clamped, until the arm
                 is decelerating: jaws opened earlier would let the bar slide down)
  RELEASE_BRAKE  jaws open, the gripper at -A: the bar rises relative to the jaws
  FREE_FLIGHT    the guidance: the gripper follows the deceleration that stops the bar at y_c
  CATCH          the clamp at the predicted apex, the gripper braked to rest
  SLIDE          the fast slide (jaws open, +A then -A, the friction brake at the end); the cLQR
                 (28) for the final approach when the fast stop stays above the goal
  HOLD           clamped, the gripper brought to rest, the result confirmed for fast.hold_time
The open_loop variant in fast mode runs the same toss laws on what the nominal model predicts
(fast_plan.NominalToss: its own commands through the nominal arm lag), never on a measurement, and
the same catch (on the filtered state) and slide: the comparison for the energy feedback's worth.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, cast

from regrasp_common.arm_profiles import ArmProfile, limit_accel
from regrasp_control.core.estimator import AT_REST, BarStateFilter
from regrasp_control.core.fast_plan import (
    FastSettings,
    NominalToss,
    SlidePlan,
    Spread,
    TossPlan,
    brake_distance,
    catch_offset,
    flight_friction_accel,
    plan_slide,
    plan_toss,
    stop_distance,
)
from regrasp_control.core.friction import G, friction_force, net_tangential_force
from regrasp_control.core.messages import GRIPPER_REST_SPEED, Command, Measurement, Phase
from regrasp_control.core.time_limit import TimeLimit

if TYPE_CHECKING:
    from regrasp_common.variants import ControllerOptions
    from regrasp_control.core.controller_params import ControllerParams

# The gripper's brake settles to rest with this time constant in control periods (see
# safety_shell.BRAKE_SETTLE_PERIODS: a dead-beat brake limit-cycles against the arm's delay).
SETTLE_PERIODS = 2.0
# The hold's brake settles no faster than this many times the arm's nominal lag: the bar is clamped
# and nothing hurries, and a quicker settle limit-cycles against an arm that answers late.
HOLD_SETTLE_LAGS = 2.0
# A fast stop still above the goal by more than the accept bound slides again, fast, up to this many
# slides in all; then the cLQR (28) makes the final approach.
MAX_FAST_SLIDES = 3
# Where a clamp stopped a moving bar is known to about this before the camera has seen it, m.
STOP_SIGMA = 1e-3
# The fast stop aims this far above y_d (the brake's spread is all above its aim), m.
STOP_AIM = 1e-4
# The push is released early by this fraction of A times the arm's lag (the arm goes on a little).
# The bar counts as released (jaws may open) once the arm decelerates at least this much below -g.
RELEASE_DECEL_MARGIN = 0.5  # m/s^2


@dataclass
class FastRun:
    """What the fast mode remembers over one regrasp."""

    settings: FastSettings
    y_goal: float
    limit: TimeLimit
    phi: float  # nominal flight friction deceleration, m/s^2
    toss: TossPlan | None = None
    spread: Spread | None = None
    slide: SlidePlan | None = None
    nominal: NominalToss | None = None  # the open-loop toss's predicted state (open_loop only)
    limits: ArmProfile | None = None  # the arm's nominal limits every command keeps to
    stage: str = ""
    released_cmd: bool = False  # the push is over, the arm told to decelerate (jaws still closed)
    armed: bool = False  # the bar was seen rising after the release: the catch may come
    t_stage: float = 0.0
    prev_t: float = math.nan
    prev_v: float = math.nan
    accel_meas: float = 0.0  # the gripper's measured acceleration over the last period, m/s^2
    approach: bool = False  # the cLQR final approach runs
    slides: int = 0  # fast slides started in this regrasp
    t_clamp: float = math.nan  # when the jaws clamped a moving bar (catch, brake), s
    pinned: float = math.nan  # the t_clamp whose stop the filter was told
    hold_since: float = math.nan  # the start of the HOLD phase whose frames are counted
    samples_at_hold: int = 0  # camera samples seen then
    samples: int = 0  # camera samples seen in this regrasp
    samples_at_pin: int = 0  # ... when the filter was told the bar stopped
    last_stamp: float = -math.inf
    clamp_speed: float = 0.0  # |y_dot| then, m/s
    input_t: float = math.nan  # the state filter's last input segment: its start, f_N, y_dot
    input_fn: float = 0.0
    input_ydot: float = 0.0
    notes: list[str] = field(default_factory=list)


# The controller and the run as these handlers use them: state_machine.RegraspController and
# phases.Run, which this module cannot import, not even for mypy (both import it: an import circle,
# test_common_import_graph.py).
class PhaseLike(Protocol):
    """A paper-mode phase controller (phases.PhaseController): the fast mode's final approach is
    the cLQR slide's."""

    # ctl and run: phases.Switcher and phases.Run, which this module cannot name
    def command(self, ctl: Any, run: Any, m: Measurement) -> Command: ...


class ControllerLike(Protocol):
    """What the fast handlers ask of the combined controller (state_machine.RegraspController)."""

    @property
    def p(self) -> ControllerParams: ...

    @property
    def options(self) -> ControllerOptions: ...

    @property
    def fast_settings(self) -> FastSettings | None: ...

    @property
    def phases(self) -> Mapping[Phase, PhaseLike]: ...

    @property
    def phase(self) -> Phase: ...

    @property
    def phase_since(self) -> float: ...

    @property
    def last_accel(self) -> float: ...

    def go(self, t: float, target: Phase, reason: str) -> None: ...

    def finish(self, t: float, target: Phase, reason: str) -> None: ...

    def flight_vetoed(self) -> str: ...

    def safe_hold_command(
        self, m: Measurement | None = None, reason: str = "", floor: float = 0.0
    ) -> Command: ...

    def hold_force(self, accel: float, floor: float = 0.0) -> float: ...


class RunLike(Protocol):
    """What the fast handlers read and write of the regrasp's memory (phases.Run). `fast` is set
    by `begin`, and the handlers run only then (the casts to FastRun below)."""

    fast: FastRun | None
    y_catch: float
    clamped_at_rest: bool

    @property
    def y_goal(self) -> float: ...

    @property
    def t_start(self) -> float: ...

    @property
    def filter(self) -> BarStateFilter | None: ...


class Handler(Protocol):
    """A fast phase handler: the command of this period."""

    def __call__(self, ctl: ControllerLike, run: RunLike, m: Measurement) -> Command: ...


def _toss_view(run: RunLike, m: Measurement) -> tuple[Measurement, float]:
    """What the toss's laws see: the filtered state and the encoders' acceleration, or for the
    open-loop toss the nominal model's prediction in their place."""
    fr = cast(FastRun, run.fast)
    nominal = fr.nominal
    if nominal is None:
        return m, fr.accel_meas
    view = dataclasses.replace(
        m, y=nominal.y, y_dot=nominal.y_dot, gripper_velocity=nominal.gripper_velocity
    )
    return view, nominal.accel


def _shape(ctl: ControllerLike, run: RunLike, m: Measurement, accel: float) -> float:
    """The command within the arm's nominal jerk, acceleration and speed limits, from the last
    period's command (an arm refuses or faults on more; gripper.max_jerk, max_speed)."""
    fr = cast(FastRun, run.fast)
    return limit_accel(
        cast(ArmProfile, fr.limits),  # set by begin
        accel,
        ctl.last_accel,
        m.gripper_velocity,
        ctl.p.control_period,
        fr.settings.accel_limit,
    )


def _brake(ctl: ControllerLike, v_w: float, settle_lag: float = 0.0) -> float:
    """Decelerate the gripper to rest at the fast mode's limit, settling over a few periods, or
    over `settle_lag` times the arm's nominal lag where that is longer (at a jerk limit J no
    harder than sqrt(2 J |v|), from which the ramp back to zero takes the rest of the speed)."""
    s = cast(FastSettings, ctl.fast_settings)  # set in fast mode, the only one that runs these
    settle = max(SETTLE_PERIODS * ctl.p.control_period, settle_lag * s.arm_lag)
    v = abs(v_w)
    return -math.copysign(min(s.accel_limit, v / settle, math.sqrt(2.0 * s.jerk_limit * v)), v_w)


def _command(
    ctl: ControllerLike,
    run: RunLike,
    m: Measurement,
    accel: float,
    normal_force: float,
    friction: float,
    clipped: bool = False,
) -> Command:
    # a state_machine.Command, made from the safe hold's (this module cannot import state_machine)
    return dataclasses.replace(
        ctl.safe_hold_command(m),
        accel=accel,
        normal_force=min(max(normal_force, 0.0), ctl.p.max_normal_force),
        friction_force=friction,
        clipped=clipped,
    )


def _clamped(
    ctl: ControllerLike, run: RunLike, m: Measurement, accel: float, at_least: float = 0.0
) -> Command:
    accel = _shape(ctl, run, m, accel)
    f_n = max(ctl.hold_force(accel), at_least)
    return _command(ctl, run, m, accel, f_n, ctl.p.mass * (G + accel))


def _open(ctl: ControllerLike, run: RunLike, m: Measurement, accel: float) -> Command:
    accel = _shape(ctl, run, m, accel)
    f_n = cast(FastRun, run.fast).settings.flight_force
    p = ctl.p
    f = friction_force(f_n, m.y_dot, net_tangential_force(p.mass, accel), p.mu, p.nu, p.epsilon)
    return _command(ctl, run, m, accel, f_n, f)


def measure_arm(run: RunLike, m: Measurement) -> None:
    """The gripper's measured acceleration over the last control period (encoders)."""
    fr = cast(FastRun, run.fast)
    if m.object_valid and m.object_stamp > fr.last_stamp:
        fr.samples += 1
        fr.last_stamp = m.object_stamp
    if math.isfinite(fr.prev_t) and m.t > fr.prev_t:
        fr.accel_meas = (m.gripper_velocity - fr.prev_v) / (m.t - fr.prev_t)
    fr.prev_t, fr.prev_v = m.t, m.gripper_velocity


def revise_filter_input(ctl: ControllerLike, run: RunLike) -> None:
    """The state filter's last input segment with the arm's measured acceleration instead of the
    commanded one (an arm with a gain error or a lag realises another): before the next sample."""
    fr, p = cast(FastRun, run.fast), ctl.p
    if not math.isfinite(fr.input_t):
        return
    f_t = net_tangential_force(p.mass, fr.accel_meas)
    f = friction_force(fr.input_fn, fr.input_ydot, f_t, p.mu, p.nu, p.epsilon)
    # state_machine calls this (and remember_input) only with a filter
    cast(BarStateFilter, run.filter).revise_input(fr.input_t, (f + f_t) / p.mass)


def remember_input(
    ctl: ControllerLike, run: RunLike, m: Measurement, cmd: Command, y_dot: float
) -> None:
    """Keep this step's filter input for its revision; pin the bar at rest once a clamp stopped it.

    The filter's piecewise-constant model cannot stop a bar caught at speed (one period of the
    clamp's friction turns y_dot past zero by more than the Karnopp band), so the stop the clamp
    brings within |y_dot| / (nu F / m - g - a) (the friction's lower bound) is told to it.
    """

    fr, p = cast(FastRun, run.fast), ctl.p
    fr.input_t, fr.input_fn, fr.input_ydot = m.t, cmd.normal_force, y_dot
    if ctl.phase not in (Phase.CATCH, Phase.HOLD) or not math.isfinite(fr.t_clamp):
        return
    f_t = net_tangential_force(p.mass, cmd.accel)
    if abs(f_t) > p.mu * cmd.normal_force:
        return
    decel = _brake_decel_low(ctl, fr, abs(cmd.accel), cmd.normal_force)
    if m.t - fr.t_clamp >= fr.clamp_speed / max(decel, 1e-6) - 1e-9:
        cast(BarStateFilter, run.filter).set_input(m.t, 0.0, AT_REST)
        run.clamped_at_rest = True
        fr.input_t = math.nan
        if fr.pinned != fr.t_clamp:
            # where it stopped the model only bounds: the next frames decide y
            cast(BarStateFilter, run.filter).inflate_position(
                max(2.0 * p.object_state_noise, STOP_SIGMA)
            )
            fr.pinned, fr.samples_at_pin = fr.t_clamp, fr.samples


def settled_frames(run: RunLike) -> int:
    """Camera samples since the filter was told the bar stopped under the last clamp."""
    fr = cast(FastRun, run.fast)
    return fr.samples - fr.samples_at_pin if fr.pinned == fr.t_clamp else -1


def confirmed(run: RunLike, error: float, bounds: tuple[float, ...], frames: int) -> bool:
    """Whether the clamped bar has been watched long enough to decide on `error` (y - y_d): at
    least settle_frames, then until the estimate is confirm_sigmas standard deviations clear of
    each decision bound (a point estimate from two frames is off by a millimetre now and then,
    and near a bound that decides the result), or max_settle_frames."""
    s = cast(FastRun, run.fast).settings
    if frames < s.settle_frames:
        return False
    if frames >= max(s.max_settle_frames, s.settle_frames) or s.confirm_sigmas <= 0.0:
        return True
    margin = s.confirm_sigmas * cast(BarStateFilter, run.filter).y_sigma
    return all(abs(error - b) >= margin for b in bounds)


def accept_bound(ctl: ControllerLike, run: RunLike) -> float:
    """The highest stop above y_d that ends the regrasp without the final approach: within the
    goal tolerance with confirm_sigmas to spare (the cLQR approach from a millimetre above the goal
    overshoots by about as much), at least fast.accept_tolerance."""
    s = cast(FastRun, run.fast).settings
    if s.confirm_sigmas <= 0.0:
        return s.accept_tolerance
    spare = ctl.p.goal_tolerance - s.confirm_sigmas * cast(BarStateFilter, run.filter).y_sigma
    return max(s.accept_tolerance, spare)


# ---- start ---------------------------------------------------------------------------------------
def begin(ctl: ControllerLike, run: RunLike, m: Measurement, limit: TimeLimit) -> Command:
    """Plan the fast regrasp from the first object state; toss or slide."""

    s = cast(FastSettings, ctl.fast_settings)  # set in fast mode, the only one that runs these
    p = ctl.p
    phi = flight_friction_accel(s.flight_force, p.mass, p.nu)
    run.fast = FastRun(settings=s, y_goal=run.y_goal, limit=limit, phi=phi)
    fr = run.fast
    fr.limits = ArmProfile(
        name="nominal",
        description="the arm's nominal limits (gripper.max_jerk, max_speed; fast.accel_limit)",
        max_speed=s.speed_cap,
        max_accel=s.accel_limit,
        max_jerk=s.jerk_limit,
    )
    fr.prev_t, fr.prev_v = m.t, m.gripper_velocity
    if run.y_goal <= m.y:
        return start_slide(ctl, run, m, "fast: downward goal, fast controlled slide")
    latency = max(0.0, m.t - m.object_stamp)
    hi = p.length - max(p.end_margin, 0.5 * (p.length - run.y_goal))
    offset = s.min_offset
    for _ in range(3):  # lambda depends on the flight time, which depends on lambda
        y_catch = min(run.y_goal + offset, hi)
        plan = plan_toss(s, m.y, y_catch, phi)
        spread = catch_offset(
            s, plan, phi, p.object_state_noise, p.object_period, latency, p.control_period
        )
        offset = spread.offset
    y_catch = max(min(run.y_goal + offset, hi), run.y_goal)
    fr.toss = plan_toss(s, m.y, y_catch, phi)
    fr.spread = spread
    if ctl.options.open_loop_toss:
        fr.nominal = NominalToss(
            s, phi, p.control_period, y=m.y, gripper_velocity=m.gripper_velocity
        )
    run.y_catch = y_catch
    fr.stage, fr.t_stage = "push", m.t
    ctl.go(
        m.t,
        Phase.IMPULSE,
        f"fast toss from y_o = {m.y:.4f} m to y_c = {y_catch:.4f} m (lambda = "
        f"{offset * 1e3:.2f} mm from a spread of {spread.sigma * 1e3:.2f} mm): push at "
        f"{s.accel_limit:g} m/s^2 to {fr.toss.release_speed:.3f} m/s; time limit "
        f"{limit.seconds:.4f} s",
    )
    return push(ctl, run, m)


# ---- toss ----------------------------------------------------------------------------------------
def push(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    plan = cast(TossPlan, fr.toss)  # set by begin
    view, accel = _toss_view(run, m)
    # on the measured speed; the arm goes on for about its lag after the command, and while the
    # command ramps down at the jerk limit (+ one period at -A, still clamped, before the jaws open)
    a_up = max(accel, 0.0)
    lead = a_up * s.arm_lag + 0.5 * a_up * s.ramp_time(a_up)
    done = view.gripper_velocity + lead >= plan.release_speed + A * ctl.p.control_period
    if done and not fr.released_cmd:
        fr.released_cmd = True
        fr.t_stage = m.t
    if fr.released_cmd:
        # decelerating, still clamped: open once the arm really decelerates
        if accel < -G - RELEASE_DECEL_MARGIN:
            veto = ctl.flight_vetoed()  # the bus-health gate (RegraspController.set_flight_veto)
            if veto:
                ctl.finish(m.t, Phase.ABORT, veto)
                return ctl.safe_hold_command(m)
            ctl.go(
                m.t,
                Phase.RELEASE_BRAKE,
                f"fast: release at y_w_dot = {m.gripper_velocity:.4f} m/s (plan "
                f"{plan.release_speed:.4f}), jaws open, gripper at -{A:g} m/s^2",
            )
            fr.t_stage = m.t
            return rise(ctl, run, m)
        if m.t - fr.t_stage > 10.0 * s.arm_lag + 20.0 * ctl.p.control_period + s.ramp_time(2 * A):
            ctl.finish(m.t, Phase.ABORT, "fast: the arm does not decelerate after the push")
            return ctl.safe_hold_command(m)
        return _clamped(ctl, run, m, -A)
    if m.t - run.t_start > ctl.p.max_toss_time:
        ctl.finish(m.t, Phase.ABORT, "fast: the push did not reach the release speed in time")
        return ctl.safe_hold_command(m)
    return _clamped(ctl, run, m, A)


def _stop_point(y: float, y_dot: float, decel: float) -> float:
    return y + 0.5 * max(y_dot, 0.0) ** 2 / decel


def rise(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    plan = cast(TossPlan, fr.toss)  # set by begin
    view, _ = _toss_view(run, m)
    # the bar's state after the arm's lag and half the command's ramp to the guidance (it goes on
    # rising at plan.accel meanwhile)
    lead = s.arm_lag + 0.5 * s.ramp_time(A + plan.decel - G - fr.phi)
    y = view.y + view.y_dot * lead + 0.5 * plan.accel * lead * lead
    y_dot = view.y_dot + plan.accel * lead
    switch = _stop_point(y, y_dot, plan.decel) >= run.y_catch
    caught = _catch_check(ctl, run, m)
    if caught is not None:
        return caught
    if switch:
        ctl.go(
            m.t,
            Phase.FREE_FLIGHT,
            f"fast: guidance to y_c = {run.y_catch:.4f} m from y = {m.y:.4f} m, "
            f"y_dot = {m.y_dot:.3f} m/s",
        )
        fr.t_stage = m.t
        return guide(ctl, run, m)
    return _open(ctl, run, m, -A)


def guide(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    caught = _catch_check(ctl, run, m)
    if caught is not None:
        return caught
    view, _ = _toss_view(run, m)
    gap = max(run.y_catch - view.y, 1e-4)
    d = max(view.y_dot, 0.0) ** 2 / (2.0 * gap)
    # relative deceleration d = g + phi + a (the bar rises in open jaws): a = d - g - phi
    a = max(-A, min(A, d - G - fr.phi))
    return _open(ctl, run, m, a)


def _catch_check(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command | None:

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    lead = s.jaw_delay + p.control_period
    reason = ""
    if m.y_dot > p.catch_arm_velocity:
        fr.armed = True  # right at the release y_dot is still ~0: no apex before the bar rose
    # the relative deceleration now: g + phi + the arm's measured acceleration
    decel = G + fr.phi + fr.accel_meas
    if fr.armed and m.y_dot - max(decel, 0.0) * lead <= p.epsilon:
        if ctl.phase == Phase.FREE_FLIGHT or m.y_dot <= p.epsilon:
            reason = f"fast: predicted apex (y_dot = {m.y_dot:.4f} m/s, {lead * 1e3:.1f} ms ahead)"
    # the last moment to stop a rising bar before its end: the jaws clamp after their delay, the
    # arm turns to +A after its own; friction at its lower bound
    v, end = max(m.y_dot, 0.0), p.length - p.end_margin
    grip = _friction_decel_low(ctl, fr) + G  # the clamp on a rising bar: nu f_N / m + g
    ahead = stop_distance(
        v,
        [
            (lead, G + fr.phi + fr.accel_meas),
            (max(s.arm_lag + 0.5 * s.ramp_time(s.accel_limit) - lead, 0.0), grip + fr.accel_meas),
            (math.inf, grip + s.accel_limit),
        ],
    )
    if not reason and not fr.armed and m.y_dot < -p.catch_arm_velocity:
        # it never rose: the arm did not give the rise (far weaker or slower than nominal), and
        # open jaws would let it slide out at the top
        reason = f"fast: the bar falls in the open jaws (y_dot = {m.y_dot:.3f} m/s): catch now"
    if not reason and m.y + ahead >= end:
        reason = f"fast: bar near its bottom end in the jaws (y = {m.y:.4f} m): catch now"
    if not reason and m.t - run.t_start > p.max_toss_time:
        reason = "fast: no apex in energy.max_duration: catch now"
    if not reason:
        return None
    ctl.go(m.t, Phase.CATCH, f"{reason} at y = {m.y:.4f} m: clamp")
    fr.t_stage = fr.t_clamp = m.t
    fr.clamp_speed = abs(m.y_dot)
    fr.notes.append(f"catch at y = {m.y:.5f}, y_dot = {m.y_dot:.4f}")
    return catch(ctl, run, m)


def catch(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    a = _brake(ctl, m.gripper_velocity)
    # held only as long as stopping the bar needs (the gripper's own brake goes on in the slide)
    stop = fr.clamp_speed / max(_brake_decel_low(ctl, fr, abs(a)), 1e-6)
    held = m.t - fr.t_stage >= s.jaw_delay + stop + p.control_period - 1e-9
    bounds = (-p.goal_tolerance, p.goal_tolerance)  # start_slide decides below the goal or not
    if (
        held
        and abs(m.y_dot) <= p.epsilon
        and confirmed(run, m.y - run.y_goal, bounds, settled_frames(run))
    ):
        return start_slide(ctl, run, m, f"fast: caught, at rest at y = {m.y:.4f} m")
    return _clamped(ctl, run, m, a, at_least=s.brake_force)


# ---- slide ---------------------------------------------------------------------------------------
def _brake_decel_low(
    ctl: ControllerLike, fr: FastRun, accel: float, normal_force: float | None = None
) -> float:
    """The relative deceleration of the friction brake at its lower bound (bar light on friction).

    A bar sliding down stops at nu f_N / m - g - a (m y'' = f - m (g + a)); one sliding up (a catch)
    at nu f_N / m + g + a: the smaller of the two is the bound for either.
    """
    return _friction_decel_low(ctl, fr, normal_force) - G - accel


def _friction_decel_low(
    ctl: ControllerLike, fr: FastRun, normal_force: float | None = None
) -> float:
    """The friction brake's own deceleration of the bar at its lower bound, nu f_N / m (nu low,
    the mass high; f_N: fast.brake_force unless given)."""
    s, p = fr.settings, ctl.p
    f_n = s.brake_force if normal_force is None else normal_force
    nu_lo = p.nu * (1.0 - s.friction_uncertainty)
    m_hi = p.mass * (1.0 + s.mass_uncertainty)
    return nu_lo * f_n / m_hi


def start_slide(ctl: ControllerLike, run: RunLike, m: Measurement, why: str) -> Command:

    fr = cast(FastRun, run.fast)
    error = m.y - run.y_goal
    tol = accept_bound(ctl, run)
    if -ctl.p.goal_tolerance <= error <= tol:
        ctl.go(m.t, Phase.HOLD, f"{why}; error {error * 1e3:+.2f} mm: firm hold")
        fr.t_stage = m.t
        return hold(ctl, run, m)
    if error < 0.0:
        ctl.finish(
            m.t,
            Phase.ABORT,
            f"{why}: below the goal by {-error * 1e3:.2f} mm, the slide cannot raise the bar",
        )
        return ctl.safe_hold_command(m)
    p = ctl.p
    fr.slide = plan_slide(fr.settings, error, p.nu * fr.settings.brake_force / p.mass)
    fr.slides += 1
    fr.stage, fr.t_stage = "slide_push", m.t
    ctl.go(
        m.t,
        Phase.SLIDE,
        f"{why}; fast slide of {error * 1e3:.2f} mm: jaws open, gripper to "
        f"{fr.slide.push_speed:.3f} m/s, brake at the friction limit",
    )
    return slide(ctl, run, m)


def slide(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    """Jaws open: push at +A, then decelerate the relative motion with the arm (-A: its
    deceleration is measured, the friction's is not) down to fast.brake_speed, then the friction
    brake, asked for when the bar's stop at the brake's lower bound reaches the goal."""

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    if fr.approach:
        return ctl.phases[Phase.SLIDE].command(ctl, run, m)
    A, dt = s.accel_limit, p.control_period
    v = max(-m.y_dot, 0.0)  # the bar's speed down the jaws
    remaining = m.y - (run.y_goal + STOP_AIM)
    lead = s.jaw_delay
    # the hold keeps the arm still until the bar stops; a lagging arm goes on as it is for a while
    decel = _brake_decel_low(ctl, fr, max(fr.accel_meas, 0.0) if s.arm_lag > 0.0 else 0.0)
    vb = s.brake_speed
    if remaining <= brake_distance(m.y_dot, decel, lead) + v * dt:
        ctl.go(
            m.t,
            Phase.HOLD,
            f"fast: brake at the friction limit at y = {m.y:.4f} m, y_dot = {m.y_dot:.3f} m/s",
        )
        fr.t_stage = fr.t_clamp = m.t
        fr.clamp_speed = v
        return hold(ctl, run, m)
    if m.t - fr.t_stage > p.slide_timeout:
        ctl.finish(m.t, Phase.ABORT, "fast: the slide did not reach the goal in time")
        return ctl.safe_hold_command(m)
    if fr.stage == "slide_push":
        # the state after the arm's lag and half the ramp to -A, still pushing: relative
        # acceleration -(A + g - phi)
        L = s.arm_lag + 0.5 * s.ramp_time(2.0 * A)
        acc = A + G - fr.phi
        v_l = v + acc * L
        rem_l = remaining - v * L - 0.5 * acc * L * L
        back_decel = A - G + fr.phi
        # switch a period early rather than late (a period at this speed is millimetres)
        need = (v_l * v_l - vb * vb) / (2.0 * back_decel) + v_l * dt + 0.5 * acc * dt * dt
        at_brake = brake_distance(-vb, decel, lead) + vb * dt
        fast_enough = m.gripper_velocity >= min(
            cast(SlidePlan, fr.slide).push_speed, s.velocity_limit
        )
        if rem_l - at_brake <= need or fast_enough:
            fr.stage = "slide_back"
    if fr.stage == "slide_push":
        a = A
    elif v > vb:
        a = -A
        # late (the switch is a period at several m/s): the jaws add what the arm cannot, by the
        # nominal friction, re-asked every period from the measured state
        room = remaining - brake_distance(-vb, decel, lead) - vb * dt - v * dt
        extra = (v * v - vb * vb) / (2.0 * room) - (A - G + fr.phi) if room > 0.0 else 0.0
        if extra > 0.0:
            a = _shape(ctl, run, m, a)
            f = p.mass * extra
            f_n = s.flight_force + f / p.nu
            return _command(ctl, run, m, a, f_n, p.nu * f_n)
    else:
        # at the brake speed: hold the bar's speed down the jaws at fast.brake_speed until the
        # brake (a stalled bar would stop above the goal); y'' = phi - g - a for a sliding bar
        k = 1.0 / max(s.arm_lag, 2.0 * dt)
        a = max(-A, min(A, fr.phi - G + k * (vb - v)))
    return _open(ctl, run, m, a)


def hold(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    stop = s.jaw_delay + fr.clamp_speed / max(_brake_decel_low(ctl, fr, 0.0), 1e-6)
    # the arm keeps still while the jaws stop the bar (its braking would ease their deceleration)
    a = 0.0 if m.t - fr.t_clamp < stop else _brake(ctl, m.gripper_velocity, HOLD_SETTLE_LAGS)
    error = m.y - run.y_goal
    if fr.hold_since != ctl.phase_since:
        fr.hold_since, fr.samples_at_hold = ctl.phase_since, fr.samples
    # below the goal, done, or (after a fast stop) the final approach
    bounds = (-p.goal_tolerance, p.goal_tolerance)
    if fr.approach:
        frames = fr.samples - fr.samples_at_hold
    else:
        frames = settled_frames(run)
    settled = (
        ctl.phase_since <= m.t - s.hold_time + 1e-9
        and abs(m.gripper_velocity) <= GRIPPER_REST_SPEED
        and abs(ctl.last_accel) <= s.jerk_limit * p.control_period  # the arm may stop at once
        and confirmed(run, error, bounds, frames)
    )
    if settled:
        if error < -p.goal_tolerance:
            ctl.finish(
                m.t,
                Phase.ABORT,
                f"fast: stopped below the goal at y = {m.y:.4f} m (error {error * 1e3:+.2f} mm)",
            )
            return ctl.safe_hold_command(m)
        if error > accept_bound(ctl, run) and not fr.approach and fr.slides < MAX_FAST_SLIDES:
            # the fast slide's own stop spread goes with its brake speed: a short one lands
            return start_slide(ctl, run, m, f"fast: stopped {error * 1e3:.2f} mm above the goal")
        if error > accept_bound(ctl, run) and not fr.approach:
            fr.approach = True
            ctl.go(
                m.t,
                Phase.SLIDE,
                f"fast: stopped {error * 1e3:.2f} mm above the goal: cLQR final approach",
            )
            fr.t_stage = m.t
            return ctl.phases[Phase.SLIDE].command(ctl, run, m)
        if abs(error) <= p.goal_tolerance:
            ctl.finish(
                m.t, Phase.DONE, f"regrasp done at y = {m.y:.4f} m, error {error * 1e3:+.2f} mm"
            )
            return ctl.safe_hold_command(m)
    return _clamped(ctl, run, m, a, at_least=s.brake_force)


def _open_loop_step(handler: Handler) -> Handler:
    """A toss handler that then moves the open-loop toss's nominal model by this period's
    command (the jaws open from the release on)."""

    def step(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
        cmd = handler(ctl, run, m)
        nominal = cast(FastRun, run.fast).nominal
        if nominal is not None and ctl.phase.name in ("IMPULSE", "RELEASE_BRAKE", "FREE_FLIGHT"):
            nominal.step(cmd.accel, jaws_open=ctl.phase.name != "IMPULSE")
        return cmd

    step.__doc__ = handler.__doc__
    return step


HANDLERS: dict[Phase, Handler] = {
    Phase.IMPULSE: _open_loop_step(push),
    Phase.RELEASE_BRAKE: _open_loop_step(rise),
    Phase.FREE_FLIGHT: _open_loop_step(guide),
    Phase.CATCH: catch,
    Phase.SLIDE: slide,
    Phase.HOLD: hold,
}

__all__ = ["HANDLERS", "FastRun", "begin", "measure_arm", "remember_input", "revise_filter_input"]
