"""Issue #28: one output-directory contract for every command that writes (regrasp_bringup.outdir).

Each refusal is exit 2 with one line naming the path, no traceback, before anything runs, and no
file of the user's changed; an old output is moved to DIR.prev.N, never deleted.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from regrasp_bringup.cli import main
from regrasp_bringup.outdir import OUTPUT_MARKER, check_out_dir, prepare_out_dir
from regrasp_common.errors import ConfigError

CONFIG = str(Path(__file__).resolve().parents[2] / "config" / "sim_paper.yaml")


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    import shutil

    from regrasp_testing.bags_synthetic import write_run_bag

    p = tmp_path_factory.mktemp("outdir_bag") / "bag"
    write_run_bag(p)
    cut = p.with_name("bag_cut")  # what `--recover` takes: a recording that never closed
    shutil.copytree(p, cut)
    (cut / "metadata.yaml").unlink()
    return str(p)


def _argv(command, out, bag=None):
    if command == "model":
        return ["model", "--config", CONFIG, "--no-plots", "--out", str(out)]
    if command == "sweep":
        return [
            "sweep", "--config", CONFIG, "--n", "2", "--controllers", "regrasp", "--no-plots",
            "--quiet", "--out", str(out),
        ]  # fmt: skip
    if command == "report":
        return ["report", bag, "--out", str(out)]
    if command == "demo":
        return ["demo", "--no-record", "--out", str(out)]
    if command == "recover":
        return ["bag-info", f"{bag}_cut", "--recover", "--out", str(out)]
    raise AssertionError(command)


def _refused(capsys, argv, *named):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err  # one line
    for n in named:
        assert n in lines[0], err
    return lines[0]


def _tree(d: Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}


WRITERS = ["model", "sweep", "report", "demo", "recover"]


@pytest.mark.parametrize("command", WRITERS)
def test_a_users_directory_is_refused_and_untouched(tmp_path, capsys, bag, command):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "summary.json").write_text('{"my": "thesis numbers"}')
    before = _tree(mine)
    _refused(capsys, _argv(command, mine, bag), str(mine), OUTPUT_MARKER)
    assert _tree(mine) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


@pytest.mark.parametrize("command", WRITERS)
def test_the_root_is_refused(capsys, bag, command):
    had = os.path.lexists("/summary.json")
    _refused(capsys, _argv(command, "/", bag), "root")
    assert os.path.lexists("/summary.json") == had


@pytest.mark.parametrize("command", WRITERS)
def test_a_regular_file_is_refused(tmp_path, capsys, bag, command):
    f = tmp_path / "out"
    f.write_text("mine")
    _refused(capsys, _argv(command, f, bag), str(f), "not a directory")
    assert f.read_text() == "mine"


@pytest.mark.parametrize("command", WRITERS)
def test_a_symbolic_link_is_refused(tmp_path, capsys, bag, command):
    target = tmp_path / "target"
    target.mkdir()
    (target / OUTPUT_MARKER).write_text("")  # even one pointing at an output of ours
    (target / "summary.json").write_text("kept")
    link = tmp_path / "link"
    link.symlink_to(target)
    _refused(capsys, _argv(command, link, bag), str(link), "symbolic link")
    assert link.is_symlink() and (target / "summary.json").read_text() == "kept"


def _unwritable_even_for_root() -> Path | None:
    """A directory this process cannot create a file in although os.access says it may: sysfs
    (/sys) refuses new files to root as well. None where no such place is at hand."""
    import tempfile

    d = Path("/sys")
    if not d.is_dir() or not os.access(d, os.W_OK):
        return None
    try:
        with tempfile.TemporaryFile(dir=d):
            return None
    except OSError:
        return d


@pytest.mark.parametrize("command", ["model", "sweep", "report", "recover"])
def test_a_read_only_place_is_refused_before_the_run(tmp_path, capsys, bag, command, monkeypatch):
    ro = _unwritable_even_for_root()
    if ro is None:
        pytest.skip("no place here that os.access calls writable and that refuses a new file")
    out = ro / "regrasp-test-out"
    if command == "sweep":  # refused before the campaign, not after it
        from regrasp_bringup.sweep import workers

        def no_campaign(*a, **k):
            raise AssertionError("the campaign ran before --out was checked")

        monkeypatch.setattr(workers, "run_draws", no_campaign)
    _refused(capsys, _argv(command, out, bag), str(out), "cannot write")
    assert not out.exists()


def test_a_mode_0555_directory_is_refused(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH)
    try:
        probe = locked / "probe"
        try:
            probe.write_text("")
            probe.unlink()
            pytest.skip("this process (root) can write into a mode 0555 directory")
        except PermissionError:
            pass
        _refused(capsys, _argv("model", locked / "out", None), "cannot write")
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)


def test_an_old_output_is_kept_as_dir_prev_n(tmp_path, capsys):
    out = tmp_path / "m"
    for _ in range(3):
        assert main(_argv("model", out)) == 0
    capsys.readouterr()
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["m", "m.prev.1", "m.prev.2"]
    for n in names:
        assert (tmp_path / n / OUTPUT_MARKER).is_file() and (
            tmp_path / n / "summary.json"
        ).is_file()


def test_a_report_keeps_the_old_one_and_a_users_file_in_it(tmp_path, capsys, bag):
    out = tmp_path / "r"
    assert main(_argv("report", out, bag)) == 0
    (out / "notes.txt").write_text("added by hand")
    assert main(_argv("report", out, bag)) == 0
    capsys.readouterr()
    assert (tmp_path / "r.prev.1" / "notes.txt").read_text() == "added by hand"
    assert (out / "summary.json").is_file() and not (out / "notes.txt").exists()


def test_dir_prev_as_a_symbolic_link_is_left_alone(tmp_path, capsys):
    mine = tmp_path / "elsewhere"
    mine.mkdir()
    (mine / "data.csv").write_text("1,2,3")
    out = tmp_path / "m"
    assert main(_argv("model", out)) == 0
    (tmp_path / "m.prev").symlink_to(mine)  # the older version's name
    (tmp_path / "m.prev.1").symlink_to(mine)
    assert main(_argv("model", out)) == 0
    capsys.readouterr()
    assert (tmp_path / "m.prev").is_symlink() and (tmp_path / "m.prev.1").is_symlink()
    assert (mine / "data.csv").read_text() == "1,2,3" and sorted(os.listdir(mine)) == ["data.csv"]
    assert (tmp_path / "m.prev.2" / "summary.json").is_file()


def test_recover_twice_keeps_the_first_bag(tmp_path, capsys, bag):
    out = tmp_path / "rec"
    assert main(_argv("recover", out, bag)) == 0
    assert (out / OUTPUT_MARKER).is_file() and (out / "metadata.yaml").is_file()
    assert main(_argv("recover", out, bag)) == 0
    capsys.readouterr()
    assert (tmp_path / "rec.prev.1" / "metadata.yaml").is_file()


def test_check_out_dir_writes_nothing(tmp_path):
    out = tmp_path / "a" / "b"
    check_out_dir(out)
    assert list(tmp_path.iterdir()) == []
    assert prepare_out_dir(out) is None and (out / OUTPUT_MARKER).is_file()


def test_a_marker_that_is_a_link_does_not_make_a_directory_ours(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "thesis.tex").write_text("x")
    (tmp_path / "m").write_text("")
    (d / OUTPUT_MARKER).symlink_to(tmp_path / "m")
    with pytest.raises(ConfigError, match="not a regrasp output"):
        check_out_dir(d)


def test_an_empty_path_is_refused():
    with pytest.raises(ConfigError, match="empty path"):
        check_out_dir("")
