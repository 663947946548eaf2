"""Results carry their code (regrasp_bringup.results_code): a producer's sources are its import
closure, each results/*.json records their digest, and a change to one of them makes the result
stale by name, while a change elsewhere does not."""

import argparse
import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from regrasp_bringup.commands.results import register_producers
from regrasp_bringup.results_code import (
    code_record,
    import_closure,
    producer_sources,
    project_modules,
    stale_results,
)
from regrasp_bringup.results_registry import REGISTRY

register_producers()

ROOT = Path(__file__).resolve().parents[2]


def _write(root: Path, rel: str, text: str) -> Path:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture
def tiny(tmp_path):
    """A project of two packages: a.main imports a.util (relatively, inside a function) and
    b.used; b.unused is imported by nobody."""
    _write(tmp_path, "src/a/a/__init__.py", "")
    _write(tmp_path, "src/a/a/main.py", "import b.used\n\ndef f():\n    from .util import g\n")
    _write(tmp_path, "src/a/a/util.py", "from b import used as _u\n")
    _write(tmp_path, "src/a/a/data/robot.urdf", "<robot/>")
    _write(tmp_path, "src/b/b/__init__.py", "")
    _write(tmp_path, "src/b/b/used.py", "import numpy\n")
    _write(tmp_path, "src/b/b/unused.py", "")
    _write(tmp_path, "src/b/test/test_b.py", "import b.unused\n")
    _write(tmp_path, "config/x.yaml", "a: 1\n")
    return tmp_path


def test_the_closure_follows_every_import_and_no_other(tiny):
    mods = project_modules(tiny)
    assert "b.test.test_b" not in mods and "test_b" not in mods  # tests are not sources
    assert import_closure({"a.main"}, mods) == {"a", "a.main", "a.util", "b", "b.used"}


def _producer(module: str):
    """A registered producer re-pointed at the tiny project's module (commands run nothing)."""

    def collect(_):
        return {}

    collect.__module__ = module
    return replace(REGISTRY["model_real"], commands=(), collect=collect, table=collect)


def test_a_result_goes_stale_when_a_source_changes_and_names_it(tiny, monkeypatch):
    monkeypatch.setattr("regrasp_bringup.results_code.NODE_STARTERS", frozenset())
    p = _producer("a.main")
    rels = {f.relative_to(tiny).as_posix() for f in producer_sources(p, tiny)}
    assert {"src/a/a/main.py", "src/a/a/util.py", "src/b/b/used.py"} <= rels
    assert "src/a/a/data/robot.urdf" in rels and "config/x.yaml" in rels
    assert "src/b/b/unused.py" not in rels
    (tiny / "results").mkdir()
    (tiny / "results" / "p.json").write_text(json.dumps({"code": code_record(p, tiny)}))
    registry = {"p": p}
    assert stale_results(tiny, registry) == []
    (tiny / "src/b/b/unused.py").write_text("x = 1\n")  # not a source of p
    assert stale_results(tiny, registry) == []
    (tiny / "src/b/b/used.py").write_text("import numpy  # changed\n")
    (stale,) = stale_results(tiny, registry)
    assert stale.startswith("p: ") and "src/b/b/used.py" in stale
    (tiny / "config/y.yaml").write_text("b: 2\n")
    assert "+config/y.yaml" in stale_results(tiny, registry)[0]


def test_a_result_without_a_digest_or_file_is_stale(tiny):
    p = _producer("a.main")
    (tiny / "results").mkdir()
    (tiny / "results" / "p.json").write_text("{}")
    assert "no code digest" in stale_results(tiny, {"p": p})[0]
    assert "missing" in stale_results(tiny, {"q": p})[0]


def test_a_producer_that_starts_nodes_depends_on_every_node():
    files = {f.relative_to(ROOT).as_posix() for f in producer_sources(REGISTRY["real_time"], ROOT)}
    for node in ("sim_node", "tracker_node", "supervisor_node", "robot_state_node"):
        assert any(f.endswith(f"/{node}.py") for f in files), node
    assert "config/sim_paper.yaml" in files
    assert not any("/test/" in f for f in files)


def _check(tmp: Path, monkeypatch, strict: bool) -> int:
    from regrasp_bringup.commands import results as cmd

    monkeypatch.chdir(tmp)
    args = argparse.Namespace(
        list=False, only="demo_bag", check=True, strict=strict, tables=False, light=False
    )
    return cmd.run(args)


def test_check_strict_fails_on_a_stale_result_and_check_alone_does_not(tmp_path, monkeypatch):
    """In a copy of the repository: the demo_bag result made at today's code passes both; one
    source changed (a comment) fails --strict only, naming the file."""
    for rel in ("README.md", "docs", "results", "config", "src"):
        src = ROOT / rel
        (shutil.copytree if src.is_dir() else shutil.copy2)(
            src,
            tmp_path / rel,
            **({"ignore": shutil.ignore_patterns("__pycache__")} if src.is_dir() else {}),
        )
    path = tmp_path / "results" / "demo_bag.json"
    summary = json.loads(path.read_text())
    summary["code"] = code_record(REGISTRY["demo_bag"], tmp_path)
    path.write_text(json.dumps(summary))
    assert _check(tmp_path, monkeypatch, strict=True) == 0
    scene = tmp_path / "src/regrasp_sim/regrasp_sim/scene.py"
    scene.write_text(scene.read_text() + "\n# changed\n")
    assert _check(tmp_path, monkeypatch, strict=False) == 0
    assert _check(tmp_path, monkeypatch, strict=True) == 1
