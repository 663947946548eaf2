"""The clipped LQR of the slide (Section 4.2): eqs. (19)-(28).

The relative joint linearised at x_d = (y_d, 0) with f_d = m g is x_e' = A x_e + B f_e with
A = [[0, 1], [0, 0]], B = [0, 1/m]^T (eqs. (20)-(21)). The gains come from scipy's Riccati
solvers, the ones python-control's `lqr`/`dlqr(method='scipy')` call (test/control checks that both
give the same K; importing python-control costs a node about 3.5 s of start-up, scipy.linalg 0.4 s):
continuous time as in the paper, or discrete time for the period at which the object state actually
arrives (the camera's), since a 200 Hz loop cannot realise the continuous design's fast pole for
stiff weights.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm, solve_continuous_are, solve_discrete_are

from regrasp_control.core.friction import G, normal_force_for_friction

if TYPE_CHECKING:
    import numpy.typing as npt


def joint_model(mass: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(A, B) of eq. (21)."""
    if not mass > 0.0:
        raise ValueError(f"mass must be > 0 kg, got {mass!r}")
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0 / mass]])


def _check_weights(q: Iterable[float], r: float) -> tuple[np.ndarray, float]:
    q = [float(v) for v in q]
    if len(q) != 2 or min(q) < 0.0:
        raise ValueError(f"Q = diag{tuple(q)} must have two non-negative weights")
    if q[0] <= 0.0:
        raise ValueError(f"Q[0] = {q[0]} must be > 0: without a position weight the gain k1 is 0")
    if not r > 0.0:
        raise ValueError(f"R = {r!r} must be > 0")
    return np.diag(q), float(r)


def lqr_gains(mass: float, q: Iterable[float], r: float) -> np.ndarray:
    """K of eq. (23) for the continuous-time joint (20)-(21): K = R^-1 B^T P, with P the
    stabilising solution of the continuous algebraic Riccati equation."""
    A, B = joint_model(mass)
    Q, R = _check_weights(q, r)
    P: npt.NDArray[np.float64] = solve_continuous_are(A, B, Q, np.array([[R]]))  # scipy: untyped
    return (B.T @ P / R).reshape(2)


def zero_order_hold(A: np.ndarray, B: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of x' = A x + B u sampled with the input held for `period`: the exponential of
    [[A, B], [0, 0]] T."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * period)
    return E[:n, :n], E[:n, n:]


def discrete_lqr_gains(mass: float, q: Iterable[float], r: float, period: float) -> np.ndarray:
    """K for the joint sampled with a zero-order hold at `period`, weights Q T and R T (the same
    cost).

    The state is sampled and the force held for one period, so this is the design for a loop that
    gets a new (y, y_dot) once per camera frame.
    """
    if not period > 0.0:
        raise ValueError(f"period must be > 0 s, got {period!r}")
    Ad, Bd = zero_order_hold(*joint_model(mass), period)
    Q, R = _check_weights(q, r)
    Qd, Rd = Q * period, np.array([[R * period]])
    P = solve_discrete_are(Ad, Bd, Qd, Rd)
    # K = (R + B^T P B)^-1 B^T P A
    return np.linalg.solve(Rd + Bd.T @ P @ Bd, Bd.T @ P @ Ad).reshape(2)


def closed_loop_matrix(mass: float, gains: npt.ArrayLike) -> np.ndarray:
    """A - B K of eq. (29)."""
    A, B = joint_model(mass)
    K: npt.NDArray[np.float64] = np.asarray(gains, dtype=float).reshape(1, 2)
    return A - B @ K


def closed_loop_eigenvalues(mass: float, gains: npt.ArrayLike) -> np.ndarray:
    return np.sort(np.linalg.eigvals(closed_loop_matrix(mass, gains)).real)


def sampled_spectral_radius(mass: float, gains: npt.ArrayLike, period: float) -> float:
    """Spectral radius of the linear loop when the gains act on samples held for `period` (< 1:
    stable)."""
    Ad, Bd = zero_order_hold(*joint_model(mass), period)
    Acl = Ad - Bd @ np.asarray(gains, dtype=float).reshape(1, 2)
    return float(max(abs(np.linalg.eigvals(Acl))))


@dataclass(frozen=True)
class ClippedLqr:
    """f* of eq. (26), the region of attraction (27), the clipped law (28) and its normal force via
    (7)."""

    mass: float
    k1: float
    k2: float
    y_goal: float
    f_min: float
    mu: float
    nu: float
    epsilon: float
    max_normal_force: float

    def __post_init__(self) -> None:
        if not (self.k1 > 0.0 and self.k2 > 0.0):
            raise ValueError(f"cLQR gains must be > 0, got K = ({self.k1!r}, {self.k2!r})")

    @property
    def f_goal(self) -> float:
        """f_d = m g: the friction that holds the bar at rest at y_d."""
        return self.mass * G

    def optimal_force(self, y: float, y_dot: float) -> float:
        """f* = -K (x - x_d) + f_d: eq. (26)."""
        return -self.k1 * (y - self.y_goal) - self.k2 * y_dot + self.f_goal

    def in_region(self, y: float, y_dot: float) -> bool:
        """Eq. (27): y_dot <= (f_d - k1 (y - y_d)) / k2, i.e. f* >= 0."""
        return y_dot <= (self.f_goal - self.k1 * (y - self.y_goal)) / self.k2

    def force(self, y: float, y_dot: float) -> tuple[float, bool]:
        """(f, clipped) of eq. (28): f* inside the region of attraction, else f_min."""
        if self.in_region(y, y_dot):
            return self.optimal_force(y, y_dot), False
        return self.f_min, True

    def normal_force(self, f: float, y_dot: float) -> float:
        """The f_N that realises f through (7), never below the one giving f_min, never above the
        jaws' limit."""
        floor = self.f_min / self.nu
        f_n = normal_force_for_friction(f, y_dot, self.mu, self.nu, self.epsilon, f_n_floor=floor)
        return min(f_n, self.max_normal_force)
