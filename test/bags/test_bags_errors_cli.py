"""Bad bags give a clear BagError naming the bag; the CLI commands on good and bad bags."""

from __future__ import annotations

import json

import pytest
from regrasp_testing.bags_synthetic import write_run_bag

from regrasp_bringup.bags import BagError, bag_info, open_bag
from regrasp_bringup.cli import main as cli


@pytest.fixture(scope="module")
def run_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "bag"
    write_run_bag(path)
    return path


def _truncated_copy(src, dst, fraction=0.5):
    import shutil

    shutil.copytree(src, dst)
    (f,) = [p for p in dst.iterdir() if p.suffix in (".mcap", ".db3")]
    data = f.read_bytes()
    f.write_bytes(data[: int(len(data) * fraction)])
    return dst


def _bag_without_definition(path):
    from rosbags.rosbag2 import Writer

    w = Writer(path, version=9)
    w.open()
    c = w.add_connection("/foo/bar", "foo_msgs/msg/Bar", msgdef="", rihs01="RIHS01_" + "0" * 64)
    w.write(c, 1, b"\x00\x01\x00\x00\x05\x00\x00\x00")
    w.close()
    return path


def test_missing_bag(tmp_path):
    with pytest.raises(BagError, match=r"bag '.*nope' does not exist"):
        open_bag(tmp_path / "nope")


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_truncated_bag(tmp_path, storage):
    src = tmp_path / "src"
    write_run_bag(src, storage=storage)
    bad = _truncated_copy(src, tmp_path / "cut")
    with pytest.raises(BagError, match=r"bag '.*cut'.*(truncated or corrupt|malformed)"):
        with open_bag(bad) as b:  # sqlite may only notice while reading
            for m in b.messages():
                b.deserialize(m)


def test_bag_lacking_a_type_definition(tmp_path):
    bad = _bag_without_definition(tmp_path / "nodef")
    with pytest.raises(
        BagError,
        match=r"bag '.*nodef': topic '/foo/bar' has type 'foo_msgs/msg/Bar' "
        r"with no type definition",
    ):
        open_bag(bad)


def test_directory_that_is_not_a_bag(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match=r"'.*empty' has no metadata.yaml: not a rosbag2 bag"):
        open_bag(tmp_path / "empty")


def test_bag_info_cli(run_bag, capsys):
    assert cli(["bag-info", str(run_bag)]) == 0
    out = capsys.readouterr().out
    assert "/regrasp/status" in out and "regrasp_interfaces/msg/SupervisorStatus" in out
    assert cli(["bag-info", str(run_bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info == json.loads(json.dumps(bag_info(run_bag)))
    assert info["duration_s"] == pytest.approx(1.595, abs=1e-6)
    counts = {t["name"]: t["count"] for t in info["topics"]}
    assert counts["/regrasp/status"] == 320 and counts["/regrasp/object_state"] == 318


@pytest.mark.parametrize("command", ["bag-info", "report", "replay"])
def test_cli_exit_2_naming_the_bad_bag(tmp_path, capsys, command):
    bad = _bag_without_definition(tmp_path / "nodef")
    extra = ["--out", str(tmp_path / "out")] if command == "report" else []
    assert cli([command, str(bad), *extra]) == 2
    err = capsys.readouterr().err
    assert "nodef" in err and "foo_msgs/msg/Bar" in err
    assert cli([command, str(tmp_path / "missing"), *extra]) == 2
    assert "missing' does not exist" in capsys.readouterr().err


def test_report_cli(run_bag, tmp_path, capsys):
    assert cli(["report", str(run_bag), "--out", str(tmp_path / "r")]) == 0
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["success"] is True
    assert (tmp_path / "r" / "plots" / "overview.png").exists()
    # The same run judged with 1 mm: the report is written, --check says the run failed.
    assert (
        cli(
            [
                "report",
                str(run_bag),
                "--out",
                str(tmp_path / "s"),
                "--tolerance",
                "0.001",
                "--check",
            ]
        )
        == 1
    )


def test_replay_cli_bad_arguments(run_bag, capsys):
    assert cli(["replay", str(run_bag), "--rate", "0"]) == 2
    assert "--rate 0" in capsys.readouterr().err
    assert cli(["replay", str(run_bag), "--topics", "/not/there"]) == 2
    assert "has no topic /not/there" in capsys.readouterr().err


@pytest.mark.ros
def test_replay_cli_plays_the_whole_bag(run_bag, capsys):
    assert cli(["replay", str(run_bag), "--rate", "8", "--topics", "/regrasp/status"]) == 0
    assert "replayed 320 messages" in capsys.readouterr().out
