"""From the supervisor's vertical acceleration of the gripper to joint velocities of the arm.

The supervisor commands a, the gripper's vertical acceleration (the paper's input to eq. (4)); the
arm drivers take joint velocities. The law integrates a into a desired vertical velocity, asks for
no horizontal motion and no rotation (the paper keeps the pitch constant, Section 2) with a small
position feedback toward the pose latched at activation so that nothing drifts, and maps that task
velocity through the frame Jacobian with damped least squares. A redundant arm (the 7R iiwa) gets a
null-space term toward its reference joint pose. The result is scaled, as a whole vector so the
motion keeps its direction, into the joint velocity and acceleration limits; when the limits bind
the integrator is reset to what the arm will actually do (anti-windup), and the caller is told.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from regrasp_control.arm.kinematics import VERTICAL_ROW, ArmKinematics, GripperKinematicState

if TYPE_CHECKING:
    import numpy.typing as npt

# A Jacobian row below this norm is a direction the arm cannot move in at all.
_ZERO_ROW = 1e-9


@dataclass(frozen=True)
class JointLimits:
    """Per-joint bounds on the commanded velocity (rad/s or m/s) and its rate of change."""

    max_velocity: np.ndarray
    max_acceleration: np.ndarray

    def __post_init__(self) -> None:
        for name in ("max_velocity", "max_acceleration"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.ndim != 1 or not np.all(np.isfinite(v)) or np.any(v <= 0.0):
                raise ValueError(
                    f"JointLimits.{name} must be positive and finite per joint, got {v!r}"
                )
            object.__setattr__(self, name, v)


@dataclass(frozen=True)
class TaskGains:
    """Gains of the task-space law (all 1/s) and the damping of the pseudo-inverse."""

    position: float = 10.0  # horizontal place feedback: v_xy = k (x_ref - x)
    orientation: float = 10.0  # orientation (pitch) feedback: omega = k log(R_ref R^T)
    height_hold: float = 10.0  # vertical position feedback, only once stopped and holding
    nullspace: float = 2.0  # redundant arms: joint pull toward the reference pose
    damping: float = 0.05  # largest damping lambda of the least squares near a singularity
    singular_threshold: float = 0.05  # smallest singular value below which damping starts

    def __post_init__(self) -> None:
        for name, v in self.__dict__.items():
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"TaskGains.{name} must be >= 0 and finite, got {v!r}")


@dataclass(frozen=True)
class ArmCommand:
    """One output of the law."""

    joint_velocity: np.ndarray  # what to send, arm joint order
    desired_twist: np.ndarray  # the task velocity asked of the frame before limits (6,)
    velocity_limited: bool  # the joint velocity limits scaled the command down
    acceleration_limited: bool  # the joint acceleration limits scaled the change down

    @property
    def limited(self) -> bool:
        return self.velocity_limited or self.acceleration_limited


def damped_pseudo_inverse(J: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """J^+ with damping that grows only as the smallest singular value falls below `threshold`.

    Far from singularities this is the exact pseudo-inverse (no tracking error). A row of J that is
    zero (a planar arm cannot move out of its plane) is a direction the arm never has, not a
    singularity: it is left out, so it neither triggers damping nor takes part in the solution.
    """
    m, n = J.shape
    rows = np.flatnonzero(np.linalg.norm(J, axis=1) > _ZERO_ROW)
    out = np.zeros((n, m))
    if rows.size == 0:
        return out
    U, s, Vt = np.linalg.svd(J[rows], full_matrices=False)
    s_min = float(s[-1])
    lam2 = 0.0
    if threshold > 0.0 and s_min < threshold:
        lam2 = damping**2 * (1.0 - (s_min / threshold) ** 2)
    tol = 1e-12 * max(1.0, float(s[0]))
    inv = np.zeros_like(s)
    keep = s > tol
    inv[keep] = s[keep] / (s[keep] ** 2 + lam2)
    out[:, rows] = (Vt.T * inv) @ U.T
    return out


def scale_into(vector: np.ndarray, bound: np.ndarray) -> tuple[np.ndarray, bool]:
    """Scale the whole vector so that |v_i| <= bound_i for every i, keeping its direction."""
    ratio = np.max(np.abs(vector) / bound) if vector.size else 0.0
    if ratio <= 1.0:
        return vector, False
    return vector / ratio, True


class VerticalAccelerationLaw:
    """Stateful law: `activate` latches the reference, then `step` per accel command or
    `stop_step`."""

    def __init__(
        self,
        kinematics: ArmKinematics,
        limits: JointLimits,
        gains: TaskGains = TaskGains(),
        stop_deceleration: float = 5.0,
    ):
        n = kinematics.n
        if limits.max_velocity.shape != (n,) or limits.max_acceleration.shape != (n,):
            raise ValueError(
                f"JointLimits must have {n} values per field for joints {kinematics.joint_names}"
            )
        if not np.isfinite(stop_deceleration) or stop_deceleration <= 0.0:
            raise ValueError(f"stop_deceleration must be > 0 m/s^2, got {stop_deceleration!r}")
        self.kin = kinematics
        self.limits = limits
        self.gains = gains
        self.stop_deceleration = float(stop_deceleration)
        self.active = False
        self._q_ref = np.zeros(n)
        self._p_ref = np.zeros(3)
        self._R_ref = np.eye(3)
        self._hold_height: float | None = None
        self.desired_vertical_velocity = 0.0
        self._last = np.zeros(n)

    @property
    def reference_position(self) -> np.ndarray:
        return self._p_ref.copy()

    @property
    def reference_rotation(self) -> np.ndarray:
        return self._R_ref.copy()

    def activate(self, q: npt.ArrayLike, dq: npt.ArrayLike | None = None) -> GripperKinematicState:
        """Latch the horizontal place, orientation and joint pose to hold from the current state."""
        q = np.asarray(q, dtype=float)
        dq = np.zeros_like(q) if dq is None else np.asarray(dq, dtype=float)
        st = self.kin.state(q, dq)
        self._q_ref = q.copy()
        self._p_ref = st.position.copy()
        self._R_ref = st.rotation.copy()
        self._hold_height = None
        self.desired_vertical_velocity = st.vertical_velocity
        self._last = dq.copy()
        self.active = True
        return st

    def step(self, q: npt.ArrayLike, accel: float, dt: float) -> ArmCommand:
        """One accel command: v_z += a dt, then the Jacobian map and the limits."""
        if not self.active:
            raise RuntimeError("VerticalAccelerationLaw.step before activate()")
        if not np.isfinite(accel):
            raise ValueError(f"vertical acceleration must be finite, got {accel!r}")
        if not np.isfinite(dt) or dt < 0.0:
            raise ValueError(f"dt must be >= 0 and finite, got {dt!r}")
        self._hold_height = None
        self.desired_vertical_velocity += accel * dt
        return self._command(np.asarray(q, dtype=float), dt)

    def stop_step(self, q: npt.ArrayLike, dt: float) -> ArmCommand:
        """No command is coming: bring the vertical velocity to zero at `stop_deceleration`, then
        hold."""
        if not self.active:
            raise RuntimeError("VerticalAccelerationLaw.stop_step before activate()")
        q = np.asarray(q, dtype=float)
        v = self.desired_vertical_velocity
        dv = self.stop_deceleration * dt
        self.desired_vertical_velocity = 0.0 if abs(v) <= dv else v - np.sign(v) * dv
        if self.desired_vertical_velocity == 0.0 and self._hold_height is None:
            self._hold_height = self.kin.state(q).height
        return self._command(q, dt)

    @property
    def holding(self) -> bool:
        return self._hold_height is not None

    def _command(self, q: np.ndarray, dt: float) -> ArmCommand:
        g = self.gains
        if dt <= 0.0:  # no time has passed: the acceleration limit allows no change
            return ArmCommand(self._last.copy(), np.zeros(6), False, False)
        st = self.kin.state(q)
        twist = np.zeros(6)
        twist[0:2] = g.position * (self._p_ref[0:2] - st.position[0:2])
        twist[VERTICAL_ROW] = self.desired_vertical_velocity
        if self._hold_height is not None:
            twist[VERTICAL_ROW] += g.height_hold * (self._hold_height - st.height)
        # World-frame rotation vector taking the current orientation to the reference one.
        twist[3:6] = g.orientation * pin.log3(self._R_ref @ st.rotation.T)
        J = self.kin.jacobian(q)
        J_pinv = damped_pseudo_inverse(J, g.damping, g.singular_threshold)
        dq = J_pinv @ twist
        if g.nullspace > 0.0:
            null = np.eye(self.kin.n) - J_pinv @ J
            dq = dq + null @ (g.nullspace * (self._q_ref - q))
        dq, v_limited = scale_into(dq, self.limits.max_velocity)
        # Velocity inside a box, previous command inside it too: their blend stays inside.
        change, a_limited = scale_into(dq - self._last, self.limits.max_acceleration * dt)
        dq = self._last + change
        if v_limited or a_limited:
            # Anti-windup: integrate on from what the arm will really do, not from the wish.
            realised = float((J @ dq)[VERTICAL_ROW])
            if self._hold_height is None:
                self.desired_vertical_velocity = realised
        self._last = dq.copy()
        return ArmCommand(dq, twist, v_limited, a_limited)
