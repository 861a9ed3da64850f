"""The docs and the code's prose describe the code and its results as they are, not the
history of how they came about: no work-period labels ("S" + "ession 2", "(s" + "ession"),
no tracker numbers ("I" + "ssue 5") and no helper tags (H and a digit with "'s", or
after "helper" or "by") in

- docs/**/*.md and README.md, every line;
- the comments (``tokenize``) and docstrings (``ast``: every string literal that is a
  statement of its own, module, class and function docstrings included) of every .py
  file under lco_continuation/, scripts/, benchmarks/ and tests/.

Code is not scanned: pytest's fixture scope and subprocess's ``start_new_session`` are
names, not prose. The one phrase allowed in prose is "pytest s" + "ession", pytest's own
term for one test run (the scope of the shared fixtures in tests/conftest.py). There is
no changelog in the repository; a file named CHANGELOG* would be skipped, a changelog
being history by design. H alone is the number of harmonics ("H = 9", "H 15") and is
not flagged, nor is a Hankel function ("by H1(k)"); only the tag forms are.

The words are assembled from pieces in the code below so that this file's own prose
passes its own scan."""
import ast
import io
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CODE_DIRS = ("lco_continuation", "scripts", "benchmarks", "tests")

_S, _I = "sess" + "ion", "iss" + "ue"
#: what is flagged: a work-period word, a tracker word, a helper tag
NARRATION = re.compile(
    rf"\({_S}|\b{_S}s?\b|\b{_I}s?\b"
    r"|\b(helper\s+)?(?-i:H)[0-9]'s\b|\bhelper\s+(?-i:H)[0-9]\b|\bby\s+(?-i:H)[0-9]\b(?!\s*\()",
    re.IGNORECASE)
#: removed before the search: pytest's name for one test run (fixture scope)
ALLOWED = re.compile(rf"\bpytest\s+{_S}\b", re.IGNORECASE)


def hits(text: str) -> list:
    """The narrating matches in one line of prose."""
    return [m.group(0) for m in NARRATION.finditer(ALLOWED.sub("", text))]


def _changelog(path: Path) -> bool:
    return path.name.upper().startswith("CHANGELOG")


def markdown_files():
    files = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]
    return [p for p in files if p.is_file() and not _changelog(p)]


def python_files():
    return [p for d in CODE_DIRS for p in sorted((ROOT / d).rglob("*.py"))
            if not _changelog(p) and ".venv" not in p.parts]


def prose_lines(source: str):
    """(line number, text) of every comment and docstring line of a Python source."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            out.append((tok.start[0], tok.string))
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) \
                and isinstance(node.value.value, str):
            for i, line in enumerate(node.value.value.split("\n")):
                out.append((node.lineno + i, line))
    return sorted(out)


def _report(found):
    return "history narration (describe the code as it is):\n" + "\n".join(
        f"{path.relative_to(ROOT)}:{line}: {', '.join(words)}: {text.strip()[:120]}"
        for path, line, words, text in found)


def test_the_scanner_flags_narration_and_not_the_harmonics():
    for text in (f"({_S} 1)", f"{_S.capitalize()} 2 (2026-12-13)", f"({_I} 3, AC1)",
                 f"{_I.capitalize()} 5 acceptance 1", "H5's ExactFlow", "helper H4's code",
                 "fitted by helper H1", "the wing as refitted by H1 to Tables 1 and 2"):
        assert hits(text), text
    for text in ("H = 9", "at H = 27: 1.76 s", "H 15", "the first H of 9, 15, 21",
                 "H1(k) / (H1(k) + i H0(k))", f"built once per pytest {_S}",
                 "the harmonics H", "tissue", "sessionless", "divided by H1(k)",
                 "scaled by h2 (a local array)"):
        assert not hits(text), text


def test_no_history_narration_in_the_docs():
    found = []
    for path in markdown_files():
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if words := hits(line):
                found.append((path, n, words, line))
    assert not found, _report(found)


def test_no_history_narration_in_comments_and_docstrings():
    files = python_files()
    assert any(p.name == "test_no_history_narration.py" for p in files)
    found = []
    for path in files:
        for n, text in prose_lines(path.read_text(encoding="utf-8")):
            if words := hits(text):
                found.append((path, n, words, text))
    assert not found, _report(found)


@pytest.mark.parametrize("name", ["README.md", "docs/nonlinear.md", "docs/performance/branches.md"])
def test_the_scan_reaches_the_pages(name):
    assert ROOT / name in markdown_files()
