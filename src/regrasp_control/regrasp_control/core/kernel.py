"""The kernel of the regrasp's state machine: the phases as states.

It holds the current phase, since when and why, every transition taken and every one refused by
the table of core/transitions.py (a refused one ends the regrasp in ABORT instead), and the
outcome once a terminal phase is reached. What a phase does is its controller's (core/phases.py
and the phase modules); what a regrasp is, the combined controller's (state_machine.py), which
derives from this class.
"""

from __future__ import annotations

import math

from regrasp_control.core import transitions as transition_table
from regrasp_control.core.messages import Measurement, Outcome, Phase, Transition


class PhaseKernel:
    """The phase, its entry time and reason, the transitions (taken and refused), the outcome."""

    def __init__(self) -> None:
        self.transitions: list[Transition] = []
        # transitions the table (core/transitions.py) refused: a bug; each ended in ABORT
        self.undeclared: list[Transition] = []
        self.reset_phase()

    def reset_phase(self) -> None:
        """Back to IDLE, no outcome (the lists of transitions are kept)."""
        self._phase = Phase.IDLE
        self._reason = "reset"
        self._phase_since = -math.inf
        self._outcome: Outcome | None = None

    @property
    def phase(self) -> Phase:
        return self._phase

    @property
    def outcome(self) -> Outcome | None:
        """Set once the regrasp has ended (DONE or ABORT), else None."""
        return self._outcome

    @property
    def reason(self) -> str:
        return self._reason

    @property
    def phase_since(self) -> float:
        """When the current phase was entered (the controller's clock), s."""
        return self._phase_since

    def time_in_phase(self, m: Measurement) -> float:
        return m.t - self._phase_since

    def go(self, t: float, target: Phase, reason: str) -> None:
        """Switch to `target` if the table (core/transitions.py) holds the transition; else
        record it in `undeclared` and end the regrasp in ABORT (the safe hold) instead."""
        source = self._phase
        last = self.transitions[-1] if self.transitions else None
        same_period = last is not None and last.t == t and last.target == source
        if not transition_table.allowed(source, target, same_period):
            self.undeclared.append(Transition(t=t, source=source, target=target, reason=reason))
            if target != Phase.ABORT:
                when = " in the period it was entered" if same_period else ""
                self.finish(
                    t,
                    Phase.ABORT,
                    f"undeclared transition {source.name} -> {target.name}{when} ({reason}): "
                    "not in the controller's table, a controller bug; the bar stays clamped",
                )
                return
        self.transitions.append(Transition(t=t, source=source, target=target, reason=reason))
        self._phase = target
        self._phase_since = t
        self._reason = reason

    def finish(self, t: float, target: Phase, reason: str) -> None:
        """End in `target` (DONE or ABORT) with the outcome."""
        self.go(t, target, reason)
        self._outcome = Outcome(
            success=target == Phase.DONE, phase=target, reason=reason, t=t, y=self.final_y()
        )

    def final_y(self) -> float:
        """The y the outcome reports (the combined controller's newest measurement)."""
        return math.nan
