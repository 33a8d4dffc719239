"""The real floor under a grid: where the robot's centre may go, what its tool sweeps.

A grid imported from an occupancy image covers the floor one footprint per
cell, which leaves strips along walls and round furniture that no cell
reaches.  This package works in metres on the image's own pixels:

* :mod:`~ccpp_tui.floor.model`: :class:`Floor`, the pixel mask under a grid;
* :mod:`~ccpp_tui.floor.footprint`: the footprint rule, which points a round
  robot may have its centre on;
* :mod:`~ccpp_tui.floor.sweep`: the floor a tool sweeps along a path
  (``floor_covered``) and the clearance of a path from blocked pixels;
* :mod:`~ccpp_tui.floor.region`: the region the robot's centre may take
  (the free floor eroded by the robot radius), as shapely polygons;
* :mod:`~ccpp_tui.floor.placement`: where to lay the grid (offset, angle);
* :mod:`~ccpp_tui.floor.edges`: passes along the boundary of that region
  over the strips the cells miss, joined to the cell path;
* :mod:`~ccpp_tui.floor.shortcuts`: straight lines instead of a backtrack's
  cell moves, where they keep the radius;
* :mod:`~ccpp_tui.floor.slivers`: spurs from covered cells to the last
  slivers of floor the route leaves;
* :mod:`~ccpp_tui.floor.route`: the whole metric path, cells and passes,
  as the exports write it.
"""
