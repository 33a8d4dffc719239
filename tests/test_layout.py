"""The package's layout: one folder per concern, imports that point one way, no drifting lists.

* No import cycle anywhere in ``ccpp_tui``, counting imports inside functions too
  (a lazy import hides a cycle from Python, not from a reader) and the package faces
  an import runs on its way (``ccpp_tui.maps.grid`` runs ``maps/__init__``).
* Nothing loose at the top of the package but its entry points and the two shared modules.
* The core (everything but ``ui/`` and ``commands/``) never imports Textual, and mypy
  checks all of it strictly: pyproject's strict list is compared with the package.
* ``docs/development.md``'s module map is made from the modules' own docstrings; run
  ``python tests/test_layout.py`` to write it again after adding or moving a module.
* No test module imports another test module: shared test code lives in ``helpers``
  modules (and ``strategies``, the hypothesis strategies), one per folder.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "ccpp_tui"
DEVELOPMENT = ROOT / "docs" / "development.md"
MAP_START = "<!-- module map: written by tests/test_layout.py -->"
MAP_END = "<!-- end of the module map -->"
TOP_LEVEL = {"__init__.py", "__main__.py", "cli.py", "errors.py", "files.py"}
#: The layers that may import Textual; everything else is the core.
UI_LAYERS = ("ccpp_tui.ui", "ccpp_tui.commands")


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_modules() -> dict[str, Path]:
    return {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def imported_modules(path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``path`` imports, anywhere in it (``TYPE_CHECKING`` too)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                # ``from package import module`` imports the module, not the package's face.
                submodule = f"{base}.{alias.name}"
                found.add(submodule if submodule in modules else base)
    found = {imported for imported in found if imported in modules}
    # Importing ``a.b.c`` runs the faces ``a`` and ``a.b`` first: an import of
    # ``ccpp_tui.maps.grid`` from the planner runs everything ``maps/__init__``
    # imports.  A module's own packages are already running when it is imported.
    own = {".".join(name.split(".")[:depth]) for depth in range(1, name.count(".") + 2)}
    faces = {
        ".".join(imported.split(".")[:depth])
        for imported in found
        for depth in range(1, imported.count(".") + 1)
    }
    return (found | {face for face in faces if face in modules}) - own - {name}


def import_graph() -> dict[str, set[str]]:
    modules = package_modules()
    return {name: imported_modules(path, modules) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules (first == last), or None."""
    done: set[str] = set()
    for root in graph:
        if root in done:
            continue
        trail: list[str] = []
        on_trail: set[str] = set()
        stack: list[tuple[str, list[str]]] = [(root, sorted(graph[root]))]
        trail.append(root)
        on_trail.add(root)
        while stack:
            node, todo = stack[-1]
            if not todo:
                stack.pop()
                trail.pop()
                on_trail.discard(node)
                done.add(node)
                continue
            following = todo.pop()
            if following in on_trail:
                return [*trail[trail.index(following) :], following]
            if following not in done:
                stack.append((following, sorted(graph[following])))
                trail.append(following)
                on_trail.add(following)
    return None


def test_no_import_cycle() -> None:
    assert find_cycle(import_graph()) is None


def test_the_cycle_finder_finds_a_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert find_cycle(graph) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_nothing_loose_at_the_top() -> None:
    loose = {path.name for path in PACKAGE.iterdir() if path.is_file() and path.suffix == ".py"}
    assert loose == TOP_LEVEL
    for folder in PACKAGE.iterdir():
        if folder.is_dir() and folder.name not in ("__pycache__", "firmware"):
            assert (folder / "__init__.py").is_file(), f"{folder.name}/ has no face"


