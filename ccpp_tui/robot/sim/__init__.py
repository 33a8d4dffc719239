"""Simulated robots for ``ccpp-tui simulate``: real programs on a pseudo-terminal or stdout.

* :mod:`.follower`: a version-1 robot that drives its planned path and reports ``POS`` lines.
* :mod:`.streaming`: a version-2 robot that takes its moves over checked lines from the host.
"""
