"""The `regrasp` command. Each subcommand lives in its own module under regrasp_bringup.commands.

Exit status, the same for every subcommand: 0 success, 1 a run that went and failed, 2 bad input
(configuration, arguments, files), refused before anything moves.
"""

from __future__ import annotations

import argparse
import importlib
import sys

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT), as a shell reports it
# A bad-input message is one line of at most this many characters (issue #28: a message that
# embedded an expanded YAML alias bomb ran to gigabytes).
MAX_MESSAGE_CHARS = 1000


def one_line(message: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    """`message` on one line (whitespace runs, newlines too, become one space), cut to `limit`."""
    text = " ".join(str(message).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


# name -> (module, one-line help). A module has `add_arguments(parser)` and `run(args) -> int`.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "model": (
        "regrasp_bringup.commands.model",
        "run the controller on the 1-D plant (reference run)",
    ),
    "demo": ("regrasp_bringup.commands.demo", "a full simulated regrasp with all nodes"),
    "run": ("regrasp_bringup.commands.run", "run one node, like `ros2 run <package> <executable>`"),
    "bringup": ("regrasp_bringup.commands.bringup", "start the whole graph (one process or many)"),
    "sweep": (
        "regrasp_bringup.commands.sweep",
        "evaluation campaign over starts, goals and model errors",
    ),
    "results": (
        "regrasp_bringup.commands.results",
        "rerun the campaigns behind the docs' figures, rewrite their tables",
    ),
    "replay": ("regrasp_bringup.commands.replay", "publish a recorded bag with its timing"),
    "report": ("regrasp_bringup.commands.report", "plots and summary of a recorded bag, offline"),
    "bag-info": (
        "regrasp_bringup.commands.bag_info",
        "topics, types, counts and duration of a bag",
    ),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # bad arguments are bad input: exit 2 (argparse's own code too)
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def main(argv: list[str] | None = None) -> int:
    """The command; Ctrl-C at any moment of it is exit 130 without a traceback (issue #28), also
    when it came inside an executor's callback (node_main.Interrupt) and the command ended
    otherwise."""
    import signal

    from regrasp_common.node_main import INTERRUPT

    # also a launcher's child, which starts with SIGINT ignored
    signal.signal(signal.SIGINT, INTERRUPT)
    try:
        code = _main(argv)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except Exception:
        # A Ctrl-C that landed in C code (an extension module's import: rclpy's) can come out as
        # another error; it is still the user's Ctrl-C, not a fault to print a traceback for.
        if INTERRUPT:
            return EXIT_INTERRUPTED
        raise
    return EXIT_INTERRUPTED if INTERRUPT else code


def _main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "run":  # pass --ros-args through untouched
        from regrasp_bringup.commands import run as run_cmd

        return run_cmd.main(argv[1:])
    parser = _Parser(prog="regrasp", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    available = {}
    for name, (module, help_text) in SUBCOMMANDS.items():
        mod = importlib.import_module(module)
        p = sub.add_parser(name, help=help_text, description=help_text)
        mod.add_arguments(p)
        available[name] = mod
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    from regrasp_common.config import ConfigError

    try:
        return int(available[args.command].run(args))
    except ConfigError as exc:
        print(one_line(f"regrasp {args.command}: bad input: {exc}"), file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:  # between main's return and the exit
        sys.exit(EXIT_INTERRUPTED)
