"""Numbers come from commands: every marked table in README.md and docs/ is what its results/ file
gives (regrasp_bringup.results_registry), and the check catches a table typed by hand."""

import json
import shutil
from pathlib import Path

import pytest

from regrasp_bringup.commands.results import register_producers
from regrasp_bringup.results_registry import (
    DOC_FILES,
    REGISTRY,
    doc_blocks,
    rendered,
    rewrite_tables,
    stale_tables,
)

register_producers()

ROOT = Path(__file__).resolve().parents[2]


def test_every_table_in_the_docs_is_its_results_file():
    assert stale_tables(ROOT) == []


def test_markers_name_producers_and_results_carry_their_commands():
    marked = {name for rel in DOC_FILES for name, _ in doc_blocks((ROOT / rel).read_text())}
    assert {"model_real", "model_one_at_a_time", "model_fast", "sim_fast", "demo_bag"} <= marked
    for name in marked:
        assert name in REGISTRY
        s = json.loads((ROOT / "results" / f"{name}.json").read_text())
        assert s["producer"] == name
        assert s["commands"] and all(c.startswith("regrasp ") for c in s["commands"])


def test_a_hand_edited_table_is_caught(tmp_path):
    for rel in (*DOC_FILES, "results"):
        src = ROOT / rel
        dst = tmp_path / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst)
        else:
            shutil.copy2(src, dst)
    readme = tmp_path / "README.md"
    text = readme.read_text()
    body = rendered(ROOT, "model_real")
    assert body in text
    readme.write_text(text.replace(body, body.replace("| `regrasp` |", "| `regrasp` (typed) |")))
    assert stale_tables(tmp_path) == ["README.md: model_real"]
    assert rewrite_tables(tmp_path) == ["README.md"]
    assert stale_tables(tmp_path) == []


def test_a_missing_results_file_is_named(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text(
        "<!-- results:model_real -->\n<!-- /results:model_real -->\n"
    )
    for rel in DOC_FILES[1:]:
        (tmp_path / rel).write_text("")
    assert stale_tables(tmp_path) == ["README.md: model_real (results/model_real.json is missing)"]
    # a table with no results yet is left as it is, and named (no traceback from `regrasp
    # results` after its campaigns ran)
    missing: list[str] = []
    assert rewrite_tables(tmp_path, missing) == []
    assert missing == ["README.md: model_real"]
    assert (tmp_path / "README.md").read_text().startswith("<!-- results:model_real -->\n<!--")
