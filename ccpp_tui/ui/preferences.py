"""What the app remembers between runs: the theme, the zoom, the play speed, the side panel.

Kept as a small JSON file in the user's config folder (``platformdirs``:
``~/.config/ccpp-tui/preferences.json`` on Linux).  Reading never fails: a
missing file, a file that is not JSON, or a value of the wrong type or out of
range gives the default for that value, and the app starts as usual.  Writing
is atomic, and a failed write is only reported by its return value (the app
carries on without remembering).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import platformdirs

from ccpp_tui.errors import InputError
from ccpp_tui.files import write_atomic
from ccpp_tui.ui.planning import DEFAULT_SPEED, SPEEDS

#: the file's name in the config folder
FILE_NAME = "preferences.json"
#: the zoom levels the map view has (compact, normal, C-costs, overview)
ZOOMS = (0, 1, 2, 3)


@dataclass
class Preferences:
    """The remembered settings; ``theme`` None is Textual's default theme."""

    theme: str | None = None
    zoom: int = 1
    speed: int = DEFAULT_SPEED
    side_panel: bool = True


def default_path() -> Path:
    """Where ``ccpp-tui`` keeps its preferences for this user."""
    return Path(platformdirs.user_config_dir("ccpp-tui")) / FILE_NAME


def load_preferences(path: Path) -> Preferences:
    """The preferences in ``path``, each bad or missing value replaced by its default."""
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return Preferences()
    if not isinstance(data, dict):
        return Preferences()
    prefs = Preferences()
    theme = data.get("theme")
    if isinstance(theme, str) and theme:
        prefs.theme = theme
    zoom = data.get("zoom")
    if type(zoom) is int and zoom in ZOOMS:
        prefs.zoom = zoom
    speed = data.get("speed")
    if type(speed) is int and speed in SPEEDS:
        prefs.speed = speed
    side = data.get("side_panel")
    if isinstance(side, bool):
        prefs.side_panel = side
    return prefs


def save_preferences(prefs: Preferences, path: Path) -> bool:
    """Write ``prefs`` to ``path`` (making its folder); False if that failed."""
    text = json.dumps(asdict(prefs), indent=2) + "\n"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, text.encode("utf-8"))
    except (OSError, InputError):
        return False
    return True
