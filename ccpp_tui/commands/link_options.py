"""The robot link options the commands share: where the robot is, how its lines are read.

``--port``, ``--exec``, ``--replay`` (each repeatable for a fleet), ``--record``,
``--decode`` and their kin (:func:`add_link_arguments`), turned into
:class:`~ccpp_tui.robot.link.LinkOptions` (:func:`link_options_from`,
:func:`fleet_links_from`).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from ccpp_tui.commands.options import bounded_number
from ccpp_tui.errors import InputError
from ccpp_tui.export.targets import robot_file
from ccpp_tui.robot.link import LINE_DECODERS, LineDecoder, LinkOptions, load_decoder
from ccpp_tui.robot.recording import (
    BadRecording,
    Recorder,
    RecordingError,
    check_target,
    iter_recording,
)
from ccpp_tui.robot.sources import (
    DEFAULT_BAUD,
    PORT_KINDS,
    ExecSpec,
    PortError,
    ReplaySpec,
    SerialSpec,
    SourceSpec,
)


def add_link_arguments(
    parser: argparse.ArgumentParser, *, speed_alias: bool = False, fleet: bool = False
) -> None:
    """The options that say where the robot's feed comes from.

    ``speed_alias`` keeps ``--speed`` as a deprecated name of ``--replay-speed``
    (``monitor`` took it so before ``--speed`` meant the robot's speed).
    ``fleet``: each source option may be given once a robot, in any mix
    (:func:`fleet_links_from` reads them).
    """
    group = parser.add_argument_group("robot link")
    # A fleet's links may be any mix, one robot each in the order given.
    source = group if fleet else group.add_mutually_exclusive_group()
    each = {"action": _FleetLink, "default": None} if fleet else {}
    fleet_note = " (repeatable: robot i on the i-th link)" if fleet else ""
    source.add_argument(
        "--port",
        metavar="URL",
        help="serial device (/dev/ttyACM0) or pyserial URL: loop://, socket://HOST:PORT, "
        "rfc2217://HOST:PORT, hwgrep://PATTERN" + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    source.add_argument(
        "--exec",
        dest="exec_command",
        metavar="COMMAND",
        help="run COMMAND (a shell command) and read the robot's lines from its output"
        + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    source.add_argument(
        "--replay",
        metavar="FILE",
        help="play back a recording made with --record" + fleet_note,
        **each,  # type: ignore[arg-type]
    )
    group.add_argument(
        "--baud",
        type=bounded_number(int, 1, 12_000_000),
        default=DEFAULT_BAUD,
        help="baud rate for --port, 1 to 12000000 (default %(default)s)",
    )
    replay_speed = bounded_number(float, 0.001, 1_000_000)
    group.add_argument(
        "--replay-speed",
        dest="replay_speed",
        type=replay_speed,
        default=1.0,
        metavar="X",
        help="replay X times as fast as recorded, 0.001 to 1000000 (default %(default)s)",
    )
    if speed_alias:
        group.add_argument(
            "--speed",
            dest="replay_speed",
            type=replay_speed,
            action=_DeprecatedAlias,
            metavar="X",
            help="deprecated name of --replay-speed",
        )
    group.add_argument(
        "--record",
        metavar="FILE",
        help="save every received line to FILE (JSON Lines); FILE is replaced only by a "
        "recording of at least one line",
    )
    group.add_argument(
        "--force",
        action="store_true",
        help="let --record replace a file that is not a recording, even the map",
    )
    group.add_argument(
        "--feed-stderr",
        action="store_true",
        help="with --exec, read the command's standard error as feed too, not just log it "
        "(implied by --decode simavr: simavr prints the UART there)",
    )
    group.add_argument(
        "--decode",
        choices=["auto", "plain", *LINE_DECODERS],
        default="auto",
        help="how each line of the feed is unwrapped; auto picks simavr for an --exec "
        "command that runs simavr, else plain",
    )


class _FleetLink(argparse.Action):
    """``--port``, ``--exec`` or ``--replay`` once a robot: kept in order in ``args.links``.

    The option's own attribute holds its first value, as for one robot.
    """

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        links = list(getattr(namespace, "links", None) or [])
        links.append((self.dest, values))
        namespace.links = links
        if getattr(namespace, self.dest, None) is None:
            setattr(namespace, self.dest, values)


class _DeprecatedAlias(argparse.Action):
    """Store the value as the new option does, and say once on stderr to use the new name."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        print(
            f"ccpp-tui: {option_string} is deprecated here, use --replay-speed"
            " (--speed will be the robot's speed in m/s, as for plan)",
            file=sys.stderr,
        )
        setattr(namespace, self.dest, values)


