"""Friction of the semi-active linear joint between the jaws and the bar: eqs. (5)-(9).

Sign convention (docs/architecture.md): y is the bar's top end above the jaws' contact point, so y
grows when the bar moves up relative to the jaws; f is the friction force of the jaws on the bar,
positive upward; a is the gripper's vertical acceleration, positive upward; g > 0. The bar's
relative motion is then  m y'' = f - m (g + a)  (eq. (4) when a = 0), and the net force on the
relative joint without friction is  f_t = -m (g + a).
"""

from __future__ import annotations

import math

from regrasp_common.physics import G as G  # re-exported: the core's modules take g from here


def _sgn(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def net_tangential_force(mass: float, accel: float) -> float:
    """f_t: the force on the relative joint other than friction, -m (g + a)."""
    return -mass * (G + accel)


def friction_force(
    normal_force: float, y_dot: float, f_t: float, mu: float, nu: float, epsilon: float
) -> float:
    """The friction force f(f_N) of eq. (7) with the Karnopp band |y_dot| <= epsilon.

    Inside the band the friction balances the net force f_t when the static limit mu f_N allows it,
    otherwise it is mu f_N against f_t; outside the band it is nu f_N against y_dot.
    """
    if normal_force < 0.0:
        raise ValueError(f"normal force must be >= 0 N, got {normal_force!r}")
    if abs(y_dot) <= epsilon:
        limit = mu * normal_force
        if abs(f_t) <= limit:
            return -f_t
        return -limit * _sgn(f_t)
    return -nu * normal_force * _sgn(y_dot)


def is_dissipative(f: float, y_dot: float) -> bool:
    """The dissipative constraint (8), f y_dot < 0, relaxed to <= 0 so that f = 0 or y_dot = 0
    pass."""
    return f * y_dot <= 0.0


def no_slip_normal_force(
    mass: float, accel: float, mu: float, safety_factor: float = 1.0, as_printed: bool = False
) -> float:
    """The normal force that keeps the bar fixed in the jaws while the gripper accelerates at a: eq.
    (9).

    Holding the bar needs f = m (g + a) (from m y'' = f - m (g + a) with y'' = 0), so
    f_N >= m |a + g| / mu. The paper prints |m a - m g| / mu, which is this with the sign of g
    slipped (with y up and gravity down the weight and the inertial force add while accelerating
    upward): at a = delta = 10 m/s^2 the printed form gives 0.04 N for the 0.156 kg bar instead of
    3.6 N and the bar slides out. `as_printed=True` gives the printed form, for the `paper`
    controller variant only.
    """
    if mass <= 0.0 or mu <= 0.0:
        raise ValueError(f"mass and mu must be > 0, got mass={mass!r}, mu={mu!r}")
    if safety_factor < 1.0:
        raise ValueError(f"safety factor must be >= 1, got {safety_factor!r}")
    lever = (accel - G) if as_printed else (accel + G)
    return safety_factor * mass * abs(lever) / mu


def clamp_force(
    mass: float,
    accel: float,
    mu: float,
    safety_factor: float = 1.0,
    *,
    floor: float = 0.0,
    ceiling: float = math.inf,
    as_printed: bool = False,
    scale: float = 1.0,
) -> float:
    """The clamp of eq. (9) as the jaws can give it: the no-slip force at a (times `scale`, >= 1,
    when an estimate says the nominal model is short), at least `floor` (a phase's least clamp), at
    most `ceiling` (gripper.max_normal_force). The one place where the holding force gets its floor
    and its ceiling."""
    f_n = no_slip_normal_force(mass, accel, mu, safety_factor, as_printed) * scale
    return min(max(f_n, floor), ceiling)


def normal_force_for_friction(
    f: float, y_dot: float, mu: float, nu: float, epsilon: float, f_n_floor: float = 0.0
) -> float:
    """The normal force that realises the friction force f through eq. (7).

    Inside the band the static coefficient applies (f_N = |f| / mu); outside it the sliding one
    (f_N = |f| / nu) and only a force against y_dot can be realised (constraint (8)): a force that
    would push along the motion gets the floor f_n_floor instead. The result is never negative.
    """
    if abs(y_dot) <= epsilon:
        return max(abs(f) / mu, f_n_floor)
    if f * y_dot > 0.0:  # would do positive work: not realisable by a semi-active joint
        return f_n_floor
    return max(abs(f) / nu, f_n_floor)
