"""Citations of ``docs/method.md §N`` in the code and docs point at sections that exist."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
METHOD_DOC = ROOT / "docs" / "method.md"

#: A section number: ``7`` or ``7.5``.
_NUMBER = r"\d+(?:\.\d+)*"
#: A heading ``## 7. Title`` or ``### 7.5 Title``.
_HEADING = re.compile(rf"^#{{2,6}}\s+({_NUMBER})\.?\s", re.MULTILINE)
#: ``docs/method.md §7`` (optionally in backticks), with any chained ``, §8`` / ``and §9.1`` /
#: ``-§12`` after it; the text between may wrap onto the next line of a docstring.
_CITATION = re.compile(
    rf"docs/method\.md`*((?:[\s,`]*(?:and|or|to|-|–)?\s*§\s*{_NUMBER})+)", re.IGNORECASE
)
_SECTION = re.compile(rf"§\s*({_NUMBER})")


def section_numbers(markdown: str) -> set[str]:
    """Numbers of the numbered headings of a Markdown document (``{"1", "3.4", ...}``)."""
    return set(_HEADING.findall(markdown))


def cited_sections(text: str) -> list[str]:
    """Section numbers cited as ``docs/method.md §N`` in ``text``, in order of appearance."""
    out: list[str] = []
    for match in _CITATION.finditer(text):
        out.extend(n.rstrip(".") for n in _SECTION.findall(match.group(1)))
    return out


def _citing_files() -> list[Path]:
    files = sorted((ROOT / "src").rglob("*.py"))
    for folder in ("examples", "benchmarks"):
        files += sorted((ROOT / folder).rglob("*.py"))
    files += [ROOT / "README.md"]
    return [f for f in files if f.is_file()]


def test_parsers_on_known_text() -> None:
    doc = "# Title\n\n## 3. Data\n\n### 3.4 Scaling\n\ntext ## 9. not a heading\n## 10. End\n"
    assert section_numbers(doc) == {"3", "3.4", "10"}
    text = (
        "see docs/method.md §3.4 and ``docs/method.md`` §7, §8.2 and §13.3; "
        "METHOD §5 is not ours; docs/method.md\n    §12."
    )
    assert cited_sections(text) == ["3.4", "7", "8.2", "13.3", "12"]
    assert cited_sections("docs/method.md describes it") == []


def test_method_doc_numbering_is_consecutive() -> None:
    numbers = section_numbers(METHOD_DOC.read_text(encoding="utf-8"))
    top = sorted(int(n) for n in numbers if "." not in n)
    assert top == list(range(1, len(top) + 1))
    for parent in top:
        subs = sorted(int(n.split(".")[1]) for n in numbers if n.startswith(f"{parent}."))
        assert subs == list(range(1, len(subs) + 1)), f"§{parent} subsections {subs}"


@pytest.mark.parametrize(
    "section",
    # The sections the code's citations map to (``METHOD §7 step 5`` -> ``§7.5``,
    # ``METHOD §13 #2`` -> ``§13.2``, ...): they must stay where the docstrings expect them.
    ["3", "3.4", "4", "5", "6", "6.4", "7", "7.5", "7.6", "7.7", "8", "8.2", "8.4", "8.5"]
    + ["8.6", "9", "9.1", "10", "11", "12", "13.2", "13.3"],
)
def test_cited_sections_exist(section: str) -> None:
    assert section in section_numbers(METHOD_DOC.read_text(encoding="utf-8"))


def test_every_citation_resolves() -> None:
    sections = section_numbers(METHOD_DOC.read_text(encoding="utf-8"))
    missing = [
        f"{path.relative_to(ROOT)}: docs/method.md §{n}"
        for path in _citing_files()
        for n in cited_sections(path.read_text(encoding="utf-8"))
        if n not in sections
    ]
    assert not missing, "citations of missing sections:\n" + "\n".join(missing)
