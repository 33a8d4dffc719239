"""The project's turn-aware coverage planner: lanes, pockets first, orientation by drive time.

A robot that stops to turn pays for every heading change (``RobotModel``:
``cell_size / speed`` per move plus ``turn_seconds`` per 90 degree turn).
The C-cost rule of Gajjar et al. (IEEE RTEICT 2017) keeps revisits low by
covering the cells that close off area first, but turns at almost every
move; a boustrophedon sweep (Choset, "Coverage of known spaces: the
boustrophedon cellular decomposition", Autonomous Robots 9, 2000; on grids,
BA* of Viet et al., 2013) turns only at the ends of its lanes but leaves
pockets behind that cost a backtrack each.  This planner takes from both:

* **Lanes.** Keep the heading while the lane goes on; at its end take the
  lane axis again (the first of its two directions that is open), and move
  across only when neither is, to the side with the higher C-cost (section
  IV's rule: the side closer to walls and covered ground), or straight on
  when the costs tie.
* **Pockets first.** A neighbour whose four neighbours are all walls or
  covered is a pocket: passing it by means a backtrack to it later, so it is
  taken at once (the C-cost rule's cost-8 cell), for two moves and a reversal.
* **Backtracking** (section V): breadth-first over covered cells to the
  nearest uncovered cell, first found on the nearest level; the path back is
  walked from the target preferring to keep the direction, so of all the
  shortest paths it takes one with few turns.
* **Sweep direction.** The lanes run south-north in one plan, east-west in
  another, and turn with the corridor in a third.
* **The other planners in the running.** The boustrophedon, wavefront and
  C-cost paths (with the same direction order) are planned too: on a robot
  that turns quickly, or a narrow cluttered map, a path with fewer moves
  beats lanes.  The robot model picks the best sweep and the best of those
  three; the improvement pass works on the better of the two (on both when
  the other leads, as the pass gains more on lanes), so the plan never
  takes longer to drive than any other complete planner's.
* **Stretches driven backwards** where that saves turns (a 2-opt move on the
  walk, :func:`reverse_for_turns`), after the improvement pass.

The package: :mod:`.planner` (the planner and the choice of path),
:mod:`.lanes` (the lane sweeps), :mod:`.improve` (the improvement pass),
compiled in :mod:`.improve_kernel` with the costs and bounds of :mod:`.costs`
and the searches of :mod:`.searches`, and :mod:`.reverse` (the reversal
pass).  Every hot loop is a numba kernel over flat arrays; the paths are
those of the pure-Python planner the tests keep as their oracle.  Time
O(cells + cells searched) per path tried.
"""

from ccpp_tui.planner.drive.costs import drive_cost
from ccpp_tui.planner.drive.improve import improve
from ccpp_tui.planner.drive.lanes import SWEEPS, lane_sweep
from ccpp_tui.planner.drive.planner import DrivePlanner, paper_path, path_seconds, polish
from ccpp_tui.planner.drive.reverse import reverse_for_turns

__all__ = [
    "SWEEPS",
    "DrivePlanner",
    "drive_cost",
    "improve",
    "lane_sweep",
    "paper_path",
    "path_seconds",
    "polish",
    "reverse_for_turns",
]
