"""Toss plans: how many tosses a regrasp needs within the arm's limits, and the re-toss decision.

The semi-active joint only dissipates: with the gripper at rest the bar can only slide down in the
jaws, so y (the bar's top end above the jaws, docs/architecture.md) only decreases in the slide.
A toss is the only way to raise y. One toss of release speed v rises, relative to a gripper that
brakes at b after the release while the bar decelerates at g + f_min/m (energy.release_velocity),

    rise(v) = v^2 (1 / (2 (g + f_min/m)) - 1 / (2 b)),

so an arm whose gripper is limited to v_max (and to b by its acceleration limit) gives at most
rise(margin v_max) per toss: a Franka-like arm, 1.7 m/s and 13 m/s^2, about 21 mm at a 0.9 margin,
since its gripper travels v^2/2b up while it brakes. A longer distance is split into equal tosses
planned up front (`plan_tosses`), each caught where the next starts and the last caught at
y'_d = y_d + lambda; a goal that no sequence within recovery.max_tosses can reach is refused with
the reason. When a catch lands where the slide cannot reach the goal (below y_d), or a toss is cut
short, the controller plans again from where the bar is (`replan`), while tosses are left.

`TossEfficiency` learns, from each toss, the ratio of the rise achieved to the rise planned (a
heavier bar, a slow arm, a lost frame at the apex: the controller does not know which) and the next
toss aims for the remaining distance divided by it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from regrasp_control.core.friction import G

# The learned toss efficiency (achieved / planned rise) is kept inside these bounds: a catch that
# tells less is a measurement fault, not the arm.
MIN_EFFICIENCY = 0.3
MAX_EFFICIENCY = 2.0
# An intermediate toss whose rise would be below this is merged into its neighbours (m).
MIN_TOSS_RISE = 0.002
# TossEfficiency.affine: the planned rises must differ by this much (m) for a line through them.
AFFINE_MIN_SPREAD = 0.01


def rise_per_v2(mass: float, f_min: float, brake_accel: float) -> float:
    """Relative rise of the bar per (release speed)^2: 1/(2(g + f_min/m)) - 1/(2b), s^2/m."""
    decel = G + f_min / mass
    if not brake_accel > decel:
        return 0.0
    return 0.5 / decel - (0.5 / brake_accel if math.isfinite(brake_accel) else 0.0)


def toss_rise(speed: float, mass: float, f_min: float, brake_accel: float) -> float:
    """The bar's rise relative to the jaws for a release at `speed` (release_velocity inverted)."""
    return speed * speed * rise_per_v2(mass, f_min, brake_accel)


@dataclass(frozen=True)
class TossLimits:
    """What the controller knows of the arm and the bar for planning tosses (nominal values)."""

    mass: float
    f_min: float
    brake_accel: float
    max_speed: float = math.inf  # gripper speed limit, m/s
    speed_margin: float = 0.9  # a planned release uses at most this fraction of max_speed

    @property
    def max_rise(self) -> float:
        """The highest rise one toss can plan, m (inf without a speed limit)."""
        k = rise_per_v2(self.mass, self.f_min, self.brake_accel)
        if k <= 0.0:
            return 0.0
        if not math.isfinite(self.max_speed):
            return math.inf
        return toss_rise(
            self.speed_margin * self.max_speed, self.mass, self.f_min, self.brake_accel
        )


@dataclass(frozen=True)
class TossPlan:
    """The catch points of the tosses still to do (the last: the slide's start), or a refusal."""

    y_start: float
    catches: tuple[float, ...]
    reason: str  # why this plan (or, when `catches` is empty and `refused`, why none)
    refused: bool = False

    @property
    def tosses(self) -> int:
        return len(self.catches)


def plan_tosses(
    y_start: float, y_catch: float, limits: TossLimits, max_tosses: int, efficiency: float = 1.0
) -> TossPlan:
    """Split the rise from y_start to y_catch into the fewest equal tosses within `limits`.

    `efficiency` (achieved / planned rise, learned) shrinks what one toss may plan to reach: a toss
    is planned for (its share of the rise) / efficiency, and that must stay within max_rise.
    Refused (with the reason) when more than `max_tosses` tosses would be needed or no toss can
    separate the bar from the braking gripper.
    """
    if not max_tosses >= 1:
        return TossPlan(
            y_start, (), f"no tosses allowed (recovery.max_tosses = {max_tosses})", True
        )
    d = y_catch - y_start
    if d <= 0.0:
        return TossPlan(y_start, (), "no toss needed: the catch point is not above the start")
    eff = min(MAX_EFFICIENCY, max(MIN_EFFICIENCY, efficiency))
    h = limits.max_rise * eff  # what one toss can achieve, planned at max_rise
    if h <= 0.0:
        decel = G + limits.f_min / limits.mass
        return TossPlan(
            y_start,
            (),
            f"no toss can separate the bar from the jaws: braking at gripper.brake_accel = "
            f"{limits.brake_accel} m/s^2 is not faster than the bar's {decel:.3f} m/s^2",
            True,
        )
    n = 1 if not math.isfinite(h) else max(1, math.ceil(d / h - 1e-9))
    if n > 1 and d / n < MIN_TOSS_RISE:
        n = max(1, math.floor(d / MIN_TOSS_RISE))
    if n > max_tosses:
        return TossPlan(
            y_start,
            (),
            f"the rise of {d:.4f} m from y = {y_start:.4f} m needs {n} tosses of at most "
            f"{h:.4f} m (gripper.max_speed {limits.max_speed} m/s x recovery.speed_margin "
            f"{limits.speed_margin}, braking at {limits.brake_accel} m/s^2), more than the "
            f"{max_tosses} left (recovery.max_tosses)",
            True,
        )
    catches = tuple(y_start + d * (k + 1) / n for k in range(n))
    why = (
        "one toss"
        if n == 1
        else f"{n} tosses of {d / n:.4f} m (one toss can rise at most {h:.4f} m within the arm's "
        f"speed limit)"
    )
    return TossPlan(y_start, catches, why)


