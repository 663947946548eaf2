"""The fast mode's run (`controller.mode: fast`): what it remembers over a regrasp (`FastRun`), its
start (`begin`), what its phase handlers (core/fast_phases.py) share (the commands, the brake, the
arm's measured answer, the filter's input revised to what the arm did, the confirmation of a
stop), and the interfaces it needs of the combined controller and its run (`ControllerLike`,
`RunLike`)."""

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
)
from regrasp_control.core.friction import G, friction_force, net_tangential_force
from regrasp_control.core.messages import Command, Measurement, Phase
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


# Where a clamp stopped a moving bar is known to about this before the camera has seen it, m.
STOP_SIGMA = 1e-3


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
    approaches: int = 0  # final approaches begun again from a clamp above the goal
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


class SlideLike(Protocol):
    """Of the slide's state (phases.SlideState), what the fast hold sets: the bar pinned at rest,
    and a final approach that goes on from a clamp above the goal."""

    clamped_at_rest: bool
    stepping: bool
    rest_since: float
    integral: float


class RunLike(Protocol):
    """What the fast handlers read and write of the regrasp's memory (phases.Run). `fast` is set
    by `begin`, and the handlers run only then (the casts to FastRun below)."""

    fast: FastRun | None
    y_catch: float

    @property
    def slide(self) -> SlideLike: ...

    @property
    def y_goal(self) -> float: ...

    @property
    def t_start(self) -> float: ...

    @property
    def filter(self) -> BarStateFilter | None: ...


class Handler(Protocol):
    """A fast phase handler: the command of this period."""

    def __call__(self, ctl: ControllerLike, run: RunLike, m: Measurement) -> Command: ...


def toss_view(run: RunLike, m: Measurement) -> tuple[Measurement, float]:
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


def shape_accel(ctl: ControllerLike, run: RunLike, m: Measurement, accel: float) -> float:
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


def brake(ctl: ControllerLike, v_w: float, settle_lag: float = 0.0) -> float:
    """Decelerate the gripper to rest at the fast mode's limit, settling over a few periods, or
    over `settle_lag` times the arm's nominal lag where that is longer (at a jerk limit J no
    harder than sqrt(2 J |v|), from which the ramp back to zero takes the rest of the speed)."""
    s = cast(FastSettings, ctl.fast_settings)  # set in fast mode, the only one that runs these
    settle = max(SETTLE_PERIODS * ctl.p.control_period, settle_lag * s.arm_lag)
    v = abs(v_w)
    return -math.copysign(min(s.accel_limit, v / settle, math.sqrt(2.0 * s.jerk_limit * v)), v_w)


def fast_command(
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


def clamped(
    ctl: ControllerLike, run: RunLike, m: Measurement, accel: float, at_least: float = 0.0
) -> Command:
    accel = shape_accel(ctl, run, m, accel)
    f_n = max(ctl.hold_force(accel), at_least)
    return fast_command(ctl, run, m, accel, f_n, ctl.p.mass * (G + accel))


def open_jaws(ctl: ControllerLike, run: RunLike, m: Measurement, accel: float) -> Command:
    accel = shape_accel(ctl, run, m, accel)
    f_n = cast(FastRun, run.fast).settings.flight_force
    p = ctl.p
    f = friction_force(f_n, m.y_dot, net_tangential_force(p.mass, accel), p.mu, p.nu, p.epsilon)
    return fast_command(ctl, run, m, accel, f_n, f)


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
    decel = brake_decel_low(ctl, fr, abs(cmd.accel), cmd.normal_force)
    if m.t - fr.t_clamp >= fr.clamp_speed / max(decel, 1e-6) - 1e-9:
        cast(BarStateFilter, run.filter).set_input(m.t, 0.0, AT_REST)
        run.slide.clamped_at_rest = True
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
def stop_point(y: float, y_dot: float, decel: float) -> float:
    return y + 0.5 * max(y_dot, 0.0) ** 2 / decel


# ---- slide ---------------------------------------------------------------------------------------
def brake_decel_low(
    ctl: ControllerLike, fr: FastRun, accel: float, normal_force: float | None = None
) -> float:
    """The relative deceleration of the friction brake at its lower bound (bar light on friction).

    A bar sliding down stops at nu f_N / m - g - a (m y'' = f - m (g + a)); one sliding up (a catch)
    at nu f_N / m + g + a: the smaller of the two is the bound for either.
    """
    return friction_decel_low(ctl, fr, normal_force) - G - accel


def friction_decel_low(
    ctl: ControllerLike, fr: FastRun, normal_force: float | None = None
) -> float:
    """The friction brake's own deceleration of the bar at its lower bound, nu f_N / m (nu low,
    the mass high; f_N: fast.brake_force unless given)."""
    s, p = fr.settings, ctl.p
    f_n = s.brake_force if normal_force is None else normal_force
    nu_lo = p.nu * (1.0 - s.friction_uncertainty)
    m_hi = p.mass * (1.0 + s.mass_uncertainty)
    return nu_lo * f_n / m_hi


__all__ = [
    "FastRun",
    "ControllerLike",
    "RunLike",
    "PhaseLike",
    "Handler",
    "measure_arm",
    "remember_input",
    "revise_filter_input",
]
