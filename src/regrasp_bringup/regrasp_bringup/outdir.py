"""The one output-directory contract of every `regrasp` command that writes a directory.

`model`, `demo`, `sweep`, `report` (`--out DIR`) and `bag-info --recover` (`--out DST`) all go
through this module; `replay` writes nothing, `results` writes only its own files under the
repository's results/ and the docs' generated tables.

The contract (README "Output directories", docs/bags.md):

* Every directory a command writes holds the marker file OUTPUT_MARKER (a regular file, not a
  link). Only such a directory is ever moved by a later run.
* Refused with a ConfigError (the CLI's exit 2) before anything runs, naming the path and why:
  an empty path; the file-system root; a symbolic link (the link itself, whatever it points to);
  something that exists and is not a directory (a regular file, a device, a socket); a directory
  that is not empty and is not a regrasp output (no marker: a user's directory, whatever is in
  it); a place the process cannot write (the directory itself, or for one that does not exist
  yet, its nearest existing parent; checked with os.access and a real probe file, created and
  removed at once, so a read-only mount is caught for root too).
* An old output (the marker in it) is kept, never deleted: it is renamed to DIR.prev.N, N one
  more than the largest N already there (DIR.prev.1, DIR.prev.2, ...), so every earlier run stays
  until the user removes it. A user's file that was put into an old output moves with it. A
  DIR.prev.N that exists in any form (a link, a file, a user's directory) is never touched: the
  next free N is taken. (An unnumbered DIR.prev of an older version is left alone as well.)
* `check_out_dir` only looks; `prepare_out_dir` checks again (the state may have changed), then
  moves the old output aside and creates DIR with its marker. Call `check_out_dir` with the other
  input checks, `prepare_out_dir` when the run starts.

ROS-free (plain pathlib / os), unit-tested in test/safety/test_safety_out_dirs.py.
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
from pathlib import Path

from regrasp_common.errors import ConfigError

# Every directory the project writes holds this file; only such directories are ever moved.
OUTPUT_MARKER = ".regrasp-output"
PREV = ".prev."
# How many DIR.prev.N renames are tried when others appear meanwhile.
_RENAME_TRIES = 100


def is_output(d: Path) -> bool:
    """True when `d` is a real directory holding the marker as a regular file (not a link)."""
    try:
        st = os.lstat(d / OUTPUT_MARKER)
    except OSError:
        return False
    return stat.S_ISREG(st.st_mode) and not Path(d).is_symlink() and Path(d).is_dir()


def _nonempty(d: Path) -> bool:
    with os.scandir(d) as it:
        return any(True for _ in it)


def _probe_writable(d: Path, option: str, what: Path) -> None:
    """Refuse when `d` cannot be written: os.access, then a probe file created and removed (root
    passes os.access on a directory of mode 0555, a read-only mount fails the probe)."""
    if not os.access(d, os.W_OK | os.X_OK):
        raise ConfigError(f"{option} {what}: cannot write in '{d}' (permission denied)")
    try:
        with tempfile.TemporaryFile(dir=d, prefix=".regrasp-probe-"):
            pass
    except OSError as exc:
        raise ConfigError(
            f"{option} {what}: cannot write in '{d}': {exc.strerror or exc}"
        ) from None


def _nearest_existing(p: Path) -> Path:
    for a in [p, *p.parents]:
        if os.path.lexists(a):
            return a
    return Path(os.sep)


def next_prev(out: Path) -> Path:
    """DIR.prev.N with N one more than the largest DIR.prev.N next to DIR (in any form)."""
    pat = re.compile(re.escape(out.name + PREV) + r"(\d{1,9})$")
    n = 0
    parent = out.parent
    try:
        names = os.listdir(parent)
    except OSError:
        names = []
    for name in names:
        m = pat.match(name)
        if m:
            n = max(n, int(m.group(1)))
    return parent / f"{out.name}{PREV}{n + 1}"


def check_out_dir(path: str | Path, option: str = "--out") -> Path:
    """The checks of the contract (module doc); raises ConfigError, writes and moves nothing.
    Returns the path as given (a Path)."""
    text = str(path)
    if not text.strip():
        raise ConfigError(f"{option} {text!r}: an empty path; give a directory")
    if "\0" in text:
        raise ConfigError(f"{option} {text!r}: the path holds a NUL byte")
    out = Path(text)
    try:
        if out.is_symlink():
            raise ConfigError(
                f"{option} {out}: is a symbolic link (to '{os.readlink(out)}'); give a real "
                "directory, a link is never written through or moved"
            )
        resolved = out.resolve()
        if resolved == Path(resolved.anchor):
            raise ConfigError(
                f"{option} {out}: is the file-system root; give a directory of its own"
            )
        if os.path.lexists(out):
            if not out.is_dir():
                raise ConfigError(
                    f"{option} {out}: exists and is not a directory; give a directory "
                    "(a file is never written over)"
                )
            if _nonempty(out) and not is_output(out):
                raise ConfigError(
                    f"{option} {out}: the directory exists, is not empty and is not a regrasp "
                    f"output (no {OUTPUT_MARKER} in it): refusing to move or write over it; "
                    f"choose another {option}"
                )
            _probe_writable(out, option, out)
            if is_output(out):  # it will be renamed to DIR.prev.N: the parent must take it
                _probe_writable(resolved.parent, option, out)
        else:
            base = _nearest_existing(out.absolute())
            if base.is_symlink() and not base.exists():
                raise ConfigError(f"{option} {out}: '{base}' is a dangling symbolic link")
            if not base.is_dir():
                raise ConfigError(f"{option} {out}: '{base}' exists and is not a directory")
            _probe_writable(base, option, out)
    except ConfigError:
        raise
    except (OSError, ValueError) as exc:  # a name too long, a loop of links, ...
        raise ConfigError(f"{option} {text!r}: cannot be used: {exc}") from None
    return out


def prepare_out_dir(
    path: str | Path, command: str = "", option: str = "--out", create: bool = True
) -> Path | None:
    """Check again, move an old output to DIR.prev.N, create DIR with its marker. Returns where
    the old output went, or None. Raises ConfigError as check_out_dir does.

    create=False (a bag, which its writer must create itself): DIR is left absent (an empty
    directory there is removed) and the caller marks it with mark_out_dir once it exists."""
    out = check_out_dir(path, option)
    moved = None
    try:
        if os.path.lexists(out) and is_output(out) and _nonempty(out):
            for _ in range(_RENAME_TRIES):
                prev = next_prev(out)
                if os.path.lexists(prev):
                    continue
                try:
                    # rename(2) replaces an empty directory silently: mkdir first makes the name
                    # ours, so nothing that appeared meanwhile is replaced.
                    os.mkdir(prev)
                except FileExistsError:
                    continue
                os.rename(out, prev)
                moved = prev
                break
            else:  # pragma: no cover - a hundred names taken while we tried
                raise ConfigError(f"{option} {out}: could not find a free {out.name}{PREV}N")
        if not create:
            if os.path.lexists(out):
                os.rmdir(out)  # empty (a non-empty one was refused or moved): nothing is lost
            out.parent.mkdir(parents=True, exist_ok=True)
            return moved
        out.mkdir(parents=True, exist_ok=True)
        mark_out_dir(out, command)
    except ConfigError:
        raise
    except OSError as exc:
        raise ConfigError(f"{option} {out}: cannot create the directory: {exc}") from None
    return moved


def mark_out_dir(path: str | Path, command: str = "") -> None:
    """Put the marker into a directory a command created itself (a bag the writer made)."""
    who = f"`regrasp {command}`" if command else "`regrasp`"
    (Path(path) / OUTPUT_MARKER).write_text(
        f"written by {who}; the next run moves this directory to {Path(path).name}{PREV}N "
        "(never deletes it)\n"
    )


__all__ = [
    "OUTPUT_MARKER",
    "check_out_dir",
    "prepare_out_dir",
    "mark_out_dir",
    "is_output",
    "next_prev",
]