def planned_rise(y_start: float, y_catch: float, efficiency: float, loss: float = 0.0) -> float:
    """The rise a toss is aimed at so that, at the learned efficiency and loss, it reaches y_catch:
    (y_catch - y_start + loss) / efficiency."""
    eff = min(MAX_EFFICIENCY, max(MIN_EFFICIENCY, efficiency))
    return max(0.0, y_catch - y_start + max(loss, 0.0)) / eff


@dataclass
class TossRecord:
    """One toss as the controller saw it (camera y), for the status and the summary."""

    index: int  # 1-based
    t_start: float
    y_start: float
    y_target: float  # where it was meant to be caught
    aim: float  # the catch point the energy law was given (y_start + planned rise)
    t_release: float = math.nan
    y_apex: float = math.nan  # highest y seen in flight
    t_catch: float = math.nan
    y_catch: float = math.nan  # y when the clamp closed
    y_caught: float = math.nan  # y after the catch clamp (the bar at rest)
    cut_short: str = ""  # why the toss ended early ("" when it did not)

    def as_dict(self) -> dict[str, int | float | str]:
        return {
            "index": self.index,
            "t_start": self.t_start,
            "y_start": self.y_start,
            "y_target": self.y_target,
            "aim": self.aim,
            "t_release": self.t_release,
            "y_apex": self.y_apex,
            "t_catch": self.t_catch,
            "y_catch": self.y_catch,
            "y_caught": self.y_caught,
            "cut_short": self.cut_short,
        }


@dataclass
class TossEfficiency:
    """Achieved / planned rise over the tosses so far (a running geometric mean, bounded).

    With `affine` and two tosses of different planned rises, achieved = value * planned - loss
    instead (a least-squares line, loss >= 0): a late arm loses about the same few centimetres of
    every toss while its brake ramps up, which a ratio alone charges to the short tosses in full.
    """

    value: float = 1.0
    samples: int = 0
    history: list[float] = field(default_factory=list)
    affine: bool = False
    loss: float = 0.0  # m
    pairs: list[tuple[float, float]] = field(default_factory=list)

    def update(self, planned: float, achieved: float) -> float:
        if planned > MIN_TOSS_RISE and math.isfinite(achieved):
            r = min(MAX_EFFICIENCY, max(MIN_EFFICIENCY, achieved / planned))
            self.history.append(r)
            self.pairs.append((planned, achieved))
            self.samples += 1
            # geometric mean: a toss that went 0.5 and one that went 2.0 cancel
            self.value = math.exp(sum(math.log(x) for x in self.history) / len(self.history))
            self.loss = 0.0
            if self.affine:
                self._fit_line()
        return self.value

    def _fit_line(self) -> None:
        n = len(self.pairs)
        if n < 2:
            return
        mp = sum(p for p, _ in self.pairs) / n
        ma = sum(a for _, a in self.pairs) / n
        spp = sum((p - mp) ** 2 for p, _ in self.pairs)
        if spp < (AFFINE_MIN_SPREAD**2) / 2.0:
            return  # planned rises too alike to tell a loss from a ratio
        e = sum((p - mp) * (a - ma) for p, a in self.pairs) / spp
        loss = e * mp - ma
        if MIN_EFFICIENCY <= e <= MAX_EFFICIENCY and loss > 0.0:
            self.value, self.loss = e, loss


def below_reach(y: float, y_goal: float, tolerance: float) -> bool:
    """The slide cannot reach the goal from y: the bar is below y_d by more than `tolerance`."""
    return y < y_goal - tolerance


__all__ = [
    "TossLimits",
    "TossPlan",
    "TossRecord",
    "TossEfficiency",
    "plan_tosses",
    "planned_rise",
    "rise_per_v2",
    "toss_rise",
    "below_reach",
    "MIN_EFFICIENCY",
    "MAX_EFFICIENCY",
]
