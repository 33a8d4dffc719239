"""Command line: ``ccpp-tui [MAP]`` opens the app; subcommands run headless.

Each headless command lives in its own module under ``ccpp_tui.commands``
with ``add_arguments(parser)`` and ``run(args) -> int``; they are imported
only when used, so ``ccpp-tui plan`` never loads Textual.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import os
import sys
from collections.abc import Sequence
from typing import Any, NoReturn, Protocol, cast

from ccpp_tui import __version__
from ccpp_tui.errors import InputError, printable

#: subcommand -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "plan": ("ccpp_tui.commands.plan", "plan coverage of a map and print the path and metrics"),
    "firmware": (
        "ccpp_tui.commands.firmware",
        "write the Arduino follower sketch folder with the map's path in path.h",
    ),
    "bench": (
        "ccpp_tui.commands.bench",
        "time the planner on the paper's Table II and larger maps",
    ),
    "compare": (
        "ccpp_tui.commands.compare",
        "plan maps with several planners and compare moves, turns and drive time",
    ),
    "monitor": ("ccpp_tui.commands.monitor", "watch a robot's coverage over serial, headless"),
    "simulate": ("ccpp_tui.commands.simulate", "act as a robot on a pseudo-terminal"),
    "ports": ("ccpp_tui.commands.ports", "list the serial ports"),
}

#: exit status for bad input (a bad map, a bad option value)
EXIT_USAGE = 2
#: exit status when standard output was closed under us (``| head``), as SIGPIPE gives
EXIT_PIPE = 128 + 13


class CommandParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, like every other bad input's."""

    def error(self, message: str) -> NoReturn:
        # printable(): a value with a newline or an escape sequence stays one harmless line.
        self.exit(EXIT_USAGE, f"{self.prog}: {printable(message)} (see {self.prog} --help)\n")

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # Python before 3.12 drops the value of `--opt=--` and stores [] for it, which no
        # option's type check sees; take "--" as the value it is, so the check refuses it.
        if action.nargs is None and arg_strings == ["--"]:
            return self._get_value(action, "--")
        return super()._get_values(action, arg_strings)


def build_app_parser() -> argparse.ArgumentParser:
    from ccpp_tui.commands import app

    width = max(len(name) for name in COMMANDS)
    listing = "\n".join(f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items())
    parser = CommandParser(
        prog="ccpp-tui",
        usage="%(prog)s [-h] [--version] [MAP] [options]\n       %(prog)s COMMAND [options]",
        description="Plan and watch complete-coverage runs of a grid robot.\n"
        "`ccpp-tui MAP` opens the editor, planner and monitor on MAP.\n\n"
        f"commands:\n{listing}\n\n`ccpp-tui COMMAND --help` lists each command's options.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"ccpp-tui {__version__}")
    app.add_arguments(parser)
    return parser


class Command(Protocol):
    """What each module under ``ccpp_tui.commands`` provides."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None: ...

    def run(self, args: argparse.Namespace) -> int: ...


def build_command_parser(name: str) -> tuple[argparse.ArgumentParser, Command]:
    module_name, help_text = COMMANDS[name]
    module = cast(Command, importlib.import_module(module_name))
    parser = CommandParser(prog=f"ccpp-tui {name}", description=help_text)
    module.add_arguments(parser)
    return parser, module


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    for stream in (sys.stdout, sys.stderr):
        # A file name that is not valid UTF-8 reaches us with surrogates; print it as \udcff
        # rather than fail on it.
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="backslashreplace")
    try:
        if args and args[0] in COMMANDS:
            parser, module = build_command_parser(args[0])
            return int(module.run(parser.parse_args(args[1:])))
        from ccpp_tui.commands import app

        return int(app.run(build_app_parser().parse_args(args)))
    except InputError as error:
        print(f"ccpp-tui: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (`ccpp-tui plan MAP --csv - | head`): stop quietly, and
        # point stdout at /dev/null so Python's final flush does not complain either.
        with contextlib.suppress(OSError, ValueError):  # ValueError: no file descriptor
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        return EXIT_PIPE
