"""Issue #28, bags: random bytes in the middle of a demo-like bag (images, a chunk per recorder
flush). `report` and `replay` refuse it with exit 2, one line pointing to `bag-info --recover`, no
traceback, nothing moved; `bag-info --recover` brings back what precedes the damage and every whole
chunk after it, and the recovered bag reports. A bag with frames of two sizes makes a frame strip.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from regrasp_bringup.bags import open_bag
from regrasp_bringup.bags.recover import recover
from regrasp_bringup.cli import main
from regrasp_bringup.outdir import OUTPUT_MARKER

MIB = 1 << 20


@pytest.fixture(scope="module")
def clean_bag(tmp_path_factory):
    from regrasp_testing.bags_synthetic import write_run_bag

    p = tmp_path_factory.mktemp("damage") / "bag"
    write_run_bag(p, images=((160, 120),), flush_every=100)
    return p


def _damaged(clean: Path, dst: Path, how: str) -> Path:
    shutil.copytree(clean, dst)
    f = next(dst.glob("*.mcap"))
    data = f.read_bytes()
    rng = np.random.default_rng(28)
    mid = len(data) // 2
    if how == "insert":  # 4 MiB of random bytes in the middle (the file grows by them)
        data = data[:mid] + rng.bytes(4 * MIB) + data[mid:]
    else:  # overwritten: 1 MiB of the middle replaced
        data = data[: mid - MIB // 2] + rng.bytes(MIB) + data[mid + MIB // 2 :]
    f.write_bytes(data)
    return dst


def _exit_2_one_line(capsys, argv, *named):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and len(lines[0]) <= 1000, err[:3000]
    for n in named:
        assert n in lines[0], lines[0]


@pytest.mark.parametrize("how", ["insert", "overwrite"])
def test_report_refuses_a_damaged_bag_and_moves_nothing(tmp_path, capsys, clean_bag, how):
    bag = _damaged(clean_bag, tmp_path / "bag", how)
    out = tmp_path / "report"
    out.mkdir()
    (out / OUTPUT_MARKER).write_text("")
    (out / "summary.json").write_text("the last good report")
    _exit_2_one_line(capsys, ["report", str(bag), "--out", str(out)], str(bag), "--recover")
    assert (out / "summary.json").read_text() == "the last good report"
    assert not list(tmp_path.glob("report.prev*"))


@pytest.mark.parametrize("how", ["insert", "overwrite"])
def test_replay_refuses_a_damaged_bag_before_publishing(tmp_path, capsys, clean_bag, how):
    bag = _damaged(clean_bag, tmp_path / "bag", how)
    _exit_2_one_line(capsys, ["replay", str(bag), "--rate", "100"], str(bag), "--recover")


@pytest.mark.parametrize("how", ["insert", "overwrite"])
def test_recover_reads_on_past_the_damage(tmp_path, capsys, clean_bag, how):
    bag = _damaged(clean_bag, tmp_path / "bag", how)
    with open_bag(clean_bag) as b:
        total = b.message_count
    out = tmp_path / "rec"
    assert main(["bag-info", str(bag), "--recover", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "stopped at byte" in text and "read on past it" in text
    with open_bag(out) as b:
        got = b.message_count
        for m in b.messages():
            b.deserialize(m)  # every recovered message reads
    # what precedes the damage and the whole chunks after it: most of the run
    assert 0.4 * total < got <= total
    assert main(["report", str(out), "--out", str(tmp_path / "report")]) == 0
    capsys.readouterr()
    assert (tmp_path / "report" / "summary.json").is_file()


def test_recover_of_a_file_that_is_all_random_says_so(tmp_path):
    from regrasp_bringup.bags import BagError

    d = tmp_path / "bag"
    d.mkdir()
    (d / "bag.mcap").write_bytes(np.random.default_rng(1).bytes(64 * 1024))
    with pytest.raises(BagError, match="nothing to recover"):
        recover(d, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_frame_strip_of_two_image_sizes(tmp_path):
    import cv2
    from regrasp_testing.bags_synthetic import T0, write_run_bag

    from regrasp_bringup.frames import write_frame_strip

    bag = tmp_path / "bag"
    write_run_bag(bag, images=((64, 48), (160, 120)))  # the size changes every 10 frames
    # phases at frames of either size (stamps: T0 + k * 5 ms, a frame every 10 periods)
    phases = [
        {"name": "impulse", "start_s": T0 + 0.2},  # 64 x 48
        {"name": "energy_pumping", "start_s": T0 + 0.25},  # 160 x 120
        {"name": "slide", "start_s": T0 + 0.9},  # 160 x 120
        {"name": "hold", "start_s": T0 + 1.3},  # 64 x 48
    ]
    png = write_frame_strip(bag, phases, tmp_path / "frames.png")
    assert png is not None
    img = cv2.imread(str(png))
    # every tile at the first frame's height, the larger ones scaled down to it
    assert img.shape[0] == 48
    assert img.shape[1] == 4 * (int(64 * 0.7) - int(64 * 0.3))  # 160 x 120 scaled to 64 x 48
