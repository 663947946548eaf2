"""Models of real parts for the plants (ROS-free): the camera's frames, the jaws' force, the bar.

They act on the plant and the sensors only; a controller is never told of them. The figures come
from the config's `realism` section (regrasp_common.sections.realism), each with its own switch;
docs/hardware_models.md gives their sources.

- `CameraFrames`: a camera at any rate with latency, jitter, noise, motion blur over the exposure,
  dropped frames, false detections and the tracker's processing time (frames queue behind it).
- `JawResponse`: the commanded normal force through the servo bus (rate, latency), the current
  resolution (force steps), gearbox friction (deadband, hysteresis) and the current loop's lag.
- `BarSurface`: mu and nu varying along the bar, and the axis tilt.
- `draw_world(realism, rng)`: what one run draws (arm gain, tilt, friction phase, and how far the
  arm's and the jaws' figures are from the nominal ones the controller is told: `tolerances`).
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass

from regrasp_common.arm_profiles import ArmProfile, ArmResponse, profile


# ---- the camera ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CameraSpec:
    """A camera and its tracker as seen by the controller. Zero/off fields are ideal."""

    rate: float = 1000.0  # Hz
    latency: float = 0.0  # s, from the exposure's start (the stamp) to the delivery
    noise: float = 0.0  # m, Gaussian on y
    jitter: float = 0.0  # s, std of a half-normal extra latency per frame
    exposure: float = 0.0  # s, motion blur: y is averaged over [stamp, stamp + exposure]
    drop_rate: float = 0.0  # probability a frame is lost
    false_rate: float = 0.0  # probability a frame's y is a false detection
    false_spread: float = 0.0  # m, a false y is off by U(-spread, spread)
    tracker_time: float = 0.0  # s, mean processing time (uniform 0.5..1.5 of it), frames queue

    def __post_init__(self):
        if not (math.isfinite(self.rate) and self.rate > 0.0):
            raise ValueError(f"camera rate = {self.rate!r} Hz must be > 0")
        for k in ("latency", "noise", "jitter", "exposure", "false_spread", "tracker_time"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"camera {k} = {v!r} must be a finite number >= 0")
        for k in ("drop_rate", "false_rate"):
            v = getattr(self, k)
            if not (0.0 <= v < 1.0):
                raise ValueError(f"camera {k} = {v!r} must be in [0, 1)")


def tracker_done(ready: float, busy_until: float, mean: float, rng) -> float:
    """When a tracker that takes 0.5-1.5 of `mean` per frame is done with a frame reaching it at
    `ready`, while busy with the frame before until `busy_until` (frames queue behind it)."""
    return max(ready, busy_until) + mean * rng.uniform(0.5, 1.5)


class CameraFrames:
    """Frames of one camera over a run: feed the true y every control period with `observe(t, y)`,
    take the frames due with `delivered(t)` -> [(stamp, y_measured)], in stamp order."""

    def __init__(self, spec: CameraSpec, rng, t0: float = 0.0):
        self.s = spec
        self.rng = rng
        self.period = 1.0 / spec.rate
        self._k = 0  # next frame index: stamp = t0 + k * period
        self.t0 = t0
        self._history: deque[tuple[float, float]] = deque()  # (t, y) of the last exposure
        self._pending: deque[tuple[float, float, float]] = deque()  # (delivery, stamp, y)
        self._busy_until = -math.inf  # the tracker is busy with the previous frame until then
        self.dropped = 0
        self.false = 0

    def _next_stamp(self) -> float:
        return self.t0 + self._k * self.period

    def _measure(self, stamp: float) -> float:
        h = self._history
        if self.s.exposure <= 0.0:
            return h[-1][1]  # observe() takes the frame at the first period at or after its stamp
        vals = [v for t, v in h if stamp - 1e-12 <= t <= stamp + self.s.exposure + 1e-12]
        return sum(vals) / len(vals) if vals else h[-1][1]

    def observe(self, t: float, y: float) -> None:
        """The true y at time t (call once per control period, t increasing)."""
        s = self.s
        self._history.append((t, y))
        keep = max(s.exposure, self.period) + 0.005
        while len(self._history) > 2 and self._history[1][0] < t - keep:
            self._history.popleft()
        while self._next_stamp() + s.exposure <= t + 1e-12:
            stamp = self._next_stamp()
            self._k += 1
            ym = self._measure(stamp)
            rng = self.rng
            if s.noise > 0.0:
                ym += rng.gauss(0.0, s.noise)
            if s.false_rate > 0.0 and rng.random() < s.false_rate:
                ym += rng.uniform(-s.false_spread, s.false_spread)
                self.false += 1
            if s.drop_rate > 0.0 and rng.random() < s.drop_rate:
                self.dropped += 1
                continue
            ready = stamp + max(s.latency, s.exposure)
            if s.jitter > 0.0:
                ready += abs(rng.gauss(0.0, s.jitter))
            if s.tracker_time > 0.0:
                ready = tracker_done(ready, self._busy_until, s.tracker_time, rng)
                self._busy_until = ready
            if self._pending and ready < self._pending[-1][0]:
                ready = self._pending[-1][0]  # delivered in order
            self._pending.append((ready, stamp, ym))

    def delivered(self, t: float) -> list[tuple[float, float]]:
        out = []
        while self._pending and self._pending[0][0] <= t + 1e-12:
            _, stamp, ym = self._pending.popleft()
            out.append((stamp, ym))
        return out


# ---- the jaws ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class JawSpec:
    """Two servo-driven jaws; forces per jaw (the normal force f_N is twice a jaw's). 0: ideal."""

    force_step: float = 0.0  # N per jaw, one step of goal current
    deadband: float = 0.0  # N per jaw: below this command the pads get nothing
    hysteresis: float = 0.0  # N per jaw: half-width of the play between command and force
    lag: float = 0.0  # s, first-order
    bus_rate: float = math.inf  # Hz, goal-current writes (held in between)
    bus_latency: float = 0.0  # s
    # realised force per commanded force: the servos' torque constant against the nominal one
    force_gain: float = 1.0

    @property
    def ideal(self) -> bool:
        return (
            self.force_gain == 1.0
            and self.force_step == 0.0
            and self.deadband == 0.0
            and self.hysteresis == 0.0
            and self.lag == 0.0
            and self.bus_rate == math.inf
            and self.bus_latency == 0.0
        )


class JawResponse:
    """The normal force the jaws realise for a stream of commanded normal forces (N, >= 0)."""

    def __init__(self, spec: JawSpec, f0: float = 0.0):
        self.s = spec
        self._queue: deque[tuple[float, float]] = deque()
        self._next_write = -math.inf
        self._cmd = f0 / 2.0  # per jaw, as it reached the servo
        self._play = f0 / 2.0
        self.force = f0  # realised normal force

    def _quantize(self, f: float) -> float:
        step = self.s.force_step
        return round(f / step) * step if step > 0.0 else f

    def step(self, t: float, f_n_cmd: float, dt: float) -> float:
        s = self.s
        if t >= self._next_write - 1e-12:
            self._queue.append((t + s.bus_latency, f_n_cmd / 2.0))
            self._next_write = t + 1.0 / s.bus_rate if s.bus_rate < math.inf else -math.inf
        while self._queue and self._queue[0][0] <= t + 1e-12:
            self._cmd = self._quantize(max(self._queue.popleft()[1], 0.0))
        u = self._cmd
        h = s.hysteresis
        self._play = min(u + h, max(u - h, self._play))
        target = 0.0 if u < s.deadband else s.force_gain * max(self._play, 0.0)
        jaw = self.force / 2.0
        if s.lag > 0.0:
            jaw += (target - jaw) * (1.0 - math.exp(-dt / s.lag))
        else:
            jaw = target
        self.force = 2.0 * max(jaw, 0.0)
        return self.force


# ---- the bar -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BarSurface:
    """mu and nu times 1 + variation sin(2 pi y / wavelength + phase); the axis tilted by `tilt`
    rad."""

    variation: float = 0.0
    wavelength: float = 0.08
    phase: float = 0.0
    tilt: float = 0.0

    def friction_factor(self, y: float) -> float:
        if self.variation == 0.0:
            return 1.0
        return 1.0 + self.variation * math.sin(2.0 * math.pi * y / self.wavelength + self.phase)

    @property
    def axis_cos(self) -> float:
        """Share of gravity and of the gripper's vertical acceleration along the bar's axis."""
        return math.cos(self.tilt)


# ---- one run's world -----------------------------------------------------------------------------
@dataclass(frozen=True)
class World:
    """What a run draws: the arm's gain, the bar's tilt and friction phase (recorded with the
    run)."""

    arm_gain: float = 1.0
    tilt_deg: float = 0.0
    friction_phase: float = 0.0
    # The parts' figures against the nominal ones the controller is told (realism.tolerances):
    # factors on the arm's delay, lag and acceleration limit, the jaws' delay and torque constant.
    arm_delay: float = 1.0
    arm_lag: float = 1.0
    arm_accel: float = 1.0
    jaw_delay: float = 1.0
    jaw_torque: float = 1.0

    def as_row(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


TOLERANCE_FIELDS = ("arm_delay", "arm_lag", "arm_accel", "jaw_delay", "jaw_torque")


def draw_world(realism, rng) -> World:
    """One run's draws under the `realism` section. Always the same eight numbers from rng,
    whatever the switches (the first three as before the tolerances existed), so turning one
    imperfection on does not change the draws of the others."""
    u_gain, u_tilt, phase = rng.uniform(-1.0, 1.0), rng.random(), rng.uniform(0.0, 2.0 * math.pi)
    u_parts = [rng.uniform(-1.0, 1.0) for _ in TOLERANCE_FIELDS]
    if realism is None:
        return World()
    p = profile(realism.arm_profile)
    # a part's tolerances act where the part is a real one (its switches on), not on an ideal part
    real = {
        "arm": realism.arm,
        "jaw": any(
            (realism.jaw_quantization, realism.jaw_friction, realism.jaw_lag, realism.jaw_bus)
        ),
    }
    parts = {
        name: 1.0 + getattr(realism, f"{name}_tolerance") * u
        if realism.tolerances and real[name.partition("_")[0]]
        else 1.0
        for name, u in zip(TOLERANCE_FIELDS, u_parts, strict=True)
    }
    return World(
        arm_gain=1.0 + p.gain_error * u_gain if realism.arm else 1.0,
        tilt_deg=realism.bar_tilt_max * u_tilt if realism.bar_tilt else 0.0,
        friction_phase=phase if realism.bar_friction_profile else 0.0,
        **parts,
    )


def camera_spec(realism, rate: float, latency: float, noise: float) -> CameraSpec:
    """The camera under the switches: latency and noise only when their switch is on."""
    r = realism
    if r is None:
        return CameraSpec(rate=rate, latency=latency, noise=noise)
    return CameraSpec(
        rate=rate,
        latency=latency if r.camera_latency else 0.0,
        noise=noise if r.camera_noise else 0.0,
        jitter=r.camera_jitter_std if r.camera_jitter else 0.0,
        exposure=r.camera_exposure if r.camera_blur else 0.0,
        drop_rate=r.camera_drop_rate if r.camera_drops else 0.0,
        false_rate=r.camera_false_rate if r.camera_false_detections else 0.0,
        false_spread=r.camera_false_spread if r.camera_false_detections else 0.0,
        tracker_time=r.tracker_time_mean if r.tracker_time else 0.0,
    )


def jaw_spec(realism, world: World | None = None) -> JawSpec:
    """The jaws under the switches, with the run's tolerances (`world`) on their delay (the
    current loop's lag and the bus's latency) and torque constant."""
    r, w = realism, world or World()
    if r is None:
        return JawSpec()
    return JawSpec(
        force_step=r.jaw_force_step if r.jaw_quantization else 0.0,
        deadband=r.jaw_deadband if r.jaw_friction else 0.0,
        hysteresis=r.jaw_hysteresis if r.jaw_friction else 0.0,
        lag=r.jaw_lag_time * w.jaw_delay if r.jaw_lag else 0.0,
        bus_rate=r.jaw_bus_rate if r.jaw_bus else math.inf,
        bus_latency=r.jaw_bus_latency * w.jaw_delay if r.jaw_bus else 0.0,
        force_gain=w.jaw_torque,
    )


def bar_surface(realism, world: World) -> BarSurface:
    r = realism
    if r is None:
        return BarSurface()
    return BarSurface(
        variation=r.bar_friction_variation if r.bar_friction_profile else 0.0,
        wavelength=r.bar_friction_wavelength,
        phase=world.friction_phase,
        tilt=math.radians(world.tilt_deg),
    )


def arm_profile_of(realism, world: World) -> ArmProfile | None:
    """The arm's profile under the switch, its delay, lag and acceleration limit times the run's
    tolerances (None: the switch is off, an ideal arm)."""
    if realism is None or not realism.arm:
        return None
    p = profile(realism.arm_profile)
    return dataclasses.replace(
        p,
        delay=p.delay * world.arm_delay,
        lag=p.lag * world.arm_lag,
        max_accel=p.max_accel * world.arm_accel,
    )


def arm_response(realism, world: World, accel_limit: float) -> ArmResponse | None:
    """The arm's response under the switch (None: ideal, the plant's own limit and gain apply).
    `accel_limit` (the config's gripper.max_accel, what the controller is told) bounds it too,
    times the run's acceleration tolerance."""
    p = arm_profile_of(realism, world)
    if p is None:
        return None
    return ArmResponse(p, world.arm_gain, extra_accel_limit=accel_limit * world.arm_accel)


__all__ = [
    "CameraSpec",
    "CameraFrames",
    "JawSpec",
    "JawResponse",
    "BarSurface",
    "World",
    "draw_world",
    "tracker_done",
    "camera_spec",
    "jaw_spec",
    "bar_surface",
    "arm_profile_of",
    "arm_response",
    "TOLERANCE_FIELDS",
]
