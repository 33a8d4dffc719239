"""The README is a front page of at most 8 KB, and every link between it and docs/ resolves.

A relative link must name a file that exists; a ``#fragment`` must be the
anchor of a heading in the target page as both GitHub and mkdocs compute it
(the two differ on some punctuation, so a heading whose two anchors differ
cannot be linked to).  Links inside code are not links and are skipped.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import unicodedata
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: "at most 8 KB" for the front page, in bytes on disk
README_LIMIT = 8 * 1024

_FENCE = re.compile(r"^\s*(```|~~~)")
_HEADING = re.compile(r"^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
_CODE_SPAN = re.compile(r"(`+)(.+?)\1")
# [text](target "title") and ![alt](target); the text may hold one level of brackets.
_INLINE_LINK = re.compile(
    r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]"  # [text]
    r"\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)"  # (target "title")
)
_REFERENCE_DEFINITION = re.compile(r"^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


@dataclass(frozen=True)
class Link:
    source: Path
    line: int
    target: str

    def __str__(self) -> str:
        return f"{self.source.relative_to(ROOT)}:{self.line}: {self.target}"


def pages() -> list[Path]:
    return [README, *sorted(DOCS.rglob("*.md"))]


def _prose_lines(text: str) -> Iterator[tuple[int, str]]:
    """Line numbers and lines outside fenced code blocks."""
    fenced = False
    for number, line in enumerate(text.splitlines(), start=1):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line


def links_in(page: Path) -> list[Link]:
    found = []
    for number, line in _prose_lines(page.read_text(encoding="utf-8")):
        # What looks like a link inside a code span is not one: blank the spans
        # out (keeping the columns) before looking for links.
        prose = _CODE_SPAN.sub(lambda span: "x" * len(span.group(0)), line)
        for match in _INLINE_LINK.finditer(prose):
            found.append(Link(page, number, line[match.start(1) : match.end(1)]))
        definition = _REFERENCE_DEFINITION.match(line)
        if definition:
            found.append(Link(page, number, definition.group(1)))
    return found


def heading_texts(page: Path) -> list[str]:
    """Each heading as it renders: code spans, emphasis and link syntax removed."""
    texts = []
    for _, line in _prose_lines(page.read_text(encoding="utf-8")):
        match = _HEADING.match(line)
        if match:
            text = _CODE_SPAN.sub(lambda span: span.group(2).strip(), match.group(2))
            text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", text)
            text = re.sub(r"(\*\*|\*)(.+?)\1", r"\2", text)
            texts.append(text)
    return texts


def github_anchor(text: str) -> str:
    """github-slugger: lower case, drop punctuation and symbols, each space a hyphen."""
    kept = "".join(
        char for char in text.lower() if char in " -_" or unicodedata.category(char)[0] in "LNM"
    )
    return kept.replace(" ", "-")


def mkdocs_anchor(text: str) -> str:
    """Python-Markdown's toc.slugify (mkdocs): ASCII only, a run of - and spaces is one -."""
    ascii_text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    kept = re.sub(r"[^\w\s-]", "", ascii_text).strip().lower()
    return re.sub(r"[-\s]+", "-", kept)


def anchors(page: Path, slugify: Callable[[str], str], separator: str) -> set[str]:
    """The page's heading anchors; a repeated anchor gets a counter, as each renderer adds it."""
    seen: set[str] = set()
    for text in heading_texts(page):
        anchor = base = slugify(text)
        counter = 0
        while anchor in seen:
            counter += 1
            anchor = f"{base}{separator}{counter}"
        seen.add(anchor)
    return seen


