"""The regrasp's phases and every transition between them, in one table.

`RULES` says which phase may follow which, on what event or guard, and whether the transition may
come in the same control period as the one before it (the phase's controller commands the period
it is entered in, so a phase entered this period may hand over at once only where its rule says
so). ABORT, the safe hold, may follow every phase but DONE and ABORT: input faults, a stale object
state, an abort request and each phase's own faults end there (the safety shell).

The state machine (`RegraspController.go`) refuses a transition the table does not hold: it is
recorded (`RegraspController.undeclared`) and the regrasp ends in ABORT instead, the bar clamped;
a test runs the variants and modes on the 1-D plant and requires none. docs/control.md draws the
table (`mermaid()`; test_control_transitions.py checks the drawing is this table's).
"""

from __future__ import annotations

from dataclasses import dataclass

from regrasp_control.core.messages import TERMINAL, Phase


@dataclass(frozen=True)
class Rule:
    source: Phase
    target: Phase
    when: str  # the event or guard, in a few words
    same_period: bool = False  # may come in the period its source phase was entered


P = Phase
RULES: tuple[Rule, ...] = (
    Rule(P.IDLE, P.IMPULSE, "a goal above the start: the toss's plan"),
    Rule(P.IDLE, P.SLIDE, "a goal not above the start: no toss"),
    Rule(P.IDLE, P.HOLD, "fast: the start already on the goal"),
    Rule(P.IMPULSE, P.ENERGY_PUMPING, "impulse done (and the gripper rises)"),
    Rule(P.IMPULSE, P.RELEASE_BRAKE, "open-loop or fast push: release speed reached"),
    Rule(P.ENERGY_PUMPING, P.RELEASE_BRAKE, "E at E'_d, or a stalled rise near it"),
    Rule(P.RELEASE_BRAKE, P.FREE_FLIGHT, "gripper at rest after braking", same_period=True),
    Rule(P.RELEASE_BRAKE, P.CATCH, "catch rule holds while braking"),
    Rule(P.FREE_FLIGHT, P.CATCH, "apex, bar's end, or flight time out"),
    Rule(P.CATCH, P.SLIDE, "clamp held catch.clamp_duration"),
    Rule(P.CATCH, P.HOLD, "fast: caught at rest on the goal"),
    Rule(P.CATCH, P.IMPULSE, "caught below the goal, tosses left: re-toss"),
    Rule(P.SLIDE, P.HOLD, "goal clamp, settled on the goal, pulse end", same_period=True),
    Rule(P.SLIDE, P.IMPULSE, "at rest below the goal, tosses left: re-toss"),
    Rule(P.HOLD, P.SLIDE, "held above the goal: slide on, or a pulse"),
    Rule(P.HOLD, P.IMPULSE, "moved below the goal, tosses left: re-toss"),
    Rule(P.HOLD, P.DONE, "held supervision.hold_time on the goal"),
)
ABORT_WHEN = "a fault (input, staleness, abort request, the phase's own)"
_ALLOWED: dict[tuple[Phase, Phase], Rule] = {(r.source, r.target): r for r in RULES}


def rule(source: Phase, target: Phase) -> Rule | None:
    """The table's rule for source -> target (ABORT from any phase but the terminal ones), or
    None: the state machine may not take it."""
    found = _ALLOWED.get((source, target))
    if found is None and target == Phase.ABORT and source not in TERMINAL:
        return Rule(source, Phase.ABORT, ABORT_WHEN, same_period=True)
    return found


def allowed(source: Phase, target: Phase, same_period: bool) -> bool:
    """May the state machine go source -> target (`same_period`: in the period `source` was
    entered in, after another transition)?"""
    r = rule(source, target)
    return r is not None and (r.same_period or not same_period)


def mermaid() -> str:
    """The table as a mermaid state diagram (docs/control.md); a same-period rule is marked (*)."""
    lines = ["stateDiagram-v2", f"    [*] --> {P.IDLE.name}"]
    for r in RULES:
        mark = " (*)" if r.same_period else ""
        lines.append(f"    {r.source.name} --> {r.target.name}: {r.when}{mark}")
    lines.append(f"    note right of {P.ABORT.name}: from every phase but DONE, {ABORT_WHEN}")
    lines += [f"    {P.DONE.name} --> [*]", f"    {P.ABORT.name} --> [*]"]
    return "\n".join(lines)


def table_markdown() -> str:
    """The table as markdown rows (docs/control.md)."""
    head = "| from | to | when | same period |\n|---|---|---|---|\n"
    rows = [
        f"| {r.source.name} | {r.target.name} | {r.when} | {'yes' if r.same_period else ''} |"
        for r in RULES
    ]
    rows.append(f"| every phase but DONE, ABORT | ABORT | {ABORT_WHEN} | yes |")
    return head + "\n".join(rows)


def document() -> str:
    """What docs/control.md holds between DOC_BEGIN and DOC_END."""
    return f"```mermaid\n{mermaid()}\n```\n\n{table_markdown()}\n"


DOC_BEGIN = "<!-- transitions: generated from regrasp_control/core/transitions.py -->"
DOC_END = "<!-- /transitions -->"

if __name__ == "__main__":  # python -m regrasp_control.core.transitions > the block's text
    print(document(), end="")

__all__ = ["RULES", "Rule", "allowed", "rule", "mermaid", "table_markdown", "document"]
