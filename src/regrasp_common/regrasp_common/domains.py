"""A ROS domain held by one regrasp run at a time on this host (issue #28: a demo or a bringup on
a domain a running sweep held joined its graph: cross-talk).

A run holds a domain by an exclusive flock(2) on the file `regrasp-domain-<id>.lock` in the lock
directory (REGRASP_LOCK_DIR, else the system's temporary directory: shared by every user of the
host, as the DDS ports are); the lock goes with the process (no stale lock survives a SIGKILL). The
file holds the holder's pid and what it is, for the message of a run that finds it taken.

- `hold_domain(id, what)`: that domain or DomainHeld (a ConfigError: exit 2) naming the holder.
- `hold_free_domain(candidates, what)`: the first free one of `candidates`.
- `hold_run_domain(what)`: the run's domain: ROS_DOMAIN_ID when the user set it (held, or exit 2
  saying by whom), else the default 0 or, when a run holds that, the first free one of
  FREE_DOMAINS; ROS_DOMAIN_ID is then set for this process and its children.

ROS-free (fcntl, os), unit-tested in test/common/test_common_domains.py.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from regrasp_common.errors import ConfigError

LOCK_DIR_VAR = "REGRASP_LOCK_DIR"
# Set by a holder for its children: "<domain>:<pid>"; a child of the holder may use its domain.
HOLDER_VAR = "REGRASP_DOMAIN_HOLDER"
LOCK_NAME = "regrasp-domain-{domain}.lock"
DEFAULT_DOMAIN = 0
# Where a run without ROS_DOMAIN_ID goes when domain 0 is held: clear of the tests' 1..101 and the
# simulated sweeps' 215..232 (ROS 2 domain ids are 0..232 on Linux).
FREE_DOMAINS = range(102, 215)
MAX_DOMAIN = 232


# Domains this process holds (a second hold of one of them in the same process is no conflict).
_HELD_HERE: set[int] = set()


class DomainHeld(ConfigError):
    """The domain is held by another regrasp run on this host."""


@dataclass
class DomainLock:
    domain: int
    fd: int
    path: Path

    def release(self) -> None:
        if self.fd >= 0:
            _HELD_HERE.discard(self.domain)
            try:
                fcntl.flock(self.fd, fcntl.LOCK_UN)
            finally:
                os.close(self.fd)
                self.fd = -1

    def __enter__(self) -> "DomainLock":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def lock_dir() -> Path:
    return Path(os.environ.get(LOCK_DIR_VAR) or tempfile.gettempdir())


def lock_path(domain: int) -> Path:
    return lock_dir() / LOCK_NAME.format(domain=int(domain))


def _inherited(domain: int, path: Path) -> bool:
    """True when the holder is the run that started this process: it named itself in HOLDER_VAR
    (a child of a test process, a node of a bringup, on their domain)."""
    mine = os.environ.get(HOLDER_VAR, "")
    try:
        text = path.read_text(errors="replace").split()
    except OSError:
        return False
    return len(text) >= 2 and text[0] == "pid" and mine == f"{domain}:{text[1]}"


def _holder(path: Path) -> str:
    try:
        text = path.read_text(errors="replace").strip()
    except OSError:
        return "another run"
    return " ".join(text.split())[:120] or "another run"


def try_hold(domain: int, what: str = "", reentrant: bool = True) -> DomainLock | None:
    """The domain's lock, or None when another process holds it (reentrant: a domain this process
    holds already is returned as held, without a lock of its own; else it counts as taken)."""
    domain = int(domain)
    if not 0 <= domain <= MAX_DOMAIN:
        raise ConfigError(f"ROS_DOMAIN_ID = {domain} is not a ROS domain id 0..{MAX_DOMAIN}")
    if reentrant and domain in _HELD_HERE:  # held here already: one graph per process and domain
        return DomainLock(domain, -1, lock_path(domain))
    path = lock_path(domain)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except PermissionError:  # another user's lock file: flock works on a read-only descriptor
        try:
            fd = os.open(path, os.O_RDONLY)
        except OSError as exc:
            raise ConfigError(f"cannot open the domain lock '{path}': {exc.strerror}") from None
    except OSError as exc:
        raise ConfigError(f"cannot open the domain lock '{path}': {exc.strerror}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        if reentrant and _inherited(domain, path):
            return DomainLock(domain, -1, path)
        return None
    if reentrant:
        _HELD_HERE.add(domain)
        os.environ[HOLDER_VAR] = f"{domain}:{os.getpid()}"
    try:  # who holds it, for the message of a run that finds it taken
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} ({what or 'regrasp'})\n".encode(), 0)
    except OSError:
        pass
    return DomainLock(domain, fd, path)


def hold_domain(domain: int, what: str = "") -> DomainLock:
    lock = try_hold(domain, what)
    if lock is None:
        raise DomainHeld(
            f"ROS domain {int(domain)} is held by {_holder(lock_path(domain))}: a second graph "
            "on it would cross-talk; stop that run or set another ROS_DOMAIN_ID"
        )
    return lock


def hold_free_domain(candidates: Iterable[int], what: str = "") -> DomainLock:
    tried = []
    for d in candidates:
        tried.append(int(d))
        lock = try_hold(d, what)
        if lock is not None:
            return lock
    span = f"{tried[0]}..{tried[-1]}" if tried else "none"
    raise DomainHeld(f"every ROS domain of {span} is held by other regrasp runs on this host")


def hold_run_domain(what: str, env=None) -> DomainLock:
    """The domain of a run (the module doc's rule); sets ROS_DOMAIN_ID in `env` (os.environ)."""
    env = os.environ if env is None else env
    given = env.get("ROS_DOMAIN_ID", "").strip()
    if given:
        try:
            domain = int(given)
        except ValueError:
            raise ConfigError(f"ROS_DOMAIN_ID = {given[:40]!r} is not an integer") from None
        return hold_domain(domain, what)
    lock = try_hold(DEFAULT_DOMAIN, what) or hold_free_domain(FREE_DOMAINS, what)
    env["ROS_DOMAIN_ID"] = str(lock.domain)
    return lock


__all__ = [
    "DomainHeld",
    "DomainLock",
    "FREE_DOMAINS",
    "hold_domain",
    "hold_free_domain",
    "hold_run_domain",
    "lock_path",
    "try_hold",
]