def link_options_from(args: argparse.Namespace) -> LinkOptions | None:
    """The robot link the options name (source, decoder, recorder), or ``None`` for none."""
    spec = link_spec_from(args)
    if spec is None:
        if args.record is not None:
            raise InputError(
                "--record", "no robot link", "--port URL, --exec COMMAND or --replay FILE"
            )
        return None
    return LinkOptions(spec, decoder_from(args), recorder_from(args, spec))


def link_spec_from(args: argparse.Namespace) -> SourceSpec | None:
    """The source the link options name, or ``None`` if none was given."""
    for dest in ("port", "exec_command", "replay"):
        value = getattr(args, dest)
        if value is not None:
            return _link_spec(args, dest, value)
    return None


def fleet_links_from(args: argparse.Namespace) -> list[LinkOptions]:
    """One robot's link each, in the order the options came (``add_link_arguments(fleet=True)``).

    With ``--record FILE``, robot N records to ``FILE`` with ``-rN`` before its
    extension, as a fleet's exports are named.
    """
    links = getattr(args, "links", None) or []
    options = []
    for number, (dest, value) in enumerate(links, start=1):
        spec = _link_spec(args, dest, value)
        recorder = None
        if args.record is not None and len(links) > 1:
            recorder = _recorder(args, spec, robot_file(args.record, number))
        elif args.record is not None:
            recorder = recorder_from(args, spec)
        options.append(LinkOptions(spec, decoder_from(args), recorder))
    return options


def _link_spec(args: argparse.Namespace, dest: str, value: str) -> SourceSpec:
    """The source of one ``--port`` (``dest`` port), ``--exec`` (exec_command) or ``--replay``."""
    if dest == "port":
        try:
            return SerialSpec(value, args.baud)
        except PortError as error:
            raise InputError("--port", f"{value!r} ({error.found})", PORT_KINDS) from None
    if dest == "exec_command":
        if not value.strip():
            # sh -c "" exits at once, which would look like a robot that said nothing.
            raise InputError("--exec", "an empty command", "a shell command that runs the robot")
        return ExecSpec(value, stderr_is_feed=args.feed_stderr or decoder_name(args) == "simavr")
    if not value:
        raise InputError("--replay", "an empty file name", "a recording made with --record")
    # Read it through now (a line at a time), so a bad recording is a
    # one-line error before anything starts.
    try:
        for _record in iter_recording(value):
            pass
    except BadRecording as error:
        raise InputError(error.source, error.found, error.expected, error.line) from None
    return ReplaySpec(value, args.replay_speed)


def decoder_name(args: argparse.Namespace) -> str:
    """``--decode``, with ``auto`` settled: simavr for a command that runs simavr."""
    if args.decode != "auto":
        return str(args.decode)
    if args.exec_command is not None:
        try:
            words = shlex.split(args.exec_command) or [""]
        except ValueError:  # unbalanced quotes: the shell will say so
            words = [""]
        if Path(words[0]).name == "simavr":
            return "simavr"
    return "plain"


def decoder_from(args: argparse.Namespace) -> LineDecoder | None:
    name = decoder_name(args)
    try:
        return load_decoder(name)
    except ValueError as error:
        raise InputError("--decode", str(error), "an installed decoder") from None


def recorder_from(args: argparse.Namespace, spec: SourceSpec) -> Recorder | None:
    """The recorder ``--record`` asks for; its target is checked before the run starts."""
    if args.record is None:
        return None
    return _recorder(args, spec, args.record)


def _recorder(args: argparse.Namespace, spec: SourceSpec, target: str) -> Recorder:
    if not target:
        raise InputError("--record", "an empty file name", "a file to record to")
    check_target(target, force=args.force, keep=[args.map] if args.map else [])
    try:
        return Recorder(target, spec.description)
    except RecordingError as error:
        raise InputError(str(target), error.found, "a file that can be written") from None
