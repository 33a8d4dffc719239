"""ccpp-tui: plan and watch complete-coverage runs of a grid robot in the terminal."""

import os

__version__ = "0.1.0"

# numpy asks the kernel for transparent huge pages on every array of 4 MB or
# more.  Where the kernel answers a first touch of such memory by compacting
# memory on the spot (THP defrag "madvise", the default of many distributions),
# each new big array costs milliseconds of system time per 2 MB: the packed
# path of a 2000x2000 plan took 1.4 s to turn into coordinates instead of
# 0.04 s, and a plan end to end 7.9 s instead of 4.5 s (`ccpp-tui bench`,
# docs/benchmarks.md).  Big arrays here are made, used once and dropped, so
# huge pages buy nothing.  numpy reads the setting when it is first imported,
# which in the command and the app is after this; a value already set wins.
os.environ.setdefault("NUMPY_MADVISE_HUGEPAGE", "0")
