"""How many lines ``ccpp-tui monitor --port socket://`` applies a second under a flood.

A thread plays the robot as a TCP server on loopback, sending ``POS`` lines
along the bottom row of ``maps/room.txt`` as fast as the socket takes them;
the headless monitor (a child process, as a user runs it) reads it as
``socket://127.0.0.1:PORT`` for ``--seconds``, is stopped with ctrl+C
(SIGINT), and its JSON summary says how many lines it applied.  The
monitor's link thread reads while its main thread applies the batches, as
in every real run, so a read that takes a byte at a time is paid for in
thread switches.

Usage::

    python benchmarks/socket_monitor_bench.py [--seconds 10] [--runs 3]
"""

from __future__ import annotations

import argparse
import json
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOM = Path(__file__).resolve().parents[1] / "maps" / "room.txt"
#: one burst of the flood: POS lines along the room's bottom free row, (1, 1) to (38, 1)
BURST = b"".join(b"POS,%d,1\n" % (1 + i % 38) for i in range(10_000))


def flood(server: socket.socket) -> None:
    connection, _ = server.accept()
    time.sleep(0.3)  # pyserial's socket:// empties its input once connected: send after
    try:
        while True:
            connection.sendall(BURST)
    except OSError:
        pass  # the monitor hung up
    finally:
        connection.close()


def one_run(seconds: float) -> float:
    """Lines a second the monitor applied over ``seconds`` of flood."""
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    robot = threading.Thread(target=flood, args=(server,), daemon=True)
    robot.start()
    url = f"socket://127.0.0.1:{port}"
    monitor = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ccpp_tui",
            "monitor",
            str(ROOM),
            "--port",
            url,
            "--no-ui",
            "--json",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(seconds)
    monitor.send_signal(signal.SIGINT)
    out, _ = monitor.communicate(timeout=60)
    server.close()
    lines: int = json.loads(out.splitlines()[-1])["lines"]
    return lines / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each run")
    parser.add_argument("--runs", type=int, default=3, help="runs; the median is reported")
    args = parser.parse_args()
    rates = [one_run(args.seconds) for _ in range(args.runs)]
    print(f"lines a second over socket://, {args.runs} runs of {args.seconds:g} s:")
    print(
        f"  median {statistics.median(rates):,.0f}  (runs: {', '.join(f'{r:,.0f}' for r in rates)})"
    )


if __name__ == "__main__":
    main()
