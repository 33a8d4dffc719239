"""The legend: what the map view's colours and glyphs mean.

Each entry is drawn by the map view itself (:meth:`MapView.swatch`), so the
legend always matches the map, whatever the theme or the app's ``.tcss``::

    legend = Legend(map_view, keys=EDIT_KEYS)   # or Legend(map_view) for all entries
    legend.keys = PLAN_KEYS                     # switch the subset with the mode
    legend.robots = 3                           # a fleet: one entry per robot's colour
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from ccpp_tui.ui.drawing.look import Swatch, robot_swatches
from ccpp_tui.ui.widgets.map_view import SWATCHES, MapView

#: the entries worth showing in each mode
EDIT_SWATCHES = ("free", "obstacle", "start", "cursor", "preview")
PLAN_SWATCHES = ("free", "obstacle", "start", "covered", "revisit", "backtrack", "robot", "cursor")
MONITOR_SWATCHES = (
    "free",
    "obstacle",
    "planned",
    "reported",
    "off-plan",
    "discovered",
    "robot",
    "cursor",
)
ALL_SWATCHES = tuple(swatch.key for swatch in SWATCHES)


class Legend(Widget):
    """A column of sample cells with their meaning, for a :class:`MapView`."""

    DEFAULT_CSS = """
    Legend {
        height: auto;
        width: auto;
        padding: 0 1;
    }
    """

    keys: reactive[tuple[str, ...]] = reactive(ALL_SWATCHES, layout=True)
    #: a fleet's size: above 1, the one robot's entry gives way to one per robot's colour
    robots: reactive[int] = reactive(1, layout=True)

    def __init__(
        self,
        map_view: MapView,
        keys: Sequence[str] = ALL_SWATCHES,
        *,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.map_view = map_view
        unknown = set(keys) - set(ALL_SWATCHES)
        if unknown:
            raise ValueError(f"unknown legend keys: {sorted(unknown)}")
        self.set_reactive(Legend.keys, tuple(keys))

    def render(self) -> Text:
        text = Text(no_wrap=True, end="")
        wanted = set(self.keys)
        swatches: tuple[Swatch, ...] = SWATCHES
        if self.robots > 1 and "robot" in wanted:
            robots = robot_swatches(self.robots)
            swatches = tuple(swatch for swatch in SWATCHES if swatch.key != "robot") + robots
            wanted |= {swatch.key for swatch in robots}
        for swatch in swatches:
            if swatch.key in wanted:
                sample, style = self.map_view.swatch(swatch)
                if text:
                    text.append("\n")
                text.append(sample, style)
                text.append(f" {swatch.label}")
        return text

    def notify_style_update(self) -> None:
        # A theme change restyles the map view's samples too.
        super().notify_style_update()
        self.refresh(layout=True)
