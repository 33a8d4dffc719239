"""``ccpp-tui bench``: the benchmark maps and what is measured on them (no UI here).

* :mod:`.suite`: the maps: the paper's Table II, generated maps far larger, folders of maps.
* :mod:`.measure`: timings, peak memory, and :func:`run_bench`'s report of a suite.
* :mod:`.planners`: every planner of the registry against the others (``bench --planners``).
* :mod:`.fleets`: fleets of K robots against one robot (``bench --fleet``).
"""

from ccpp_tui.bench.measure import BenchReport, machine_info, run_bench
from ccpp_tui.bench.suite import BenchMap, folder_maps, scaling_suite, standard_suite

__all__ = [
    "BenchMap",
    "BenchReport",
    "folder_maps",
    "machine_info",
    "run_bench",
    "scaling_suite",
    "standard_suite",
]