def broken(link: Link) -> str | None:
    """Why ``link`` does not resolve, or None when it does (or is not relative)."""
    if _SCHEME.match(link.target) or link.target.startswith("//"):
        return None  # a web address: not ours to check offline
    path_part, _, fragment = link.target.partition("#")
    if path_part.startswith("/"):
        return "an absolute path works on neither GitHub nor mkdocs; use a relative one"
    target = (link.source.parent / path_part).resolve() if path_part else link.source
    if not target.exists():
        shown = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
        return f"{shown} does not exist"
    if link.source.is_relative_to(DOCS) and not target.is_relative_to(DOCS):
        return "a page in docs/ may only link inside docs/ (mkdocs publishes nothing else)"
    if not fragment:
        return None
    if target.suffix != ".md":
        return f"#{fragment} points into {target.name}, which is not a Markdown page"
    on_github = fragment in anchors(target, github_anchor, "-")
    on_mkdocs = fragment in anchors(target, mkdocs_anchor, "_")
    if on_github and on_mkdocs:
        return None
    if not (on_github or on_mkdocs):
        return f"{target.name} has no heading with the anchor #{fragment}"
    return f"#{fragment} is an anchor on {'GitHub' if on_github else 'mkdocs'} only"


def test_the_readme_is_a_front_page_of_at_most_8_kb() -> None:
    size = len(README.read_bytes())
    assert size <= README_LIMIT, f"README.md is {size:,} bytes; move detail into docs/"


def test_the_readme_shows_the_test_command_ci_runs() -> None:
    """.ci/run runs the README's test command verbatim: the two must not drift apart."""
    ci_lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    commands = [line for line in ci_lines if line.startswith("pip install '.[test]'")]
    assert commands == ["pip install '.[test]' && pytest"]
    readme_lines = README.read_text(encoding="utf-8").splitlines()
    shown = [line.split("  #")[0].strip() for line in readme_lines]  # without the comment
    assert commands[0] in shown


def test_the_readme_links_into_every_page_of_the_manual() -> None:
    linked = {
        (README.parent / link.target.partition("#")[0]).resolve() for link in links_in(README)
    }
    unlinked = [page.name for page in sorted(DOCS.glob("*.md")) if page not in linked]
    assert not unlinked, f"pages the README does not link to: {unlinked}"


@pytest.mark.parametrize("page", pages(), ids=lambda page: str(page.relative_to(ROOT)))
def test_every_relative_link_resolves(page: Path) -> None:
    problems = [f"{link}: {reason}" for link in links_in(page) if (reason := broken(link))]
    assert not problems, "\n".join(problems)


def test_the_pages_link_to_each_other() -> None:
    """Guards the link finder itself: the manual has cross-page links with anchors."""
    cross = [link for page in pages() for link in links_in(page) if ".md#" in link.target]
    assert len(cross) >= 10


def test_heading_anchors_follow_github_and_mkdocs() -> None:
    assert github_anchor("On an emulated Mega 2560 (simavr)") == "on-an-emulated-mega-2560-simavr"
    assert github_anchor("Keys, and more") == mkdocs_anchor("Keys, and more") == "keys-and-more"
    assert github_anchor("A - B") == "a---b"
    assert mkdocs_anchor("A - B") == "a-b"
    assert mkdocs_anchor("4096 × 4096") == "4096-4096"
    assert github_anchor("4096 × 4096") == "4096--4096"


@pytest.mark.skipif(
    importlib.util.find_spec("mkdocs") is None,
    reason="mkdocs is not installed (pip install '.[docs]')",
)
def test_mkdocs_builds_the_manual_strictly(tmp_path: Path) -> None:
    """mkdocs' own view: every page in the nav, no broken link or anchor."""
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path)],
        cwd=ROOT,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},  # mkdocs-material's banner about mkdocs 2
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("command", ["plan", "compare", "firmware", "monitor", "simulate"])
def test_the_help_sends_each_option_group_to_the_page_that_explains_it(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from ccpp_tui.cli import main

    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for page in re.findall(r"docs/[a-z-]+\.md", text):
        assert (ROOT / page).is_file(), page
    # The occupancy options and the metric exports are explained in occupancy.md.
    if "--cell-size M" in text and "occupancy maps" in text:
        assert "How an occupancy map becomes coverage cells; see docs/occupancy.md." in text
    if "--waypoints" in text:
        assert "see docs/occupancy.md for the formats" in text
