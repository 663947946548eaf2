"""Issue #28: a ROS domain is held by one regrasp run at a time (regrasp_common.domains): a second
run on a held domain is refused with exit 2 naming the holder, or, without ROS_DOMAIN_ID, takes
another free one; a child of the holder may use the holder's domain."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from regrasp_common import domains

HOLD = textwrap.dedent(
    """
    import os, sys, time
    from regrasp_common.domains import hold_domain
    lock = hold_domain(int(sys.argv[1]), "regrasp sweep (test)")
    print("held", flush=True)
    time.sleep(60)
    """
)


@pytest.fixture
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setenv(domains.LOCK_DIR_VAR, str(tmp_path))
    monkeypatch.delenv(domains.HOLDER_VAR, raising=False)
    return tmp_path


@pytest.fixture
def other_run(lock_dir):
    """Another process holding domain 215 (as a sweep's first worker does)."""
    p = subprocess.Popen(
        [sys.executable, "-c", HOLD, "215"],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, domains.LOCK_DIR_VAR: str(lock_dir)},
    )
    assert p.stdout.readline().strip() == "held"
    yield p
    p.kill()
    p.wait()


def test_a_held_domain_is_refused_naming_the_holder(other_run):
    with pytest.raises(
        domains.DomainHeld, match=r"ROS domain 215 is held by pid \d+ \(regrasp sweep"
    ):
        domains.hold_domain(215, "regrasp demo")


def test_a_run_without_ros_domain_id_takes_a_free_one(other_run):
    env = {}
    a = domains.hold_run_domain("first", env=env)
    assert a.domain == 0 and env["ROS_DOMAIN_ID"] == "0"
    # another process holding 0 as well: the next run goes to the first free of FREE_DOMAINS
    code = textwrap.dedent(
        """
        import os, sys
        from regrasp_common.domains import hold_run_domain
        env = {}
        lock = hold_run_domain("second", env=env)
        print(env["ROS_DOMAIN_ID"])
        """
    )
    env2 = {k: v for k, v in os.environ.items() if k != domains.HOLDER_VAR}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env2, check=True
    )
    assert int(out.stdout.strip()) == domains.FREE_DOMAINS[0]
    a.release()


def test_demo_and_bringup_on_a_held_domain_exit_2(other_run, capsys, monkeypatch, tmp_path):
    from regrasp_bringup.cli import main

    monkeypatch.setenv("ROS_DOMAIN_ID", "215")
    for argv in (
        ["demo", "--no-record", "--out", str(tmp_path / "out")],
        ["bringup", "--duration", "0.1"],
    ):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2 and "ROS domain 215 is held by pid" in err and "Traceback" not in err
        assert len([ln for ln in err.splitlines() if ln.strip()]) == 1
    assert not (tmp_path / "out").exists()


def test_the_holders_child_may_use_its_domain(lock_dir):
    lock = domains.hold_domain(150, "regrasp tests")
    code = "from regrasp_common.domains import hold_domain; print(hold_domain(150, 'child').fd)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "-1"  # the parent's lock, not one of its own
    env = {k: v for k, v in os.environ.items() if k != domains.HOLDER_VAR}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode != 0 and "is held by pid" in r.stderr
    lock.release()


def test_a_released_domain_is_free_again(lock_dir):
    a = domains.hold_domain(120, "a")
    a.release()
    b = domains.try_hold(120, "b", reentrant=False)
    assert b is not None and b.fd >= 0
    b.release()
