"""A picture of a plan (PNG): the map, the path, its direction, start, end, unreachable cells.

Drawn as the paper's Figure 11 shows a plan: obstacles dark, the path from
cell centre to cell centre with arrows along it, greedy moves in one colour
and backtracking moves in another, the start and end marked; unreachable
free cells are tinted, and a legend with the key metrics sits under the map.
North (y up) is up.

The pixels per cell come from the map's size (:func:`auto_px_per_cell`):
48 for a 5x5 map, 1 for a 4096x4096 one.  At 1 or 2 pixels a cell the path
would fill every covered cell, so the cells are painted instead: covered, or
crossed by backtracking, with the arrows showing the way.  Pixel work is numpy; Pillow
draws the lines, arrows and text.
"""

from __future__ import annotations

import colorsys
import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ccpp_tui.files import write_atomic
from ccpp_tui.fleet.plan import FleetPlan
from ccpp_tui.floor.links import grid_units
from ccpp_tui.floor.route import Route
from ccpp_tui.floor.sweep import swept_pixels
from ccpp_tui.maps.grid import Grid, MapFrame
from ccpp_tui.planner import Plan
from ccpp_tui.planner.plan import BACK_REVISIT

#: The auto scale aims at this many pixels along the map's longer side.
TARGET_SIDE = 1200
MAX_PX_PER_CELL = 48
#: The longest side a picture may have, in pixels.
MAX_PICTURE_SIDE = 16384
#: Along a long path arrows are spread out to about this many.
MAX_ARROWS = 2000
#: Points per polyline call, so that a path of millions of moves is drawn in bounded memory.
_POLYLINE_POINTS = 65536

RGB = tuple[int, int, int]
WHITE: RGB = (255, 255, 255)
FREE: RGB = WHITE
COVERED: RGB = (226, 236, 250)
OBSTACLE: RGB = (48, 48, 52)
UNREACHABLE: RGB = (250, 165, 165)
GRID_LINE: RGB = (208, 213, 222)
GREEDY: RGB = (30, 100, 205)
BACKTRACK: RGB = (235, 115, 15)
START: RGB = (20, 160, 60)
END: RGB = (205, 30, 30)
TEXT: RGB = (20, 20, 20)
#: The real floor under an imported map's cells: swept by the tool, missed, blocked.
SWEPT: RGB = (198, 234, 206)
MISSED: RGB = (255, 214, 140)
BLOCKED_FLOOR: RGB = (96, 96, 104)
EDGE_PASS: RGB = (150, 55, 190)
#: The floor is painted pixel by pixel up to pictures of this many map pixels.
_FLOOR_PIXELS = 1 << 24


