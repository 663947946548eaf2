"""The simulated arm's drives as a real arm's: joint velocity commands through an arm profile
(ROS-free).

The 1-D plant runs `ArmResponse` on the gripper's vertical acceleration. The simulator's arm takes
joint velocities, so `ArmDrive` applies the same profile to them:

- the arm takes a velocity setpoint at the profile's command rate and ramps to it over the next
  command period (the setpoints' mean acceleration, held): what the controller commanded in
  between reaches the arm in the next setpoint, so the velocity the arm ends at is the one
  commanded, times the gain;
- the profile's transport delay, the run's acceleration gain and its first-order lag act on each
  joint's acceleration. They are linear, so they commute with the arm's Jacobian: the gripper's
  vertical motion sees them as the 1-D plant's gripper does;
- the profile's limits (jerk, acceleration, speed) are on the gripper's vertical motion: each
  step's change of the joint accelerations is scaled, as a whole vector, so that the vertical
  acceleration J_z q_ddot keeps them (`arm_profiles.limit_accel`, the 1-D plant's rule).
  J_z q_ddot leaves out the Jacobian's own rate of change (the J_dot q_dot term).

Tests: test/sim/test_arm_drive.py.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from regrasp_common.arm_profiles import INF, ArmProfile, ArmResponse, limit_accel


class ArmDrive:
    """Realised joint velocities (rad/s) of `n` joints for a stream of commanded ones."""

    def __init__(self, p: ArmProfile, n: int, gain: float = 1.0, extra_accel_limit: float = INF):
        if n < 1:
            raise ValueError(f"ArmDrive needs at least one joint, got n = {n!r}")
        self.p = p
        self.n = n
        self.a_max = min(p.max_accel, extra_accel_limit)
        self._period = 1.0 / p.command_rate if p.command_rate < INF else 0.0
        # the linear part per joint: delay, gain, lag (the sampling and the limits are here)
        linear = dataclasses.replace(
            p, max_speed=INF, max_accel=INF, max_jerk=INF, command_rate=INF
        )
        self._joints = [ArmResponse(linear, gain) for _ in range(n)]
        self.velocity = np.zeros(n)  # realised joint velocities
        self.accel = np.zeros(n)  # realised joint accelerations of the last step
        self._setpoint = np.zeros(n)  # the last velocity setpoint the arm took
        self._ramp = np.zeros(n)  # the acceleration of the ramp to it
        self._next_sample = -INF

    def step(self, t: float, v_cmd, jz, dt: float) -> np.ndarray:
        """The joint velocities the drives realise at t + dt for the velocity command v_cmd given
        at t; `jz`: the gripper's vertical velocity per joint velocity (the Jacobian's z row)."""
        if not dt > 0.0:
            raise ValueError(f"ArmDrive step dt = {dt!r} s must be > 0")
        v_cmd = np.asarray(v_cmd, dtype=float)
        jz = np.asarray(jz, dtype=float)
        if v_cmd.shape != (self.n,) or jz.shape != (self.n,):
            raise ValueError(
                f"ArmDrive of {self.n} joints got a command of shape {v_cmd.shape} and a Jacobian "
                f"row of shape {jz.shape}"
            )
        if t >= self._next_sample - 1e-12:
            period = self._period if self._period > 0.0 else dt
            self._ramp = (v_cmd - self._setpoint) / period
            self._setpoint = v_cmd.copy()
            self._next_sample = t + self._period if self._period > 0.0 else -INF
        ramp = zip(self._joints, self._ramp, strict=True)
        a_lin = np.array([j.step(t, float(a), 0.0, dt) for j, a in ramp])
        a_prev = self.accel
        az_lin, az_prev = float(jz @ a_lin), float(jz @ a_prev)
        az = limit_accel(self.p, az_lin, az_prev, float(jz @ self.velocity), dt, self.a_max)
        change = az_lin - az_prev
        if az != az_lin and abs(change) > 1e-12:
            a = a_prev + min(1.0, max(0.0, (az - az_prev) / change)) * (a_lin - a_prev)
        else:
            a = a_lin
        self.accel = a
        self.velocity = self.velocity + a * dt
        return self.velocity


__all__ = ["ArmDrive"]
