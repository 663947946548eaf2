"""Simulated sweep workers never share a ROS domain, not even two sweeps at once on one host: each
claims one with a lock file (regrasp_bringup.sweep.workers.claim_domain)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

import pytest

from regrasp_bringup.sweep import workers


@pytest.fixture
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    return tmp_path


def test_two_claims_get_two_domains_and_a_released_one_is_free_again(lock_dir):
    a, fd_a = workers.claim_domain(0)
    b, fd_b = workers.claim_domain(0)  # the same start: worker 0 of a second sweep
    assert a == workers.SIM_DOMAIN_BASE and b == workers.SIM_DOMAIN_BASE + 1
    os.close(fd_a)
    c, fd_c = workers.claim_domain(0)
    assert c == a
    for fd in (fd_b, fd_c):
        os.close(fd)


def test_another_process_does_not_get_a_held_domain(lock_dir):
    held, fd = workers.claim_domain(3)
    code = (
        "import tempfile, sys; tempfile.tempdir = sys.argv[1]\n"
        "from regrasp_bringup.sweep.workers import claim_domain\n"
        "print(claim_domain(3)[0])"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(lock_dir)], capture_output=True, text=True, check=True
    )
    assert int(out.stdout.strip().splitlines()[-1]) == held + 1
    os.close(fd)


def test_all_domains_taken_is_a_clear_error(lock_dir):
    fds = [workers.claim_domain(0)[1] for _ in range(workers.SIM_MAX_WORKERS)]
    with pytest.raises(RuntimeError, match="held by other regrasp runs"):
        workers.claim_domain(0)
    for fd in fds:
        os.close(fd)
