"""The repository is self-contained: every file that docs/, cases/, scripts/ and the
package cite by path (``*.md``, ``*.yaml``, ``*.py`` with a folder, and markdown links)
is a file of the repository, found from the citing file's folder, the repository's
root or the package's folder, and nothing points above the root."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "lco_continuation"
#: a path-like token: folders and a file name with one of the cited extensions
TOKEN = re.compile(r"(?<![\w./-])((?:\.\./|\./)*(?:[\w-]+/)+[\w.-]+\.(?:md|ya?ml|py))\b")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def _sources():
    for d, pats in (("docs", ("*.md",)), ("cases", ("*.yaml",)), ("scripts", ("*.py",)),
                    ("lco_continuation", ("*.py",)), (".", ("README.md",))):
        for pat in pats:
            yield from (ROOT / d).rglob(pat) if d != "." else (ROOT / d).glob(pat)


def _cited(src: Path):
    text = src.read_text()
    yield from TOKEN.findall(text)
    if src.suffix == ".md":
        yield from (t for t in LINK.findall(text) if not re.match(r"\w+://", t) and re.search(r"[./]", t))


def _found(path: str, src: Path) -> bool:
    for base in (src.parent, ROOT, PKG):
        p = (base / path).resolve()
        if p.exists() and (p == ROOT or ROOT in p.parents):
            return True
    return False


def test_cited_paths_are_in_the_repository():
    missing = []
    for src in _sources():
        for path in _cited(src):
            if not _found(path, src):
                missing.append(f"{src.relative_to(ROOT)}: {path}")
    assert not missing, "\n".join(missing)


def test_the_contract_is_in_docs():
    text = (ROOT / "docs" / "contract.md").read_text()
    for item in ("lco run CASE.yaml --out DIR", "## Case file keys", "results.json", "model.npz",
                 "lowest_lco_speed", "run.json", "## Conventions", "aic(panel_corners"):
        assert item in text, item
