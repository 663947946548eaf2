"""The draws of a sweep: (start, goal) pairs across the bar and, per run, a plant that differs from
the controller's nominal model and a camera model. All from one seed, so every controller of a sweep
sees the same draws and a sweep can be repeated exactly."""

from __future__ import annotations

import math
import random
from dataclasses import asdict, dataclass

from regrasp_common.config import ConfigError

# The bar's (mass, friction) and the camera's (latency, rate): each true value is the nominal one
# the controller is told times 1 + U(-e, e). The arm's and the jaws' figures are drawn by the
# plants themselves (realism.tolerances), from the run's seed.
MISMATCH_KEYS = ("mass", "mu", "nu", "latency", "camera_rate")
# Starts and goals are drawn this far inside the bar's ends, beyond supervision.end_margin, so that
# a draw is a task the controller accepts (m).
DRAW_MARGIN = 0.02


@dataclass(frozen=True)
class Mismatch:
    """Largest relative errors of the plant against the controller's model: true = nominal (1 +
    U(-e, e))."""

    mass: float = 0.0
    mu: float = 0.0
    nu: float = 0.0
    latency: float = 0.0  # the camera's latency
    camera_rate: float = 0.0  # the camera's frame rate (its clock against the nominal rate)


def parse_mismatch(text: str | None) -> Mismatch:
    """'mass=0.3,mu=0.2,nu=0.2' -> Mismatch; ConfigError naming a bad entry."""
    if not text:
        return Mismatch()
    values = {}
    for part in text.split(","):
        key, sep, val = part.strip().partition("=")
        key = key.strip()
        if not sep or key not in MISMATCH_KEYS:
            raise ConfigError(
                f"--mismatch entry {part.strip()!r}: expected KEY=VALUE with KEY one of "
                f"{', '.join(MISMATCH_KEYS)}"
            )
        try:
            v = float(val)
        except ValueError:
            raise ConfigError(f"--mismatch {key}={val!r}: not a number") from None
        if not (math.isfinite(v) and 0.0 <= v < 1.0):
            raise ConfigError(f"--mismatch {key}={v!r}: a relative error must be in [0, 1)")
        values[key] = v
    return Mismatch(**values)


@dataclass(frozen=True)
class Draw:
    """One run's task and world: what every controller of the sweep is run on."""

    index: int
    y0: float
    y_goal: float
    mass: float  # the true bar's mass, kg
    mu: float  # true static friction coefficient
    nu: float  # true sliding coefficient (never above mu)
    noise_y: float  # camera noise on y, m
    camera_rate: float  # Hz, the plant's camera (the controller is told camera.rate)
    latency: float  # s, the plant's camera (the controller is told camera.latency)
    seed: int  # seed of this run's camera noise
    # the released velocity's factor (a toss that falls short or goes long; the controller is not
    # told): 1 + U(-toss_error, toss_error), drawn from its own stream so the other draws stay
    toss_scale: float = 1.0

    def as_row(self) -> dict:
        return asdict(self)


def draw_runs(
    cfg,
    n: int,
    seed: int,
    mismatch: Mismatch,
    noise_y: float,
    camera_rate: float,
    latency: float,
    toss_error: float = 0.0,
) -> list[Draw]:
    """n draws: y0 and y_goal uniform in [DRAW_MARGIN, L - DRAW_MARGIN], the plant per
    `mismatch`."""
    if not (isinstance(n, int) and n >= 1):
        raise ConfigError(f"--n {n!r}: must be an integer >= 1")
    L = cfg.bar.length
    lo, hi = DRAW_MARGIN, L - DRAW_MARGIN
    if not hi > lo:
        raise ConfigError(
            f"bar.length = {L} m leaves no room for draws {DRAW_MARGIN} m inside its ends"
        )
    if not (math.isfinite(toss_error) and 0.0 <= toss_error < 1.0):
        raise ConfigError(f"--toss-error {toss_error!r}: a relative error must be in [0, 1)")
    rng = random.Random(seed)
    toss_rng = random.Random(f"toss-{seed}")
    camera_rng = random.Random(f"camera-{seed}")  # its own stream: the bar's draws stay
    m0, mu0, nu0 = cfg.bar.mass, cfg.friction.mu, cfg.friction.nu
    out = []
    for i in range(n):
        y0, yd = rng.uniform(lo, hi), rng.uniform(lo, hi)
        mass = m0 * (1.0 + rng.uniform(-mismatch.mass, mismatch.mass))
        mu = mu0 * (1.0 + rng.uniform(-mismatch.mu, mismatch.mu))
        nu = min(
            nu0 * (1.0 + rng.uniform(-mismatch.nu, mismatch.nu)), mu
        )  # sliding never beats sticking
        u_latency, u_rate = camera_rng.uniform(-1.0, 1.0), camera_rng.uniform(-1.0, 1.0)
        out.append(
            Draw(
                index=i,
                y0=y0,
                y_goal=yd,
                mass=mass,
                mu=mu,
                nu=nu,
                noise_y=noise_y,
                camera_rate=camera_rate * (1.0 + mismatch.camera_rate * u_rate),
                latency=latency * (1.0 + mismatch.latency * u_latency),
                seed=rng.randrange(2**31),
                toss_scale=1.0 + toss_rng.uniform(-toss_error, toss_error) if toss_error else 1.0,
            )
        )
    return out


__all__ = ["Mismatch", "parse_mismatch", "Draw", "draw_runs", "MISMATCH_KEYS", "DRAW_MARGIN"]
