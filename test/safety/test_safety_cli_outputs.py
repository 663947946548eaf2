"""CLI errors exit 2 with a message and no traceback before anything is moved or written, and
`regrasp demo --out` never deletes or writes over what the project did not write."""

from __future__ import annotations

import pytest

from regrasp_bringup.cli import main
from regrasp_bringup.outdir import OUTPUT_MARKER, prepare_out_dir


def _ours(d, text="old run"):
    d.mkdir(parents=True)
    (d / OUTPUT_MARKER).write_text("")
    (d / "summary.json").write_text(text)
    return d


def _run(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    return code, err


def test_bad_seed_moves_nothing(tmp_path, capsys):
    out = _ours(tmp_path / "demo")
    code, err = _run(["demo", "--seed", "-1", "--out", str(out)], capsys)
    assert code == 2 and "seed" in err and "Traceback" not in err
    assert (out / "summary.json").read_text() == "old run"
    assert not (tmp_path / "demo.prev").exists()


@pytest.mark.parametrize(
    "argv, named",
    [
        (["--yd", "5"], "--yd"),
        (["--timeout", "0"], "--timeout"),
        (["--timeout", "nan"], "--timeout"),
        (["--config", "/nonexistent.yaml"], "nonexistent"),
        (["--inject", "kill=sim@slide"], "'sim'"),
    ],
)
def test_bad_input_moves_nothing(tmp_path, capsys, argv, named):
    out = _ours(tmp_path / "demo")
    code, err = _run(["demo", "--out", str(out)] + argv, capsys)
    assert code == 2 and named in err and "Traceback" not in err
    assert (out / "summary.json").read_text() == "old run"
    assert not (tmp_path / "demo.prev").exists()


def test_a_users_directory_is_never_written_over(tmp_path, capsys):
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "chapter1.tex").write_text("precious")
    code, err = _run(["demo", "--out", str(mine)], capsys)
    assert code == 2 and OUTPUT_MARKER in err and "Traceback" not in err
    assert [p.name for p in mine.iterdir()] == ["chapter1.tex"]
    assert not (tmp_path / "thesis.prev").exists()


def test_a_users_dir_prev_is_never_touched(tmp_path):
    # DIR.prev.1 a user's directory (no marker): the old output goes to DIR.prev.2 instead
    out = _ours(tmp_path / "demo")
    kept = tmp_path / "demo.prev.1"
    kept.mkdir()
    (kept / "notes.txt").write_text("kept by hand")
    assert prepare_out_dir(out) == tmp_path / "demo.prev.2"
    assert (kept / "notes.txt").read_text() == "kept by hand"
    assert (tmp_path / "demo.prev.2" / "summary.json").read_text() == "old run"


def test_our_own_outputs_rotate_and_none_is_deleted(tmp_path):
    # issue #28: DIR and DIR.prev both ours and holding a user's file: nothing is deleted
    out = _ours(tmp_path / "demo", "second")
    (out / "mine.txt").write_text("user's note in the newer output")
    older = _ours(tmp_path / "demo.prev.1", "first")
    (older / "mine.txt").write_text("user's note in the older output")
    prepare_out_dir(out)
    assert (older / "summary.json").read_text() == "first"
    assert (older / "mine.txt").read_text() == "user's note in the older output"
    assert (tmp_path / "demo.prev.2" / "summary.json").read_text() == "second"
    assert (tmp_path / "demo.prev.2" / "mine.txt").read_text() == "user's note in the newer output"
    assert sorted(p.name for p in out.iterdir()) == [OUTPUT_MARKER]


def test_a_file_as_out_is_refused(tmp_path, capsys):
    f = tmp_path / "out"
    f.write_text("x")
    code, err = _run(["demo", "--out", str(f)], capsys)
    assert code == 2 and "not a directory" in err and f.read_text() == "x"


def test_a_graph_that_never_comes_up_still_writes_its_summary(tmp_path, capsys, monkeypatch):
    # A host too busy to bring the graph up (the recorder never sees its topics): no regrasp
    # starts; the demo says why in summary.json and exits 1, no traceback.
    import json

    from regrasp_bringup import session

    def never_up(*args, **kwargs):
        raise RuntimeError("the recorder did not find the topics ['gripper_state'] within 20.0 s")

    monkeypatch.setattr(session, "RegraspSession", never_up)
    out = tmp_path / "demo"
    code = main(["demo", "--no-record", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1 and "Traceback" not in captured.err
    s = json.loads((out / "summary.json").read_text())
    assert s["success"] is False and "did not find the topics" in s["reason"]
    assert s["dropped"] is None and s["phases"] == []
