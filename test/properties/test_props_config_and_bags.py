"""Property tests of the ROS-free readers: the config loader and the bag readers. Whatever they
are given, they return a valid result or refuse it with their own error (ConfigError, BagError)
naming the problem; nothing else escapes (no TypeError, KeyError, ... from deep inside)."""

from __future__ import annotations

import copy
import shutil

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from regrasp_testing.properties import CONFIG, PROPS

from regrasp_bringup.bags import BagError, open_bag
from regrasp_bringup.bags.recover import recover
from regrasp_common.config import (
    ROS_PARAMETERS,
    WILDCARD,
    ConfigError,
    config_from_mapping,
    read_yaml,
)

BASE = read_yaml(CONFIG)
SECTION_KEYS = [(s, k) for s, sec in BASE.items() if isinstance(sec, dict) for k in sec]

leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
value = st.recursive(
    leaf,
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=5), c, max_size=3),
    max_leaves=6,
)


@st.composite
def mutated_config(draw):
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        kind = draw(st.sampled_from(["set", "drop", "add", "section"]))
        section, key = draw(st.sampled_from(SECTION_KEYS))
        if not isinstance(data.get(section), dict):
            continue  # replaced by a non-mapping before
        if kind == "set":
            data[section][key] = draw(value)
        elif kind == "drop":
            data[section].pop(key, None)
        elif kind == "add":
            data[section][draw(st.text(min_size=1, max_size=8))] = draw(value)
        else:
            data[section] = draw(value)
    return data


@PROPS
@given(mutated_config())
def test_the_config_loader_accepts_or_refuses_by_name(data):
    try:
        cfg = config_from_mapping(data, sections=tuple(BASE))
    except ConfigError as exc:
        assert str(exc)
        return
    assert cfg.bar is not None and cfg.bar.length > 0.0


@PROPS
@given(st.text(max_size=200))
def test_any_text_as_a_params_file(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("cfg") / "cfg.yaml"
    p.write_text(text)
    try:
        read_yaml(p)
    except ConfigError:
        pass
    p.write_text(yaml.safe_dump({WILDCARD: {ROS_PARAMETERS: {"bar": text}}}))
    try:
        read_yaml(p)
    except ConfigError:
        pass


_BASE_BAGS: dict = {}


def _small_bag(path, storage):
    """A copy of a 60-message bag (written once per storage)."""
    if storage not in _BASE_BAGS:
        import tempfile
        from pathlib import Path

        _BASE_BAGS[storage] = _write_bag(Path(tempfile.mkdtemp()) / "bag", storage)
    shutil.copytree(_BASE_BAGS[storage], path)
    return path


def object_state_cdr(i: int) -> bytes:
    from rclpy.serialization import serialize_message

    from regrasp_interfaces.msg import ObjectState

    msg = ObjectState(y=float(i), valid=True)
    msg.header.stamp.sec = i
    return serialize_message(msg)


def _write_bag(path, storage):
    from regrasp_bringup.bags.typestore import regrasp_typestore
    from regrasp_bringup.bags.writer import BagWriter

    store = regrasp_typestore()
    with BagWriter(path, storage, store) as w:
        w.add_topic("/regrasp/object_state", "regrasp_interfaces/msg/ObjectState")
        for i in range(60):
            w.write("/regrasp/object_state", (1 + i) * 10**6, object_state_cdr(i))
            if i % 20 == 19:
                w.flush()
    return path


@settings(PROPS, max_examples=20)
@given(
    storage=st.sampled_from(["mcap", "sqlite3"]),
    edits=st.lists(
        st.tuples(st.floats(min_value=0.0, max_value=1.0), st.binary(min_size=1, max_size=16)),
        max_size=4,
    ),
    cut=st.one_of(st.none(), st.floats(min_value=0.0, max_value=1.0)),
    metadata=st.booleans(),
)
def test_bag_readers_on_damaged_bags(tmp_path_factory, storage, edits, cut, metadata):
    root = tmp_path_factory.mktemp("bag")
    bag = _small_bag(root / "bag", storage)
    (f,) = [p for p in bag.iterdir() if p.suffix in (".mcap", ".db3")]
    data = bytearray(f.read_bytes())
    for where, junk in edits:
        at = int(where * max(len(data) - 1, 0))
        data[at : at + len(junk)] = junk
    if cut is not None:
        data = data[: int(cut * len(data))]
    f.write_bytes(bytes(data))
    if not metadata:
        (bag / "metadata.yaml").unlink()
    try:
        with open_bag(bag) as b:
            for m in b.messages():
                b.deserialize(m)
    except BagError as exc:
        assert str(bag) in str(exc) or bag.name in str(exc)
    try:
        r = recover(bag, root / "fixed")
        with open_bag(r.bag) as b:  # what recover writes is a whole bag
            n = sum(1 for _ in b.messages())
        assert n == sum(r.counts.values())
    except BagError:
        pass
    shutil.rmtree(root, ignore_errors=True)
