"""The robot side: the line protocol, the serial link, coverage state, the simulator, recordings.

The data flows one way: bytes -> :mod:`~ccpp_tui.robot.protocol` lines and
events -> :class:`~ccpp_tui.robot.link.RobotLink` batches ->
:class:`~ccpp_tui.robot.coverage.CoverageState` -> the UI or the headless
monitor.  Nothing here imports Textual.
"""
