"""The suite's configuration: ROS 2 params YAML files read into validated dataclasses.

A config file is an ordinary params file whose `/**: ros__parameters:` block holds one mapping per
section (`bar`, `friction`, `energy`, ...). Every node reads the same file with `--params-file`
(rclpy flattens `bar: {length: 0.4}` to the parameter `bar.length`), and the ROS-free tools
(`regrasp model`, the sweep) read it with `load_config`. Each section is a dataclass whose fields
carry their description, unit and range (`spec`), so the nodes declare their parameters from the
same place (regrasp_common.params) and a bad value is refused with the same message everywhere.

Refused before anything moves, naming the bad value: a missing key, an unknown key (a typo, with
the closest known key suggested), a value of the wrong type or out of range, and the cross-field
rules of `RegraspConfig.validate` (y_d inside [0, L], mu >= nu, ...).

What the loader itself refuses (issue #28), each with one message of bounded length: a file that is
not UTF-8 text (binary), larger than MAX_FILE_BYTES, or not YAML; an integer too long for Python to
read (over sys.int_max_str_digits digits); YAML aliases past MAX_ALIASES, a document that expands
(aliases followed) to more than MAX_EXPANDED_NODES nodes (an anchor bomb, "billion laughs") and a
recursive alias. A value is shown in messages by spec.show (at most a line).
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import os
import tempfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

import yaml

from regrasp_common.errors import ConfigError
from regrasp_common.goal import goal_refusal
from regrasp_common.sections.control import (
    Catch,
    Clqr,
    Controller,
    Energy,
    Fast,
    Gripper,
    Loop,
    Plant,
    Supervision,
)
from regrasp_common.sections.hardware import Hardware
from regrasp_common.sections.jaws import Jaws
from regrasp_common.sections.model import Bar, Friction, Task
from regrasp_common.sections.perception import Tracker
from regrasp_common.sections.realism import Realism
from regrasp_common.sections.recovery import Recovery
from regrasp_common.sections.sim import Camera, Sim
from regrasp_common.spec import check_choices, section_from_mapping, section_to_mapping, show

WILDCARD = "/**"
ROS_PARAMETERS = "ros__parameters"
# An overlay names the file it changes (relative to the overlay) under this top-level key; what it
# sets replaces its base's values key by key (read_yaml). rcl's parser cannot read one: the nodes
# get its flattened form (ros_params_file), and config/ros/ holds them for other tools.
BASE_KEY = "base"
MAX_OVERLAYS = 4  # overlays on overlays, at most


# Limits of the YAML loader: a params file of this project is a few KiB with no aliases.
MAX_FILE_BYTES = 1 << 20
MAX_ALIASES = 100
MAX_EXPANDED_NODES = 100_000
# What a message keeps of the YAML library's own error text.
_YAML_DETAIL_CHARS = 300


class _BoundedLoader(yaml.SafeLoader):
    """yaml.SafeLoader that counts aliases (compose_node sees each alias event once)."""

    def __init__(self, stream):
        super().__init__(stream)
        self.aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                raise _YamlLimit(f"more than {MAX_ALIASES} YAML aliases (*name)")
        return super().compose_node(parent, index)


class _YamlLimit(Exception):
    pass


def _expanded_nodes(root) -> int:
    """Nodes of the document with every alias followed (shared nodes counted each time), computed
    without expanding it; raises _YamlLimit past MAX_EXPANDED_NODES or on a recursive alias."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise _YamlLimit("a recursive YAML alias (a node that contains itself)")
        active.add(key)
        n = 1
        if isinstance(node, yaml.SequenceNode):
            for child in node.value:
                n += size(child)
                if n > MAX_EXPANDED_NODES:
                    break
        elif isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                n += size(k) + size(v)
                if n > MAX_EXPANDED_NODES:
                    break
        active.discard(key)
        if n > MAX_EXPANDED_NODES:
            raise _YamlLimit(
                f"the document expands (aliases followed) to more than {MAX_EXPANDED_NODES} "
                "values: an alias bomb?"
            )
        sizes[key] = n
        return n

    return size(root)


