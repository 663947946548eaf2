#!/usr/bin/env python3
"""Write config/ros/<name>.yaml, the flattened ROS 2 params file of each overlay config/<name>.yaml
(a config with `base:`), for tools that read params files themselves (`make configs`). The
regrasp commands and nodes merge overlays on their own; test_common_config_overlays checks that
these files are current. With --check: exit 1 naming each stale or missing one, write nothing."""

from __future__ import annotations

import sys
from pathlib import Path

from regrasp_common.config import flattened_params, is_overlay

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    check = "--check" in argv
    out_dir = ROOT / "config" / "ros"
    stale = []
    wanted = set()
    for src in sorted((ROOT / "config").glob("*.yaml")):
        if not is_overlay(src):
            continue
        dst = out_dir / src.name
        wanted.add(dst.name)
        text = flattened_params(src)
        if dst.is_file() and dst.read_text(encoding="utf-8") == text:
            continue
        stale.append(dst.relative_to(ROOT))
        if not check:
            out_dir.mkdir(exist_ok=True)
            dst.write_text(text, encoding="utf-8")
    extra = [p.relative_to(ROOT) for p in out_dir.glob("*.yaml") if p.name not in wanted]
    if check:
        for p in stale:
            print(f"{p}: stale or missing (make configs)", file=sys.stderr)
        for p in extra:
            print(f"{p}: no overlay config/{p.name} makes it", file=sys.stderr)
        return 1 if stale or extra else 0
    for p in extra:
        p_abs = ROOT / p
        p_abs.unlink()
    for p in stale:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