def test_each_folder_face_exports_what_callers_use() -> None:
    from ccpp_tui.bench import run_bench
    from ccpp_tui.export import FORMATS, write_export
    from ccpp_tui.maps import Grid, load_map
    from ccpp_tui.planner import Plan, create, plan_with, planner_names

    grid = load_map(ROOT / "maps" / "paper-fig11.txt")
    assert isinstance(grid, Grid) and callable(run_bench) and callable(write_export) and FORMATS
    plans = {name: plan_with(name, grid) for name in planner_names()}
    assert all(isinstance(plan, Plan) for plan in plans.values())
    # The paper's planner is one planner among the others, under one name.
    assert type(create("ccost", grid)).__name__ == "CCostPlanner"
    assert "ccost" in planner_names() and "CCostPlanner" not in dir(sys.modules["ccpp_tui.planner"])


def test_the_core_never_imports_textual() -> None:
    for name, path in package_modules().items():
        if name.startswith(UI_LAYERS):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = (
                [alias.name for alias in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else []
            )
            assert not any(n.split(".")[0] == "textual" for n in names), name


def strict_patterns() -> list[str]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    for override in config["tool"]["mypy"]["overrides"]:
        if override.get("strict"):
            return list(override["module"])
    return []


def is_matched(name: str, patterns: list[str]) -> bool:
    return any(
        name == pattern or (pattern.endswith(".*") and f"{name}.".startswith(pattern[:-1]))
        for pattern in patterns
    )


def test_mypy_checks_the_whole_core_strictly() -> None:
    patterns = strict_patterns()
    core = [name for name in package_modules() if not name.startswith(UI_LAYERS)]
    assert [name for name in core if not is_matched(name, patterns)] == []
    # And no pattern names a module that is not there (a list kept by hand drifts).
    modules = set(package_modules())
    for pattern in patterns:
        assert any(is_matched(name, [pattern]) for name in modules), pattern


def first_docstring_line(path: Path) -> str:
    docstring = ast.get_docstring(ast.parse(path.read_text())) or ""
    return docstring.split("\n\n")[0].replace("\n", " ").strip()


def module_map() -> str:
    """The module map of docs/development.md: each module with its docstring's first paragraph."""
    lines = []
    for name, path in package_modules().items():
        if name == "ccpp_tui":
            continue
        relative = path.relative_to(PACKAGE)
        shown = f"{relative.parent}/" if path.name == "__init__.py" else str(relative)
        depth = len(relative.parts) - (2 if path.name == "__init__.py" else 1)
        lines.append(f"{'    ' * depth}- `{shown}`: {first_docstring_line(path)}")
    return "\n".join(lines)


def documented_map() -> str:
    text = DEVELOPMENT.read_text()
    return text.split(MAP_START, 1)[1].split(MAP_END, 1)[0].strip("\n")


def test_the_module_map_lists_every_module() -> None:
    assert documented_map() == module_map(), "run `python tests/test_layout.py` to write it again"


#: Modules that may pass :data:`MODULE_LINES`: each one state machine that reads best whole.
WHOLE_MODULES = {"ccpp_tui.planner.ccost", "ccpp_tui.robot.feeder"}
MODULE_LINES = 600


def test_no_module_mixes_concerns_past_600_lines() -> None:
    long = {
        name: lines
        for name, path in package_modules().items()
        if (lines := len(path.read_text().splitlines())) > MODULE_LINES
    }
    assert set(long) <= WHOLE_MODULES, long


def test_no_test_module_imports_another() -> None:
    tests = ROOT / "tests"
    shared = {"helpers", "strategies", "conftest"}
    for path in tests.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("tests"):
                parts = (node.module or "").split(".")
                # The oracles package (the planners before they were compiled) is shared too.
                shared_module = parts[-1] in shared or parts[-1] == "tests" or "oracles" in parts
                assert shared_module, f"{path.relative_to(ROOT)}: {node.module}"


if __name__ == "__main__":
    text = DEVELOPMENT.read_text()
    before, rest = text.split(MAP_START, 1)
    after = rest.split(MAP_END, 1)[1]
    DEVELOPMENT.write_text(f"{before}{MAP_START}\n{module_map()}\n{MAP_END}{after}")
    sys.exit(0)