def auto_px_per_cell(width: int, height: int) -> int:
    """Pixels per cell for a map of ``width`` x ``height`` cells (1 to :data:`MAX_PX_PER_CELL`)."""
    return max(1, min(MAX_PX_PER_CELL, TARGET_SIDE // max(width, height)))


def check_px_per_cell(grid: Grid, px_per_cell: int) -> None:
    """Raise ``ValueError`` when the picture would be wider or taller than allowed.

    Its message says what is expected: 1 to N pixels a cell for this map.
    """
    side = max(grid.size) * px_per_cell
    if px_per_cell < 1 or side > MAX_PICTURE_SIDE:
        most = max(1, MAX_PICTURE_SIDE // max(grid.size))
        raise ValueError(
            f"1 to {most} pixels a cell for a {grid.width}x{grid.height} map"
            f" (pictures up to {MAX_PICTURE_SIDE} pixels a side)"
        )


def render_plan(
    plan: Plan,
    grid: Grid,
    *,
    title: str = "",
    px_per_cell: int | None = None,
    frame: MapFrame | None = None,
    route: Route | None = None,
) -> Any:
    """The picture as a Pillow ``Image`` (RGB).  ``frame`` adds the metric facts to the legend.

    ``route``, the metric path of a map imported from an image, adds its edge
    passes and the real floor under the cells: swept by the tool along the
    whole path, missed, or blocked.
    """
    scale = _scale_for(grid, (plan.width, plan.height), px_per_cell)
    cells = plan.xy
    backtracking = np.frombuffer(plan.codes, dtype=np.uint8) >= BACK_REVISIT
    floor = None if route is None else route.frame.floor
    swept = None
    if route is not None and floor is not None:
        swept = swept_pixels(floor, floor.from_map(route.points()), route.frame.cell_size / 2)
    legend = _legend_lines(plan, title, frame, None if swept is None or floor is None else (
        np.count_nonzero(swept & floor.passable) / max(1, floor.free_pixels)
    ))  # fmt: skip
    kinds = _SWATCHES + (_FLOOR_SWATCHES if swept is not None else ())
    sheet = _Sheet(grid, scale, legend, kinds)
    cell_image = _cell_raster(plan, grid, backtracking, scale)
    if route is not None and swept is not None and sheet.map_w * sheet.map_h <= _FLOOR_PIXELS:
        _paint_floor(cell_image, route, swept, grid.height, scale)
    draw = sheet.paste_map(cell_image)
    margin = sheet.margin
    centres = _centres(cells, grid.height, scale, margin)
    if scale >= 3:
        _draw_path(draw, centres, backtracking, max(1, round(scale / 6)), joint=scale >= 12)
    if route is not None:
        _draw_edge_passes(draw, route, grid.height, scale, margin, max(1, round(scale / 6)))
    _draw_arrows(draw, centres, backtracking, scale, sheet.marker)
    _draw_ends(draw, centres, sheet.marker)
    if scale >= 24 and len(cells) <= 400:
        _number_first_visits(draw, cells, grid.height, scale, margin)
    return sheet.finish()


def picture_bytes(
    plan: Plan,
    grid: Grid,
    *,
    title: str = "",
    px_per_cell: int | None = None,
    frame: MapFrame | None = None,
    route: Route | None = None,
) -> bytes:
    """:func:`render_plan` encoded as PNG."""
    return _png(
        render_plan(plan, grid, title=title, px_per_cell=px_per_cell, frame=frame, route=route)
    )


def write_plan_png(
    plan: Plan,
    grid: Grid,
    path: str | os.PathLike[str],
    *,
    title: str = "",
    px_per_cell: int | None = None,
    frame: MapFrame | None = None,
    route: Route | None = None,
) -> None:
    """Write :func:`render_plan` to ``path`` as PNG, atomically."""
    data = picture_bytes(plan, grid, title=title, px_per_cell=px_per_cell, frame=frame, route=route)
    write_atomic(Path(path), data)


def render_fleet(
    fleet: FleetPlan,
    grid: Grid,
    *,
    title: str = "",
    px_per_cell: int | None = None,
    frame: MapFrame | None = None,
) -> Any:
    """A fleet's picture: each territory tinted in its robot's colour, each path in it.

    Each robot's start is its colour's disc, its end a square; the legend
    gives every robot's colour, cells and drive time, and the makespan.
    """
    scale = _scale_for(grid, (fleet.width, fleet.height), px_per_cell)
    colours = [robot_colour(robot.number) for robot in fleet.robots]
    items = [
        (
            f"robot {robot.number}: {robot.territory_cells:,} cells, {robot.drive_seconds:,.0f} s",
            colour,
        )
        for robot, colour in zip(fleet.robots, colours, strict=True)
    ]
    sheet = _Sheet(grid, scale, _fleet_legend_lines(fleet, title, frame), items)
    tint = np.empty((grid.height, grid.width, 3), dtype=np.uint8)
    tint[:] = UNREACHABLE
    for robot, colour in zip(fleet.robots, colours, strict=True):
        tint[fleet.territories == robot.number] = _tinted(colour)
    tint[grid.blocked] = OBSTACLE
    draw = sheet.paste_map(_scaled(tint, grid, scale))
    marker = sheet.marker
    for robot, colour in zip(fleet.robots, colours, strict=True):
        centres = _centres(robot.plan.xy, grid.height, scale, sheet.margin)
        # Below 3 pixels a cell a line would fill it: the tint shows the robot's cells.
        if scale >= 3 and len(centres) > 1:
            _draw_polyline(draw, centres, colour, max(1, round(scale / 6)), joint=scale >= 12)
        sx, sy = centres[0].tolist()
        ex, ey = centres[-1].tolist()
        draw.rectangle(
            (ex - marker, ey - marker, ex + marker, ey + marker), fill=colour, outline=WHITE
        )
        draw.ellipse(
            (sx - marker, sy - marker, sx + marker, sy + marker),
            fill=colour,
            outline=WHITE,
            width=2,
        )
    return sheet.finish()


def write_fleet_png(
    fleet: FleetPlan,
    grid: Grid,
    path: str | os.PathLike[str],
    *,
    title: str = "",
    px_per_cell: int | None = None,
    frame: MapFrame | None = None,
) -> None:
    """Write :func:`render_fleet` to ``path`` as PNG, atomically."""
    image = render_fleet(fleet, grid, title=title, px_per_cell=px_per_cell, frame=frame)
    write_atomic(Path(path), _png(image))


def _png(image: Any) -> bytes:
    out = io.BytesIO()
    image.save(out, format="PNG", optimize=False, compress_level=6)
    return out.getvalue()


def _scale_for(grid: Grid, size: tuple[int, int], px_per_cell: int | None) -> int:
    """Pixels a cell for a plan of ``size`` cells on ``grid`` (checked; automatic if None)."""
    if grid.size != size:
        raise ValueError(
            f"plan is for a {size[0]}x{size[1]} map, the grid is {grid.width}x{grid.height}"
        )
    scale = px_per_cell or auto_px_per_cell(grid.width, grid.height)
    check_px_per_cell(grid, scale)
    return scale


class _Sheet:
    """A picture laid out: the map, ``scale`` pixels a cell, above its legend lines and swatches.

    :meth:`paste_map` puts the map's pixels in its frame and returns the
    Pillow drawing to draw paths on; :meth:`finish` draws the legend.
    """

    def __init__(
        self, grid: Grid, scale: int, legend: list[str], items: Sequence[tuple[str, RGB]]
    ) -> None:
        from PIL import Image, ImageDraw

        self.map_w, self.map_h = grid.width * scale, grid.height * scale
        self.font_size = max(13, min(64, round(max(self.map_w, 480) / 42)))
        self.font = _font(self.font_size)
        self.margin = max(10, self.font_size)
        self.line_h = round(self.font_size * 1.35)
        #: the size of the start, end and robot marks
        self.marker = max(scale * 0.36, max(self.map_w, self.map_h) / 120, 4.0)
        self.legend = legend
        probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
        content_w = max([self.map_w] + [_text_w(probe, line, self.font) for line in legend])
        self.swatches = self._swatch_layout(probe, content_w, items)
        swatch_rows = 1 + max(row for row, _, _, _ in self.swatches)
        legend_h = self.line_h * (len(legend) + swatch_rows) + self.margin // 2
        size = (content_w + 2 * self.margin, self.map_h + legend_h + 2 * self.margin)
        self.canvas = Image.new("RGB", size, WHITE)
        self.draw = ImageDraw.Draw(self.canvas)

    def paste_map(self, pixels: np.ndarray) -> Any:
        from PIL import Image

        margin = self.margin
        self.canvas.paste(Image.fromarray(pixels), (margin, margin))
        frame = (margin - 1, margin - 1, margin + self.map_w, margin + self.map_h)
        self.draw.rectangle(frame, outline=OBSTACLE, width=1)
        return self.draw

    def finish(self) -> Any:
        """Draw the swatches, then the legend's lines, under the map; the picture."""
        draw, font, font_size, line_h = self.draw, self.font, self.font_size, self.line_h
        left, top = self.margin, self.margin + self.map_h + self.margin // 2
        box = round(font_size * 0.8)
        for row, x, label, colour in self.swatches:
            x, y = left + x, top + row * line_h
            square = (x, y + (line_h - box) // 2, x + box, y + (line_h - box) // 2 + box)
            if label == "start":
                draw.ellipse(square, fill=colour)
            else:
                draw.rectangle(square, fill=colour, outline=GRID_LINE if label != "end" else None)
            draw.text((x + round(font_size * 1.2), y), label, fill=TEXT, font=font)
        y = top + line_h * (1 + max(row for row, _, _, _ in self.swatches))
        for line in self.legend:
            draw.text((left, y), line, fill=TEXT, font=font)
            y += line_h
        return self.canvas

    def _swatch_layout(
        self, draw: Any, width: int, items: Sequence[tuple[str, RGB]]
    ) -> list[tuple[int, int, str, RGB]]:
        """``(row, x, label, colour)`` of each legend swatch, wrapped to ``width`` pixels."""
        placed = []
        row = x = 0
        for label, colour in items:
            item_w = round(self.font_size * 1.2) + _text_w(draw, label, self.font) + self.font_size
            if x > 0 and x + item_w > width:
                row, x = row + 1, 0
            placed.append((row, x, label, colour))
            x += item_w
        return placed


def robot_colour(number: int) -> RGB:
    """Robot ``number``'s colour: hues a golden angle apart, so neighbours in number differ."""
    hue = ((number - 1) * 0.381966) % 1.0
    red, green, blue = colorsys.hsv_to_rgb(hue, 0.8, 0.72)
    return (round(red * 255), round(green * 255), round(blue * 255))


def _tinted(colour: RGB) -> RGB:
    """``colour`` three quarters of the way to white: a territory's background."""
    red, green, blue = (round(channel + (255 - channel) * 0.75) for channel in colour)
    return (red, green, blue)


def _fleet_legend_lines(fleet: FleetPlan, title: str, frame: MapFrame | None) -> list[str]:
    lines = [
        f"{title + ': ' if title else ''}{fleet.width} x {fleet.height} cells,"
        f" {len(fleet.robots)} robots, planner {fleet.planner}, direction order"
        f" {fleet.order}, y up",
        f"makespan {fleet.makespan_seconds:,.0f} s (lower bound"
        f" {fleet.lower_bound_seconds:,.0f} s), {fleet.covered:,} of {fleet.reachable:,}"
        f" reachable cells covered ({fleet.coverage:.1%})",
    ]
    if frame is not None:
        lines.append(
            f"cells {frame.cell_size:g} m, origin ({frame.origin_x:g}, {frame.origin_y:g},"
            f" {frame.yaw:g} rad)"
        )
    return lines


# -- the map -----------------------------------------------------------------


def _cell_raster(plan: Plan, grid: Grid, backtracking: np.ndarray, scale: int) -> np.ndarray:
    """The map's cells scaled up, top row first: obstacles, covered, unreachable, grid lines."""
    colour = np.empty((grid.height, grid.width, 3), dtype=np.uint8)
    colour[:] = FREE
    visited = np.zeros(grid.blocked.shape, dtype=bool)
    cells = plan.xy
    visited[cells[:, 1], cells[:, 0]] = True
    colour[visited] = COVERED
    if scale < 3:
        # Too small for lines: the cells a backtracking move crosses are painted its colour.
        crossed = cells[backtracking]
        colour[crossed[:, 1], crossed[:, 0]] = BACKTRACK
    if plan.unreachable:
        lost = np.asarray(plan.unreachable, dtype=np.int64).reshape(-1, 2)
        colour[lost[:, 1], lost[:, 0]] = UNREACHABLE
    colour[grid.blocked] = OBSTACLE
    return _scaled(colour, grid, scale)


def _scaled(colour: np.ndarray, grid: Grid, scale: int) -> np.ndarray:
    """Cell colours (row 0 at the bottom) as pixels, top row first, with grid lines from 6 px."""
    image = np.repeat(np.repeat(colour[::-1], scale, axis=0), scale, axis=1)
    if scale >= 6:
        lines = np.zeros(image.shape[:2], dtype=bool)
        lines[::scale, :] = True
        lines[:, ::scale] = True
        free = np.repeat(np.repeat(~grid.blocked[::-1], scale, axis=0), scale, axis=1)
        image[lines & free] = GRID_LINE
    return image


def _paint_floor(
    image: np.ndarray, route: Route, swept: np.ndarray, height: int, scale: int
) -> None:
    """Paint each pixel of the map's picture by the floor pixel under it: swept, missed, or
    blocked (``image`` is the cell raster, top row first)."""
    floor = route.frame.floor
    assert floor is not None
    rows, columns = image.shape[:2]
    xs = (np.arange(columns) + 0.5) / scale
    for top in range(0, rows, 256):
        band = np.arange(top, min(rows, top + 256))
        ys = height - (band + 0.5) / scale
        grid = np.column_stack((np.tile(xs, len(band)), np.repeat(ys, columns)))
        pixel = np.floor(floor.from_map(route.frame.points(grid)) / floor.resolution)
        pixel = pixel.astype(np.intp)
        floor_h, floor_w = floor.shape
        on = (pixel[:, 0] >= 0) & (pixel[:, 0] < floor_w) & (pixel[:, 1] >= 0)
        on &= pixel[:, 1] < floor_h
        passable = np.zeros(len(grid), dtype=bool)
        hit = np.zeros(len(grid), dtype=bool)
        passable[on] = floor.passable[pixel[on, 1], pixel[on, 0]]
        hit[on] = swept[pixel[on, 1], pixel[on, 0]]
        colour = np.empty((len(grid), 3), dtype=np.uint8)
        colour[:] = BLOCKED_FLOOR
        colour[passable & hit] = SWEPT
        colour[passable & ~hit] = MISSED
        image[band[0] : band[-1] + 1] = colour.reshape(len(band), columns, 3)


def _draw_edge_passes(
    draw: Any, route: Route, height: int, scale: int, margin: int, width: int
) -> None:
    """Each excursion's links and pass as a line from the cell it leaves, back to it."""
    for excursion in route.excursions:
        points = np.concatenate((route.cell_centre(excursion.after)[None], excursion.xy))
        grid = grid_units(route.frame, points)
        x = margin + grid[:, 0] * scale - 0.5
        y = margin + (height - grid[:, 1]) * scale - 0.5
        draw.line(list(zip(x.tolist(), y.tolist(), strict=True)), fill=EDGE_PASS, width=width)


def _centres(cells: np.ndarray, height: int, scale: int, margin: int) -> np.ndarray:
    """Picture coordinates of cell centres (row 0 of the map at the bottom)."""
    x = margin + cells[:, 0] * scale + (scale - 1) / 2
    y = margin + (height - 1 - cells[:, 1]) * scale + (scale - 1) / 2
    return np.column_stack((x, y))


# -- the path ----------------------------------------------------------------


def _kind_runs(backtracking: np.ndarray) -> list[tuple[int, int, bool]]:
    """Runs ``(first move, last move, backtracking)`` of one move kind, moves counted from 1."""
    back = backtracking[1:]
    if len(back) == 0:
        return []
    edges = np.flatnonzero(np.diff(back.astype(np.int8))) + 1
    starts = np.concatenate(([0], edges))
    stops = np.concatenate((edges, [len(back)]))
    return [(int(a) + 1, int(b), bool(back[a])) for a, b in zip(starts, stops, strict=True)]


def _draw_path(
    draw: Any, centres: np.ndarray, backtracking: np.ndarray, width: int, joint: bool
) -> None:
    for first, last, back in _kind_runs(backtracking):
        colour = BACKTRACK if back else GREEDY
        _draw_polyline(draw, centres[first - 1 : last + 1], colour, width, joint)


def _draw_polyline(draw: Any, centres: np.ndarray, colour: RGB, width: int, joint: bool) -> None:
    """A line through ``centres`` in chunks of :data:`_POLYLINE_POINTS` that overlap by one."""
    for begin in range(0, max(len(centres) - 1, 1), _POLYLINE_POINTS - 1):
        points = centres[begin : begin + _POLYLINE_POINTS]
        draw.line(
            [tuple(p) for p in points.tolist()],
            fill=colour,
            width=width,
            joint="curve" if joint else None,
        )


def _draw_arrows(
    draw: Any, centres: np.ndarray, backtracking: np.ndarray, scale: int, size: float
) -> None:
    """Arrowheads on move midpoints, about ``3 * size`` pixels apart and at most MAX_ARROWS."""
    moves = len(centres) - 1
    if moves < 1:
        return
    every = max(1, math.ceil(3 * size / scale), math.ceil(moves / MAX_ARROWS))
    picked = np.arange(1 + (every // 2 if every > 1 else 0), moves + 1, every)
    head = centres[picked]
    tail = centres[picked - 1]
    direction = (head - tail) / scale
    middle = (head + tail) / 2
    # Arrows keep one size (the end marks') however small the cells, so they stay visible;
    # below 24 pixels a cell they cross the lines beside, and a white rim sets them apart.
    length = size
    rim = WHITE if scale < 24 else None
    for (mx, my), (dx, dy), step in zip(
        middle.tolist(), direction.tolist(), picked.tolist(), strict=True
    ):
        back = backtracking[step]
        tip = (mx + dx * length * 0.6, my + dy * length * 0.6)
        base_x, base_y = mx - dx * length * 0.4, my - dy * length * 0.4
        side_x, side_y = -dy * length * 0.45, dx * length * 0.45
        draw.polygon(
            [tip, (base_x + side_x, base_y + side_y), (base_x - side_x, base_y - side_y)],
            fill=BACKTRACK if back else GREEDY,
            outline=rim,
        )


def _draw_ends(draw: Any, centres: np.ndarray, size: float) -> None:
    (sx, sy), (ex, ey) = centres[0].tolist(), centres[-1].tolist()
    draw.rectangle((ex - size, ey - size, ex + size, ey + size), fill=END, outline=WHITE, width=2)
    draw.ellipse((sx - size, sy - size, sx + size, sy + size), fill=START, outline=WHITE, width=2)


def _number_first_visits(
    draw: Any, cells: np.ndarray, height: int, scale: int, margin: int
) -> None:
    """The step that first reached each cell, small in its corner (as Figure 11 numbers them)."""
    font = _font(max(9, scale // 4))
    seen: set[tuple[int, int]] = set()
    for step, (x, y) in enumerate(cells.tolist()):
        if (x, y) in seen:
            continue
        seen.add((x, y))
        left = margin + x * scale + 2
        top = margin + (height - 1 - y) * scale + 1
        draw.text((left, top), str(step), fill=(90, 90, 110), font=font)


# -- the legend --------------------------------------------------------------

_SWATCHES: tuple[tuple[str, RGB], ...] = (
    ("greedy move", GREEDY),
    ("backtrack move", BACKTRACK),
    ("start", START),
    ("end", END),
    ("obstacle", OBSTACLE),
    ("unreachable", UNREACHABLE),
    ("covered", COVERED),
)
_FLOOR_SWATCHES: tuple[tuple[str, RGB], ...] = (
    ("edge pass", EDGE_PASS),
    ("swept floor", SWEPT),
    ("missed floor", MISSED),
)


def _legend_lines(
    plan: Plan, title: str, frame: MapFrame | None, floor_covered: float | None = None
) -> list[str]:
    stats = plan.stats
    lines = [
        f"{title + ': ' if title else ''}{plan.width} x {plan.height} cells, start"
        f" ({plan.start[0]}, {plan.start[1]}), direction order {plan.order}, y up",
        f"{stats.moves:,} moves, {stats.covered:,} of {stats.reachable:,} reachable cells"
        f" covered ({stats.coverage:.1%}), {stats.unreachable:,} unreachable,"
        f" {stats.revisits:,} revisits, {stats.turns:,} turns, {stats.backtracks:,} backtracks",
    ]
    if frame is not None:
        facts = [
            f"cells {frame.cell_size:g} m",
            f"origin ({frame.origin_x:g}, {frame.origin_y:g}, {frame.yaw:g} rad)",
        ]
        if frame.angle:
            facts.append(f"grid turned {frame.angle:g} deg")
        if frame.free_area_covered is not None:
            facts.append(f"free area covered {frame.free_area_covered:.1%}")
        if floor_covered is not None:
            facts.append(f"floor covered {floor_covered:.1%}")
        facts.append(f"about {stats.drive_seconds / 60:,.1f} min of driving")
        lines.append(", ".join(facts))
    return lines


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _text_w(draw: Any, text: str, font: Any) -> int:
    left, _, right, _ = draw.textbbox((0, 0), text, font=font)
    width: float = right - left
    return math.ceil(width)
