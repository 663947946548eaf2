"""How the combined controller makes a Command: the no-slip holding force (9), the toss's held
command, the brake and the safe hold (core/safety_shell.py), the energies a command reports.

A layer of the combined controller (state_machine.RegraspController derives from it).
"""

from __future__ import annotations

import math

from regrasp_control.core.energy import energy, goal_energy
from regrasp_control.core.friction import G, clamp_force
from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.phases import Run
from regrasp_control.core.regrasp_readout import RegraspReadout
from regrasp_control.core.safety_shell import SafetyShell


class CommandBuilder(RegraspReadout):
    """The readout with the commands built from it."""

    safety: float  # the safety factor of eq. (9) this controller holds with
    shell: SafetyShell

    def hold_force(self, accel: float, floor: float = 0.0) -> float:
        """f_N that keeps the bar fixed while the gripper accelerates at a: eq. (9) (as the variant
        reads it), at least `floor`, within gripper.max_normal_force."""
        return clamp_force(
            self.p.mass,
            accel,
            self.p.mu,
            self.safety,
            floor=floor,
            ceiling=self.p.max_normal_force,
            as_printed=self.options.hold_force_as_printed,
            scale=self._hold_scale(),
        )

    def _hold_scale(self) -> float:
        """>= 1: how much the mu/m estimate (its lower end) says the nominal hold force is short."""
        if not (self.options.use_estimates and self.p.use_estimates) or self._run is None:
            return 1.0
        e = self.mu_over_m
        lo = e.value - e.sigma if e.known else math.nan
        nominal = self.p.mu / self.p.mass
        return nominal / lo if lo > 0.0 and lo < nominal else 1.0

    def brake_accel(self, v_w: float) -> float:
        """Deceleration to rest within the braking limit, then a first-order settle (the shell's,
        no faster than the loop and the arm answer)."""
        return self.shell.brake_accel(v_w, self.arm_delay)

    @property
    def last_accel(self) -> float:
        """The acceleration sent in the last period, m/s^2 (0 before the first)."""
        return self.shell.last_accel

    def terminal_hold(self, m: Measurement | None = None, reason: str = "") -> Command:
        """The hold of IDLE, DONE, ABORT and of a fault: the safe hold, its clamp good also for
        every acceleration commanded within the loop's round trip (core/safety_shell.py)."""
        now = m.t if m is not None and math.isfinite(m.t) else self.shell.last_t
        floor = self.shell.terminal_floor(now, self.arm_delay)
        return self.safe_hold_command(m, reason, floor=floor)

    def command(
        self,
        m: Measurement | None,
        accel: float,
        normal_force: float,
        friction_force: float,
        *,
        clipped: bool = False,
        energy: float | None = None,
        reason: str = "",
    ) -> Command:
        """The one Command builder: this phase, its energies (E of m unless given) and reason."""
        return Command(
            accel=accel,
            normal_force=normal_force,
            friction_force=friction_force,
            phase=self._phase,
            clipped=clipped,
            energy=self._energy_of(m) if energy is None else energy,
            goal_energy=self._goal_energy(),
            reason=reason or self._reason,
        )

    def safe_hold_command(
        self, m: Measurement | None = None, reason: str = "", floor: float = 0.0
    ) -> Command:
        """Arm brakes to rest, jaws clamp with the safety-factored holding force (never below the
        static one, nor below `floor`)."""
        v_w = m.gripper_velocity if m is not None and math.isfinite(m.gripper_velocity) else 0.0
        a, f_n, f = self.shell.safe_hold(v_w, self.arm_delay, floor)
        return self.command(m, a, f_n, f, reason=reason)

    def held_command(self, a: float, m: Measurement, run: Run) -> Command:
        """The toss's command: a within gripper.max_accel, the bar held with the no-slip force (9);
        E is the held bar's energy."""
        a = max(-self.p.max_accel, min(self.p.max_accel, a))
        return self.command(
            m,
            a,
            self.hold_force(a),
            self.p.mass * (G + a),
            energy=run.energy_toss().held_energy(m.gripper_velocity),
        )

    def clamp_stop_distance(self, y_dot: float) -> float:
        """How far the bar slides (nominal model) from y_dot < 0 until the clamp of HOLD stops it,
        m."""
        p = self.p
        f_n = self.hold_force(0.0, floor=p.catch_force)
        nu_m = self.nu_m_trusted()
        decel = (p.nu / p.mass if nu_m is None else nu_m) * f_n - G
        v = max(-y_dot, 0.0)
        return v * p.control_period + (v * v / (2.0 * decel) if decel > 0.0 else math.inf)

    def _energy_of(self, m: Measurement | None) -> float:
        if m is None or not (math.isfinite(m.y) and math.isfinite(m.y_dot)):
            return math.nan
        return energy(self.p.mass, m.y, m.gripper_velocity + m.y_dot)

    def _goal_energy(self) -> float:
        run = self._run
        if run is None:
            return math.nan
        if self._phase in (Phase.SLIDE, Phase.HOLD, Phase.DONE) or run.toss.law is None:
            return goal_energy(self.p.mass, run.y_goal, 0.0)
        return run.toss.law.goal_energy
