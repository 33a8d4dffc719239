"""Random argument lists for every command: exit 0, 1 or 2, never a traceback (issue 14).

The lists are built from each command's own parser (every option it has, so
a new option is fuzzed without touching this file) with values drawn from a
hostile pool: ``nan``, ``inf``, ``''``, ``-``, huge numbers, non-ASCII text,
escape sequences, folders, FIFOs, the map itself.

So that no example can hang or take the machine, the runs are bounded:

* the maps are tiny (a 4x3 map, the paper's 5x5), recordings four lines long;
* ``monitor`` always runs ``--no-ui`` (never the app), and its robot link is
  a recording, a command that ends at once, or a port that does not exist,
  with ``--retry-for`` small; no real serial port, no ``loop://`` (it never ends);
* ``simulate`` always writes to ``--stdout`` with ``--rate 0 --boot 0`` and
  never ``--stream`` (that waits for a host on standard input);
* ``bench`` always gets ``--maps`` with the tiny map (never the generated suite);
* option values that are valid but slow (a day of ``--retry-for``) are not
  in the pool; invalid ones all are;
* each example has a 60 s alarm, so a hang fails the test instead of stalling it.

The app entry (``ccpp-tui MAP``) is not started here: Textual would take the
terminal.  :func:`test_the_app_entry_builds_or_refuses_in_one_line` drives it
up to that point instead: the app parser and ``launch.app_from``, which is
everything ``cli.main`` does before ``app.run()``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.cli import COMMANDS, build_app_parser, build_command_parser, main
from ccpp_tui.errors import InputError
from tests.cli.helpers import TINY_MAP, tiny_recording
from tests.helpers import MAPS_DIR

#: Values any option may get: nothing here may end in a traceback.
HOSTILE = [
    "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e400", "-1e400", "1e-400", "5e-324",
    "", " ", "-", "--", "0", "-0", "-1", "1", "0.5", "2", "4097", "9" * 25, "9" * 5000,
    "1,1", "-1,-1", "999999999999,0", "1,2,3", "x,y", "NSEW", "WSEN", "NNNN",
    "é", "☕", "地図", "³", "\x1b[31mred", "\x1b]52;c;AAAA\x07", "a\nb", "\udcff",
]  # fmt: skip

#: Commands whose options the lists are built from (the app entry is driven below).
FUZZED = [name for name in COMMANDS]

#: Options never drawn, with the reason (see the module docstring).
NEVER = {
    "simulate": {"--stream", "--help"},
    "monitor": {"--help"},
}


class Alarm(Exception):
    """An example ran past its time: the command hung."""


@contextlib.contextmanager
def time_limit(seconds: int) -> Iterator[None]:
    def ring(signum: int, frame: object) -> None:
        raise Alarm(f"an example ran for more than {seconds} s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


class Workspace:
    """A folder of small inputs the values may name, made once per test."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.map = root / "tiny.txt"
        self.map.write_text(TINY_MAP)
        (root / "maps").mkdir()
        (root / "maps" / "tiny.txt").write_text(TINY_MAP)
        self.recording = tiny_recording(root / "run.jsonl")
        (root / "junk.jsonl").write_text("not a recording\n")
        (root / "folder").mkdir()
        os.mkfifo(root / "fifo")
        (root / "link").symlink_to("tiny.txt")
        (root / "fig11.txt").write_bytes((MAPS_DIR / "paper-fig11.txt").read_bytes())

    def paths(self) -> list[str]:
        """Names to read or write: all inside the workspace, so nothing else is touched."""
        r = self.root
        return [
            str(self.map), str(r / "fig11.txt"), str(r / "link"), str(r / "maps"),
            str(r / "folder"), str(r / "missing.txt"), str(r / "new/"), str(r / "out.csv"),
            str(r / "out.h"), str(r / "out.png"), str(r / "out.yaml"), str(r / "run.jsonl"),
            str(r / "junk.jsonl"),
        ]  # fmt: skip


#: Options that name a file to write: these also get a FIFO, which must be refused.
#: (A FIFO to read, as a map or a recording, waits for its writer as ``cat`` would.)
OUTPUTS = {"--csv", "--arduino-header", "--waypoints", "--ros-path", "--geojson", "--png"}
#: Values valid but slow for these options (a long wait for a port that is not there).
SLOW = {"--retry-for": {"1", "2", "4097"}, "--port": set(HOSTILE)}


def hostile_values(option: str, space: Workspace) -> list[str]:
    """The hostile pool and the workspace's paths, for ``option``."""
    pool = [value for value in HOSTILE + space.paths() if value not in SLOW.get(option, ())]
    if option in OUTPUTS:
        pool.append(str(space.root / "fifo"))
    return pool


def good_values(action: argparse.Action, option: str, space: Workspace) -> list[str]:
    """Values ``option`` takes, so that a list gets past the parser and into the command."""
    good = [str(c) for c in action.choices] if action.choices else []
    if action.default not in (None, argparse.SUPPRESS, False, []):
        good.append(str(action.default))
    return good + {
        "--port": ["/dev/ccpp-no-such-port", "socket://127.0.0.1:9", "rfc2217://", "nope://x"],
        "--exec": ["true", "printf 'READY\\nPOS,0,0\\nDONE\\n'", "exit 3", "echo é >&2"],
        "--replay": [str(space.recording)],
        "--retry-for": ["0.2"],
        "--rate": ["0"],
        "--boot": ["0"],
        "--runs": ["1"],
        "--maps": [str(space.root / "maps")],
        "--decode": ["auto", "plain", "simavr", "nope"],
        "--start": ["0,0", "1,1", "3,2"],
        "--obstacle": ["1,0", "2,2"],
        "--resolution": ["0.05", "0.25"],
        "--csv": [str(space.root / "out.csv"), "-"],
        "--arduino-header": [str(space.root / "out.h")],
        "--png": [str(space.root / "out.png")],
        "--record": [str(space.root / "rec.jsonl")],
    }.get(option, [])


