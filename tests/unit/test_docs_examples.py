"""The docs' Python examples run as written: every ```python block of README.md and docs/*.md,
in order, one namespace per page, in a scratch folder that sees the repository's cases/.
A block whose first line is ``# sketch: ...`` shows a shape (a protocol) and is not run."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def blocks(page: Path) -> list[str]:
    return [code for code in BLOCK.findall(page.read_text(encoding="utf-8"))
            if not code.startswith("# sketch:")]


def test_the_api_page_has_examples():
    """The test below is not vacuous: the API page and the README hold examples."""
    assert len(blocks(REPO / "docs" / "api.md")) >= 5
    assert blocks(REPO / "README.md")


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p)], ids=lambda p: p.name)
def test_python_blocks_run(page, tmp_path, monkeypatch):
    (tmp_path / "cases").symlink_to(REPO / "cases")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__docs__"}
    for number, code in enumerate(blocks(page), start=1):
        try:
            exec(compile(code, f"{page.name}, python block {number}", "exec"), namespace)
        except Exception as error:  # name the page and block that broke
            raise AssertionError(f"{page.name}, python block {number} failed: {error!r}\n"
                                 f"{code}") from error
    assert os.getcwd() == str(tmp_path)
