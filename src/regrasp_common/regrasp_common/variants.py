"""The controller variants: one table of the switches that tell the paper's algorithm as printed,
its strongest honest reading, the project's controller and an open-loop toss apart.

A leaf module (it imports nothing of ours): the config's `controller.variant`, the CLI's
`--controller` choices, the sweep's controllers and the state machine all read this table.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass


@dataclass(frozen=True)
class ControllerOptions:
    """Variant switches, so one runner can run the paper's algorithm, the project's, or an open-loop
    toss."""

    name: str
    hold_force_as_printed: bool = False  # eq. (9) with the printed sign slip
    hold_safety_factor: float | None = None  # None: gripper.hold_safety_factor of the config
    one_sided_catch: bool = (
        True  # catch at the first y_dot <= eps after the apex (else |y_dot| <= eps)
    )
    compensate_toss_loss: bool = True  # raise E'_d by the flight and braking losses
    discrete_lqr: bool = True  # gains for the object-state period (else the continuous ones)
    terminal_hold: bool = True  # end the slide with a firm static hold and DONE
    open_loop_toss: bool = False  # a fixed release velocity from the nominal model, no energy law
    # In the slide the gripper is at rest, so the bar can only slide down or stick: a measured y_dot
    # > eps is noise and f_N is taken from the static branch of (7), not cut to the f_min floor.
    slide_up_is_noise: bool = True
    predict_latency: bool = True  # advance (y, y_dot) by y_dot (t - stamp) in the slide
    # (y, y_dot) from the controller's Kalman filter on the camera's y and its own inputs
    # (estimator.py) instead of the tracker's differentiated y_dot, from the start of the regrasp
    # on.
    filter_state: bool = True
    slide_integral: bool = True  # integral action on y - y_d while the bar sticks above the goal
    goal_clamp: bool = True  # clamp (HOLD) the moment the bar is about to pass below y_d
    scale_energy_gain: bool = (
        True  # Gamma raised to energy.min_pump_rate / (E'_d - E_o) for small tosses
    )
    release_on_stall: bool = True  # release when the rise stalls within energy.stall_band of E'_d
    # Toss again (recovery.max_tosses) when a catch lands below the goal, the bar comes to rest
    # below it or a toss is cut short; split a rise beyond the arm's speed limit into several
    # tosses (core/toss_plan.py). Off: the paper's single toss.
    retoss: bool = True
    # The slide's friction model, the hold force and the next toss use the online nu/m and mu/m
    # estimates (core/online_estimation.py; they are estimated and reported either way).
    use_estimates: bool = True
    # A real arm answers late and not exactly (core/arm_observer.py): fit its delay and gain while
    # the gripper accelerates, and let the energy law, the release and the brake act on the speed
    # the gripper will have once the commands already sent have acted (a Smith predictor).
    predict_arm: bool = True
    # Open the jaws at the release only once the arm really brakes (by the fitted delay, and its
    # measured acceleration turned negative), holding the bar until then: a late arm would
    # otherwise go on accelerating with the jaws open and the bar would slide down in them.
    release_on_braking: bool = True
    # The goal clamp allows for the camera's latency: what the filter predicts over the newest
    # sample's age with the nominal model may be off by a share of y_dot * age (a mass or friction
    # error); clamp that much early.
    latency_margin: bool = True
    # A bar held short above the goal after the hold (an early clamp) slides on from there.
    resume_slide: bool = True
    # In flight, a bar sliding down in the open jaws towards its top end is caught before it leaves
    # them (as one rising towards its bottom end is).
    catch_at_top_end: bool = True
    # The impulse (18) lasts until the gripper rises (at half the speed delta x
    # energy.impulse_duration it gives an ideal arm): an arm whose command cycle or delay is longer
    # than the impulse never sees it, and (14) keeps y_w_dot = 0 for ever.
    impulse_until_moving: bool = True
    # The goal clamp learns where it leaves the bar: a hold short above y_d (the slide resumes)
    # or past it (a re-toss) moves the next clamp of the regrasp by that error.
    learn_clamp: bool = True
    # The state filter's validation gate (estimator.OUTLIER_GATE): a camera sample far off the
    # prediction (a false detection) is refused, unless the next ones say the same.
    reject_outliers: bool = True
    # The hold judges where the clamp left the bar on camera samples taken after the clamp (their
    # median), not on the filter's guess over the camera's blind window (hold_phase.Hold).
    measured_hold: bool = True
    # A resumed slide is a free-fall pulse of the open jaws timed from the measured distance to
    # y_d, its timing learned pulse by pulse (slide_phase.Slide.pulse), instead of the cLQR again.
    stepped_approach: bool = True
    # After the release the gripper brakes faster than g until it is nearly at rest (a brake
    # settled over a late arm's delay is slower than g, and the bar hardly leaves the jaws).
    separating_brake: bool = True
    # The tosses' learned efficiency is a line, achieved = e * planned - loss, once two tosses of
    # different sizes tell the loss (core/toss_plan.TossEfficiency), and the bar-end cap bounds
    # the expected catch rather than the energy's aim.
    learn_toss_loss: bool = True


# The paper's algorithm as printed: every switch of the project's controller off.
_PAPER = ControllerOptions(
    name="paper",
    hold_force_as_printed=True,
    hold_safety_factor=1.0,
    one_sided_catch=False,
    compensate_toss_loss=False,
    discrete_lqr=False,
    terminal_hold=False,
    slide_up_is_noise=False,
    predict_latency=False,
    filter_state=False,
    slide_integral=False,
    goal_clamp=False,
    scale_energy_gain=False,
    release_on_stall=False,
    retoss=False,
    use_estimates=False,
    predict_arm=False,
    release_on_braking=False,
    latency_margin=False,
    resume_slide=False,
    catch_at_top_end=False,
    impulse_until_moving=False,
    learn_clamp=False,
    reject_outliers=False,
    measured_hold=False,
    stepped_approach=False,
    separating_brake=False,
    learn_toss_loss=False,
)

# The strongest honest reading of the paper: eq. (9) with its sign fixed (and the files' safety
# factor, as "f_N >=" allows), and a catch that works at camera rates (the first sample with
# y_dot <= epsilon after the apex, instead of |y_dot| <= epsilon, which a 60-200 Hz camera steps
# over). Everything else as printed: continuous gains, cLQR forever, no filter.
_PAPER_FIXED = dataclasses.replace(
    _PAPER,
    name="paper_fixed",
    hold_force_as_printed=False,
    hold_safety_factor=None,
    one_sided_catch=True,
)

PRESETS: dict[str, ControllerOptions] = {
    "paper": _PAPER,
    "paper_fixed": _PAPER_FIXED,
    # paper_fixed with the cLQR's gains designed for the camera's period (the discrete-time LQR):
    # the paper's toss and catch with a slide that is stable when sampled, so a table tells the
    # toss's failures from those of the continuous gains at 60-200 Hz.
    "paper_fixed_dlqr": dataclasses.replace(
        _PAPER_FIXED, name="paper_fixed_dlqr", discrete_lqr=True
    ),
    "regrasp": ControllerOptions(name="regrasp"),
    "open_loop": ControllerOptions(name="open_loop", open_loop_toss=True),
}


# The variants' names, in the table's order.
VARIANTS: tuple[str, ...] = tuple(PRESETS)


def controller_options(name: str) -> ControllerOptions:
    """The switches of variant `name`; ValueError naming it when there is no such variant."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(
            f"controller variant {name!r} is not one of {', '.join(PRESETS)}"
        ) from None


def replace_options(options: ControllerOptions, **changes) -> ControllerOptions:
    """A copy of `options` with some switches changed (a node's override)."""
    return dataclasses.replace(options, **changes)


__all__ = ["ControllerOptions", "PRESETS", "VARIANTS", "controller_options", "replace_options"]