def _yaml_detail(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= _YAML_DETAIL_CHARS else text[:_YAML_DETAIL_CHARS] + "..."


def safe_load_bounded(text: str):
    """yaml.safe_load within the limits above; raises yaml.YAMLError, _YamlLimit or ValueError
    (an integer of too many digits) for the caller to name."""
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_nodes(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def load_yaml_text(text: str, where: str, error: type[Exception] = ConfigError):
    """`text` read as YAML by safe_load_bounded; every failure is `error` naming `where`."""
    try:
        return safe_load_bounded(text)
    except yaml.YAMLError as exc:
        raise error(f"{where} is not valid YAML: {_yaml_detail(exc)}") from None
    except _YamlLimit as exc:
        raise error(f"{where} is refused: {exc}") from None
    except RecursionError:
        raise error(f"{where} is refused: its values nest too deeply") from None
    except ValueError as exc:  # int('1' * 5000): past sys.int_max_str_digits
        raise error(f"{where} holds a value that cannot be read: {_yaml_detail(exc)}") from None


def read_yaml_mapping(
    path: str | Path, what: str = "config file", error: type[Exception] = ConfigError
) -> dict:
    """A YAML file that must hold a mapping; `error` names the file and what is wrong with it."""
    p = Path(path)
    try:
        if not p.is_file():
            raise error(f"{what} '{p}' does not exist or is not a regular file")
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(f"{what} '{p}' is {size} bytes, over the {MAX_FILE_BYTES} a config may be")
        raw = p.read_bytes()
    except OSError as exc:
        raise error(f"{what} '{p}' cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{what} '{p}' is not UTF-8 text (a binary file?): byte {exc.start} is "
            f"0x{raw[exc.start]:02x}"
        ) from None
    if "\0" in text:
        raise error(f"{what} '{p}' is not text: it holds a NUL byte at {text.index(chr(0))}")
    doc = load_yaml_text(text, f"{what} '{p}'", error)
    if not isinstance(doc, Mapping):
        raise error(f"{what} '{p}' must hold a mapping, got {type(doc).__name__}")
    return dict(doc)


def read_yaml(path: str | Path) -> dict[str, Any]:
    """The shared section mapping of a params file (its `/**` block), or of a plain mapping; an
    overlay (a file with `base: <file>`) merged onto its base (merge_sections)."""
    return _read_sections(Path(path), ())


def _read_sections(p: Path, chain: tuple[Path, ...]) -> dict[str, Any]:
    doc = dict(read_yaml_mapping(p))
    base = doc.pop(BASE_KEY, None)
    if WILDCARD in doc:
        block = doc[WILDCARD]
        if not isinstance(block, Mapping) or ROS_PARAMETERS not in block:
            raise ConfigError(f"config file '{p}': '/**' must hold 'ros__parameters'")
        data = dict(block[ROS_PARAMETERS] or {})
    else:
        data = dict(doc)
    if base is None:
        return data
    if not isinstance(base, str) or not base.strip():
        raise ConfigError(f"config file '{p}': {BASE_KEY} = {show(base)} must name a file")
    base_path = p.parent / base
    chain = (*chain, p.resolve())
    if base_path.resolve() in chain or len(chain) > MAX_OVERLAYS:
        names = " -> ".join(str(c.name) for c in (*chain, base_path))
        raise ConfigError(f"config file '{p}': {BASE_KEY} files go round or too deep: {names}")
    return merge_sections(_read_sections(base_path, chain), data)


def merge_sections(base: Mapping[str, Any], overlay: Mapping[str, Any]) -> dict[str, Any]:
    """`overlay` on `base`: a mapping merges key by key (recursively), any other value replaces
    the base's (a list whole)."""
    out = dict(base)
    for key, value in overlay.items():
        old = out.get(key)
        if isinstance(old, Mapping) and isinstance(value, Mapping):
            out[key] = merge_sections(old, value)
        else:
            out[key] = value
    return out


def is_overlay(path: str | Path) -> bool:
    """Whether the file names a base (rcl's params parser cannot read it: see ros_params_file)."""
    return BASE_KEY in read_yaml_mapping(path)


def flattened_params(path: str | Path) -> str:
    """The overlay `path` with its bases merged, as one ROS 2 params file."""
    body = yaml.safe_dump({WILDCARD: {ROS_PARAMETERS: read_yaml(path)}}, sort_keys=False)
    return (
        f"# Generated from config/{Path(path).name} and its base files by `make configs`; do not\n"
        "# edit: change the overlay, then regenerate (test_common_config_overlays checks it).\n"
        + body
    )


def ros_params_file(path: str | Path) -> Path:
    """A params file rclpy can read for `path`: the file itself, or for an overlay its flattened
    form, written once per content under the temporary directory (shared by every process)."""
    p = Path(path)
    if not is_overlay(p):
        return p
    text = flattened_params(p)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    out = Path(tempfile.gettempdir()) / "regrasp-params" / f"{p.stem}-{digest}.yaml"
    if not out.is_file():
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)  # atomic: a process beside this one reads the whole file or none
    return out


# Section name -> dataclass. The order is the order of the reference files.
SECTIONS: dict[str, type] = {
    "bar": Bar,
    "friction": Friction,
    "task": Task,
    "energy": Energy,
    "catch": Catch,
    "clqr": Clqr,
    "gripper": Gripper,
    "loop": Loop,
    "supervision": Supervision,
    "plant": Plant,
    "controller": Controller,
    "fast": Fast,
    "sim": Sim,
    "jaws": Jaws,
    "camera": Camera,
    "tracker": Tracker,
    "hardware": Hardware,
    "realism": Realism,
    "recovery": Recovery,
}
# One camera, one set of keys: these earlier keys said the camera's rate and latency again (for
# the controller's nominal model and for the 1-D plant), and disagreed inside shipped files. A
# file or an override that sets one is refused, naming the key that holds the fact.
ONE_CAMERA_FACT = {
    "loop.object_state_rate": "camera.rate",
    "loop.object_state_latency": "camera.latency",
    "plant.camera_rate": "camera.rate",
    "plant.camera_latency": "camera.latency",
    "hardware.camera_fps": "camera.rate",  # the camera source node's frame rate
}


def repeated_fact(old: str, value: Any, also: str = "") -> str:
    """The refusal of `old` (a key of ONE_CAMERA_FACT) set to `value`; `also`: what the file
    gave the key that holds the fact, if it set that too."""
    new = ONE_CAMERA_FACT[old]
    return (
        f"{old} = {show(value)}{also}: the camera's {new.partition('.')[2]} is one fact, read by "
        f"the simulator, the 1-D plant, the camera source and the controller alike; set {new} only"
    )


# What the control core and the 1-D plant need (`regrasp model`, the sweep on the model).
MODEL_SECTIONS = (
    "bar",
    "friction",
    "task",
    "energy",
    "catch",
    "clqr",
    "gripper",
    "loop",
    "supervision",
    "plant",
    "controller",
    "fast",
    "camera",
    "realism",
    "recovery",
)


@dataclass
class RegraspConfig:
    """All sections of a config file; a section the consumer did not ask for may be None."""

    bar: Bar
    friction: Friction
    task: Task
    energy: Energy | None = None
    catch: Catch | None = None
    clqr: Clqr | None = None
    gripper: Gripper | None = None
    loop: Loop | None = None
    supervision: Supervision | None = None
    plant: Plant | None = None
    controller: Controller | None = None
    fast: Fast | None = None
    sim: Sim | None = None
    jaws: Jaws | None = None
    camera: Camera | None = None
    tracker: Tracker | None = None
    hardware: Hardware | None = None
    realism: Realism | None = None
    recovery: Recovery | None = None
    source: str = ""

    def validate(self) -> "RegraspConfig":
        """Rules that span keys; raises ConfigError naming the bad value."""
        L = self.bar.length
        for name in ("y0", "yd"):
            v = getattr(self.task, name)
            if not 0.0 <= v <= L:
                raise ConfigError(f"task.{name} = {v} m is outside the bar [0, {L}] m (bar.length)")
        if self.supervision is not None:
            # the goal rule of the Regrasp action, so that `regrasp model` refuses what it refuses
            why = goal_refusal(self.task.yd, L, self.supervision.end_margin)
            if why:
                raise ConfigError(f"task.yd: {why}")
        if self.friction.mu < self.friction.nu:
            raise ConfigError(
                f"friction.mu = {self.friction.mu} is below friction.nu = "
                f"{self.friction.nu}: static friction cannot be lower than sliding"
            )
        for name in SECTIONS:
            sec = getattr(self, name)
            if sec is not None:
                check_choices(name, sec)
            check = getattr(sec, "check", None)
            if callable(check):
                check(self)
        return self

    def replace(self, **sections) -> "RegraspConfig":
        return dataclasses.replace(self, **sections)


def _all_defaults(cls) -> bool:
    return all(
        f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
        for f in fields(cls)
    )


def config_from_mapping(
    data: Mapping[str, Any], sections=MODEL_SECTIONS, source: str = ""
) -> RegraspConfig:
    unknown = [k for k in data if k not in SECTIONS]
    if unknown:
        close = difflib.get_close_matches(str(unknown[0]), list(SECTIONS), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ConfigError(
            f"unknown section {show(unknown[0])}{hint}; known sections: {', '.join(SECTIONS)}"
        )
    _refuse_repeated_facts(data)
    wanted = set(sections) | {"bar", "friction", "task"}
    built = {}
    for name, cls in SECTIONS.items():
        if name in data:
            built[name] = section_from_mapping(cls, name, data[name])
        elif name in wanted and _all_defaults(cls):
            built[name] = cls()  # a section whose keys all have defaults may be left out
        elif name in wanted:
            raise ConfigError(f"missing section '{name}'" + (f" in {source}" if source else ""))
    return RegraspConfig(source=source, **built).validate()


def _refuse_repeated_facts(data: Mapping[str, Any]) -> None:
    """A key of ONE_CAMERA_FACT is refused, naming the key that holds its fact (and that key's
    value where the file sets both)."""
    for old, new in ONE_CAMERA_FACT.items():
        section, _, key = old.partition(".")
        given = data.get(section)
        if not isinstance(given, Mapping) or key not in given:
            continue
        new_section, _, new_key = new.partition(".")
        also = data.get(new_section)
        both = (
            f" and {new} = {show(also[new_key])}"
            if isinstance(also, Mapping) and new_key in also
            else ""
        )
        raise ConfigError(repeated_fact(old, given[key], both))


def load_config(path: str | Path, sections=MODEL_SECTIONS) -> RegraspConfig:
    """Read and validate a config file; `sections` are those the caller needs."""
    return config_from_mapping(read_yaml(path), sections=sections, source=str(path))


def config_to_mapping(cfg: RegraspConfig) -> dict[str, Any]:
    return {
        name: section_to_mapping(getattr(cfg, name))
        for name in SECTIONS
        if getattr(cfg, name) is not None
    }


def dump_params_yaml(cfg: RegraspConfig) -> str:
    """The config as a ROS 2 params file (for nodes started with --params-file)."""
    return yaml.safe_dump({WILDCARD: {ROS_PARAMETERS: config_to_mapping(cfg)}}, sort_keys=False)


def with_overrides(cfg: RegraspConfig, overrides: Mapping[str, Any]) -> RegraspConfig:
    """A copy of cfg with `section.key` values replaced, validated like a file (bad keys
    refused)."""
    data = config_to_mapping(cfg)
    for dotted, value in overrides.items():
        section, sep, key = str(dotted).partition(".")
        if not sep or not key:
            raise ConfigError(f"override {show(dotted)} must be written section.key")
        if section not in SECTIONS:
            close = difflib.get_close_matches(section, list(SECTIONS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"unknown section {show(section)} in override {show(dotted)}{hint}")
        data.setdefault(section, {})[key] = value
    sections = [name for name in SECTIONS if name in data]
    return config_from_mapping(data, sections=sections, source=cfg.source)


def parse_override(text: str) -> tuple[str, Any]:
    """`section.key=value` (the value read as YAML: 0.1, true, [1, 2]) for command-line
    overrides."""
    key, sep, raw = text.partition("=")
    shown = show(text)
    if not sep:
        raise ConfigError(f"override {shown} must be written section.key=value")
    value = load_yaml_text(raw, f"override {shown}: the value")
    return key.strip(), value