def command_options(command: str) -> list[argparse.Action]:
    parser, _ = build_command_parser(command)
    return [
        action
        for action in parser._actions  # the parser's own table: every option it has
        if action.option_strings
        and not set(action.option_strings) & NEVER.get(command, set())
        and not isinstance(action, argparse._HelpAction | argparse._VersionAction)
    ]


def positionals(command: str) -> int:
    parser, _ = build_command_parser(command)
    return sum(1 for action in parser._actions if not action.option_strings)


def safe_prefix(command: str, space: Workspace) -> list[str]:
    """What keeps the run short, before the drawn options (the last value of a flag wins)."""
    return {
        "monitor": ["--no-ui", "--retry-for", "0.2"],
        "simulate": ["--stdout", "--rate", "0", "--boot", "0"],
        "bench": ["--maps", str(space.root / "maps"), "--runs", "1"],
    }.get(command, [])


@st.composite
def argument_lists(draw: st.DrawFn, space: Workspace) -> list[str]:
    command = draw(st.sampled_from(FUZZED))
    args = [command]
    paths = space.paths()
    for index in range(positionals(command)):
        usual = [str(space.map), str(space.root / "fig11.txt")] if index == 0 else ["out"]
        if draw(st.integers(0, 3)):  # mostly a usual value, so the command gets to run
            args.append(draw(st.sampled_from(usual)))
        else:
            args.append(draw(st.sampled_from(paths + HOSTILE)))
    args += safe_prefix(command, space)
    options = command_options(command)
    for action in draw(st.lists(st.sampled_from(options), max_size=5)) if options else []:
        name = draw(st.sampled_from(action.option_strings))
        if action.nargs == 0:
            args.append(name)
            continue
        good = good_values(action, name, space)
        if good and draw(st.integers(0, 3)):  # mostly valid, so that later options matter
            value = draw(st.sampled_from(good))
        else:
            value = draw(st.sampled_from(hostile_values(name, space)))
        if draw(st.booleans()):
            args += [name, value]
        else:
            args.append(f"{name}={value}")
    if command == "monitor":
        if "--no-ui" not in args:
            args.append("--no-ui")
        links = ("--port", "--exec", "--replay")
        if not any(word.split("=")[0] in links for word in args) and draw(st.booleans()):
            args += ["--replay", str(space.recording)]  # a link, so the run gets somewhere
    return args


def run_main(argv: list[str]) -> tuple[int, str]:
    """``cli.main(argv)`` with its own stdout and stderr; the exit status and what it wrote."""
    # Strict, as a real standard output is: text that cannot be encoded must not crash.
    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", write_through=True)
    err = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), time_limit(60):
        try:
            code: object = main(argv)
        except SystemExit as stopped:
            code = stopped.code
    return (code if isinstance(code, int) else 1 if code else 0), err.getvalue()


@contextlib.contextmanager
def workspace() -> Iterator[Workspace]:
    with tempfile.TemporaryDirectory() as folder:
        here = Path.cwd()
        os.chdir(folder)  # relative names the values make land here
        try:
            yield Workspace(Path(folder))
        finally:
            os.chdir(here)


def test_random_argument_lists_exit_0_1_or_2_without_a_traceback() -> None:
    with workspace() as space:

        @given(argument_lists(space))
        def check(argv: list[str]) -> None:
            code, err = run_main(argv)
            assert code in (0, 1, 2), (argv, code, err[-2000:])
            assert "Traceback" not in err, (argv, err[-2000:])
            if code == 2:
                assert err.strip(), argv  # a refusal says why

        check()


def test_the_app_entry_builds_or_refuses_in_one_line() -> None:
    from ccpp_tui.commands.launch import app_from

    parser = build_app_parser()
    options = [
        action
        for action in parser._actions
        if action.option_strings
        and not isinstance(action, argparse._HelpAction | argparse._VersionAction)
    ]
    with workspace() as space:

        @given(st.data())
        def check(data: st.DataObject) -> None:
            argv = [data.draw(st.sampled_from([str(space.map), *space.paths(), *HOSTILE]))]
            for action in data.draw(st.lists(st.sampled_from(options), max_size=4)):
                name = action.option_strings[-1]
                if action.nargs == 0:
                    argv.append(name)
                    continue
                values = good_values(action, name, space) + hostile_values(name, space)
                argv.append(f"{name}={data.draw(st.sampled_from(values))}")
            err = io.StringIO()
            with contextlib.redirect_stderr(err), time_limit(60):
                try:
                    app_from(parser.parse_args(argv))
                except SystemExit as stopped:
                    assert stopped.code == 2, (argv, err.getvalue())
                    assert err.getvalue().count("\n") == 1, (argv, err.getvalue())
                except InputError as error:
                    assert "\n" not in str(error).strip() or "\\n" in repr(argv), argv

        check()
