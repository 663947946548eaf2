"""Fault injection specs (`--inject` of `regrasp demo` and `regrasp sweep`), ROS-free.

Kinds, one per `--inject` (repeat the option for several; a comma also separates them):

  kill=NODE@PHASE      the node is killed when the supervisor's status first shows PHASE
                       (in-process: removed from the executor and destroyed; one process per
                       node: SIGKILL of that process). NODE: KILLABLE_NODES.
  bus=silent@PHASE     `--hardware-gripper emulated` only: the emulated MX-106 bus stops
                       answering when PHASE starts (the servos keep their goal current).
  bus=gone@PHASE       the same, but the bus's pseudo-terminal vanishes (a USB adapter pulled).
  toss_scale=X         the simulator scales the bar's released velocity by X (0 < X <= 10).
  frame_drop=P         the simulator's camera loses each frame with probability P (0 <= P < 1).
  frame_freeze=PHASE   the camera repeats its last frame for FRAME_FREEZE_S from the start of PHASE.

The plant/sensor kinds (toss_scale, frame_drop, frame_freeze) act on the simulator only: the
demo passes them to the sim node as the parameters in SIM_PARAMETERS (`Injection.sim_parameters`),
and the node reads them back with `SimInjection.from_parameters`. The controller is never told.
A bad spec is a ConfigError naming the value (the CLI exits 2 before anything runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from regrasp_common.errors import ConfigError
from regrasp_common.spec import section_from_mapping, spec

KILLABLE_NODES = ("supervisor", "gripper_driver", "tracker", "arm_motion")
# Former names that still work on the command line.
NODE_ALIASES = {"arm_controller": "arm_motion"}
# SupervisorStatus phase names (regrasp_control.core.Phase, lower case) a fault may start at.
PHASES = (
    "impulse",
    "energy_pumping",
    "release_brake",
    "free_flight",
    "catch",
    "slide",
    "hold",
)
BUS_MODES = ("silent", "gone")
KINDS = ("kill", "bus", "toss_scale", "frame_drop", "frame_freeze")
# How long frame_freeze repeats the last frame (s of sim time).
FRAME_FREEZE_S = 0.1
TOSS_SCALE_MAX = 10.0
# The simulator's parameters for the plant/sensor kinds (node-level, not a config section):
# SimInjection's fields under this prefix.
SIM_PREFIX = "inject"
SIM_PARAMETERS = {
    name: f"{SIM_PREFIX}.{name}" for name in ("toss_scale", "frame_drop", "frame_freeze")
}


@dataclass(frozen=True)
class Kill:
    node: str
    phase: str

    def __str__(self) -> str:
        return f"kill={self.node}@{self.phase}"


@dataclass(frozen=True)
class BusFault:
    mode: str  # silent | gone
    phase: str

    def __str__(self) -> str:
        return f"bus={self.mode}@{self.phase}"


@dataclass(frozen=True)
class SimInjection:
    """What the simulator does to the plant and the camera (no injection: the defaults)."""

    toss_scale: float = spec(
        "fault injection: scale of the toss's release velocity (set by --inject)",
        lo=0.0,
        lo_open=True,
        hi=TOSS_SCALE_MAX,
        default=1.0,
    )
    frame_drop: float = spec(
        "fault injection: probability that a camera frame is lost (set by --inject)",
        lo=0.0,
        hi=1.0,
        hi_open=True,
        default=0.0,
    )
    frame_freeze: str = spec(
        "fault injection: the phase at whose start the camera repeats its last frame for "
        f"{FRAME_FREEZE_S} s; empty: none (set by --inject)",
        default="",
        choices=("", *PHASES),
    )

    @property
    def active(self) -> bool:
        return self != SimInjection()

    def parameters(self) -> dict[str, float | str]:
        return {SIM_PARAMETERS[k]: getattr(self, k) for k in SIM_PARAMETERS}

    @classmethod
    def from_parameters(cls, values: dict) -> "SimInjection":
        """From {parameter name: value} (SIM_PARAMETERS' names); checked against the spec."""
        own = {k: values[name] for k, name in SIM_PARAMETERS.items() if name in values}
        return section_from_mapping(cls, SIM_PREFIX, own)


@dataclass(frozen=True)
class Injection:
    """Every fault of one run, parsed."""

    kills: tuple[Kill, ...] = ()
    bus: BusFault | None = None
    sim: SimInjection = field(default_factory=SimInjection)
    specs: tuple[str, ...] = ()  # as given, normalised

    @property
    def empty(self) -> bool:
        return not self.kills and self.bus is None and not self.sim.active

    def sim_parameters(self) -> dict[str, float | str]:
        """The sim node's parameters for the plant/sensor kinds (empty when there are none)."""
        return self.sim.parameters() if self.sim.active else {}

    def __str__(self) -> str:
        return ",".join(self.specs)


def _check_phase(phase: str, what: str) -> str:
    if phase not in PHASES:
        raise ConfigError(f"{what}: phase {phase!r} is not one of {', '.join(PHASES)}")
    return phase


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ConfigError(f"{what}: {text!r} is not a finite number")
    return v


def _check_toss_scale(v: float, what: str) -> None:
    if not (math.isfinite(v) and 0.0 < v <= TOSS_SCALE_MAX):
        raise ConfigError(f"{what} = {v!r}: must be in (0, {TOSS_SCALE_MAX}]")


def _check_frame_drop(v: float, what: str) -> None:
    if not (math.isfinite(v) and 0.0 <= v < 1.0):
        raise ConfigError(f"{what} = {v!r}: must be a probability in [0, 1)")


def _at(value: str, what: str) -> tuple[str, str]:
    left, sep, phase = value.partition("@")
    if not sep or not left or not phase:
        raise ConfigError(f"{what}: {value!r} must be WHAT@PHASE")
    return left, _check_phase(phase, what)


def parse_one(spec: str) -> Kill | BusFault | tuple[str, float | str]:
    """One `kind=value`; ConfigError naming the spec when it is not one."""
    text = spec.strip()
    what = f"--inject {text!r}"
    kind, sep, value = text.partition("=")
    kind, value = kind.strip(), value.strip()
    if not sep or not value:
        raise ConfigError(f"{what}: must be KIND=VALUE, KIND one of {', '.join(KINDS)}")
    if kind == "kill":
        node, phase = _at(value, what)
        node = NODE_ALIASES.get(node, node)
        if node not in KILLABLE_NODES:
            raise ConfigError(f"{what}: node {node!r} is not one of {', '.join(KILLABLE_NODES)}")
        return Kill(node, phase)
    if kind == "bus":
        mode, phase = _at(value, what)
        if mode not in BUS_MODES:
            raise ConfigError(f"{what}: bus fault {mode!r} is not one of {', '.join(BUS_MODES)}")
        return BusFault(mode, phase)
    if kind == "toss_scale":
        v = _number(value, what)
        _check_toss_scale(v, what)
        return ("toss_scale", v)
    if kind == "frame_drop":
        v = _number(value, what)
        _check_frame_drop(v, what)
        return ("frame_drop", v)
    if kind == "frame_freeze":
        return ("frame_freeze", _check_phase(value, what))
    raise ConfigError(f"{what}: unknown kind {kind!r}; one of {', '.join(KINDS)}")


def parse_injections(specs) -> Injection:
    """All `--inject` values (each may hold several, comma-separated) into one Injection.

    Refused (ConfigError): a bad spec, the same node killed twice, two bus faults, a plant/sensor
    kind given twice.
    """
    kills: list[Kill] = []
    bus: BusFault | None = None
    sim: dict[str, float | str] = {}
    normal: list[str] = []
    for item in specs or ():
        for part in str(item).split(","):
            if not part.strip():
                continue
            got = parse_one(part)
            if isinstance(got, Kill):
                if any(k.node == got.node for k in kills):
                    raise ConfigError(f"--inject {got}: {got.node} is killed twice")
                kills.append(got)
                normal.append(str(got))
            elif isinstance(got, BusFault):
                if bus is not None:
                    raise ConfigError(f"--inject {got}: one bus fault per run ({bus} already)")
                bus = got
                normal.append(str(got))
            else:
                key, v = got
                if key in sim:
                    raise ConfigError(f"--inject {key}={v}: {key} given twice")
                sim[key] = v
                normal.append(f"{key}={v}")
    return Injection(tuple(kills), bus, SimInjection(**sim), tuple(normal))


def check_for_run(inj: Injection, *, hardware_gripper: str = "none", plant: str = "sim") -> None:
    """The kinds a run can take: bus faults need the emulated gripper, kills and bus faults the
    simulator with its nodes (not the 1-D plant)."""
    if inj.bus is not None and hardware_gripper != "emulated":
        raise ConfigError(f"--inject {inj.bus}: needs --hardware-gripper emulated (a bus to break)")
    if plant != "sim" and (inj.kills or inj.bus is not None):
        bad = inj.kills[0] if inj.kills else inj.bus
        raise ConfigError(f"--inject {bad}: needs the simulator with its nodes (--plant sim)")
