"""`regrasp results [--only A,B] [--light] [--tables] [--check [--strict]]`: rerun the campaigns
and demo cases behind the figures of README.md and docs/, write their summaries under results/
(with the digest of their sources: regrasp_bringup.results_code) and rewrite the marked tables
from them (regrasp_bringup.results_registry)."""

from __future__ import annotations

import sys

from regrasp_common.config import ConfigError

EXIT_OK, EXIT_FAILED = 0, 1
# The modules that register the producers (results_registry.REGISTRY). A producer module of its
# own, listed here rather than imported by result_producers.py, leaves the other results' sources
# as they were when it is added.
PRODUCER_MODULES = (
    "regrasp_bringup.result_producers",
    "regrasp_bringup.result_producers_fast_real",
)


def register_producers() -> None:
    """Import every producer module (each registers its producers once, on import)."""
    import importlib

    for name in PRODUCER_MODULES:
        importlib.import_module(name)


def add_arguments(parser) -> None:
    parser.add_argument("--only", default="", help="comma list of producers (default: all)")
    parser.add_argument("--light", action="store_true", help="skip the simulator's producers")
    parser.add_argument(
        "--tables", action="store_true", help="only rewrite the tables from results/"
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 when a table in the docs differs from its results/ file; name every "
        "result whose sources changed since it ran",
    )
    parser.add_argument(
        "--strict",
        action="store_true",
        help="with --check: exit 1 on a stale result too (its sources changed since it ran)",
    )
    parser.add_argument("--list", action="store_true", help="list the producers")


def run(args) -> int:
    register_producers()
    from regrasp_bringup.results_code import stale_results
    from regrasp_bringup.results_registry import (
        REGISTRY,
        repo_root,
        rewrite_tables,
        run_producer,
        stale_tables,
    )

    root = repo_root()
    if args.list:
        for p in REGISTRY.values():
            print(f"{p.name}{' (simulator)' if p.heavy else ''}: {p.description}")
        return EXIT_OK
    names = [n.strip() for n in args.only.split(",") if n.strip()] or list(REGISTRY)
    bad = [n for n in names if n not in REGISTRY]
    if bad:
        raise ConfigError(f"--only {bad[0]!r}: not a producer; known: {', '.join(REGISTRY)}")
    if args.strict and not args.check:
        raise ConfigError("--strict: only with --check")
    if args.check:
        stale = stale_tables(root)
        for s in stale:
            print(f"regrasp results: stale table {s}", file=sys.stderr)
        old = stale_results(root, REGISTRY, names)
        for s in old:
            print(
                f"regrasp results: stale result {s}; rerun `regrasp results --only "
                f"{s.partition(':')[0]}`",
                file=sys.stderr,
            )
        return EXIT_FAILED if stale or (args.strict and old) else EXIT_OK
    if not args.tables:
        for n in names:
            p = REGISTRY[n]
            if args.light and p.heavy:
                continue
            run_producer(p, root)
    missing: list[str] = []
    changed = rewrite_tables(root, missing)
    print(f"regrasp results: tables rewritten in {', '.join(changed) or 'no file'}")
    for m in missing:
        name = m.rpartition(": ")[2]
        print(
            f"regrasp results: table {m} left as it is: no results/{name}.json yet "
            f"(regrasp results --only {name})",
            file=sys.stderr,
        )
    return EXIT_FAILED if missing else EXIT_OK
