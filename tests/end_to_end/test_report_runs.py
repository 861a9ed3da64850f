"""report.html of the reference wing and the typical section (whole runs shared by
tests/conftest.py), read with an HTML parser: every figure of the run is embedded as a
PNG data URI, the page loads nothing else, and every headline figure (linear flutter by
both methods, the lowest LCO speed, the LCO family table) equals results.json."""
import base64
import math
from html.parser import HTMLParser

import pytest

from lco_continuation.reporting.answers import families
from lco_continuation.reporting.units import quantity, span

#: the slow tier (`-m "not slow"` leaves it out): the reference wing's and the section's whole runs
pytestmark = pytest.mark.slow


class _Page(HTMLParser):
    """Tags with their attributes, the text of every element with an id, and the cells
    of the table ``families``."""

    def __init__(self):
        super().__init__()
        self.tags, self.by_id, self.family_rows = [], {}, []
        self._open_ids, self._in_families, self._row, self._cell = [], False, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if "id" in a:
            self.by_id[a["id"]] = {"attrs": a, "text": ""}
            self._open_ids.append((tag, a["id"]))
        if tag == "table" and a.get("id") == "families":
            self._in_families = True
        elif self._in_families and tag == "tr":
            self._row = []
        elif self._in_families and tag == "td":
            self._cell = ""

    def handle_endtag(self, tag):
        if self._open_ids and self._open_ids[-1][0] == tag:
            self._open_ids.pop()
        if self._in_families and tag == "td":
            self._row.append(self._cell.strip())
            self._cell = None
        elif self._in_families and tag == "tr":
            if self._row:
                self.family_rows.append(self._row)
            self._row = None
        elif self._in_families and tag == "table":
            self._in_families = False

    def handle_data(self, data):
        for _, i in self._open_ids:
            self.by_id[i]["text"] += data
        if self._cell is not None:
            self._cell += data


def _page(out):
    p = _Page()
    p.feed((out / "report.html").read_text())
    return p


def _value(page, id_):
    return float(page.by_id[id_]["attrs"]["data-value"])


def _check_self_contained(page, out):
    imgs = [a for t, a in page.tags if t == "img"]
    assert imgs
    for a in imgs:
        src = a["src"]
        assert src.startswith("data:image/png;base64,"), src[:60]
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    # every figure the run wrote is on the page
    assert {a["alt"] for a in imgs} == {p.name for p in out.glob("*.png")}
    for tag, a in page.tags:
        assert tag not in ("link", "script", "iframe", "object", "embed"), tag
        assert "src" not in a or a["src"].startswith("data:"), (tag, a)
        assert "href" not in a or a["href"].startswith("#"), (tag, a)
        assert "url(" not in a.get("style", "")
    assert "url(" not in (out / "report.html").read_text().split("</style>")[0]


def _check_headline(page, res, freeplay_rad):
    fl = res["flutter"]
    assert _value(page, "flutter-speed") == fl["speed"]
    assert page.by_id["flutter-speed"]["text"] == quantity(fl["speed"], "m/s")
    assert _value(page, "flutter-frequency") == fl["frequency_hz"]
    assert page.by_id["flutter-frequency"]["text"] == quantity(fl["frequency_hz"], "Hz")
    assert _value(page, "flutter-crosscheck-speed") == fl["crosscheck"]["speed"]
    assert _value(page, "flutter-crosscheck-frequency") == fl["crosscheck"]["frequency_hz"]
    low = res["lowest_lco_speed"]
    assert _value(page, "lowest-lco-speed") == low["speed"]
    assert page.by_id["lowest-lco-speed"]["text"] == \
        ("" if low["determined"] else "≤ ") + quantity(low["speed"], "m/s")
    hb = [b for b in res["branches"] if b["method"] == "harmonic_balance"]
    assert len(page.family_rows) == len(hb) == len(families(res, freeplay_rad))
    for row, b in zip(page.family_rows, hb):
        f = [p["frequency_hz"] for p in b["points"]]
        s = [p["speed"] for p in b["points"]]
        a = [p["theta_peak"] / freeplay_rad for p in b["points"]]
        assert row[0] == f"LCO {b['id']}"
        assert row[1] == span(min(f), max(f), "Hz", 3)
        assert row[2] == span(min(s), max(s), "m/s")
        assert row[5] == span(min(a), max(a), "", 3)
        assert row[6] == str(b["harmonics"])


def test_wing_report_is_self_contained_and_matches_results(reference_wing_run):
    case, out, res = reference_wing_run
    page = _page(out)
    _check_self_contained(page, out)
    _check_headline(page, res, case.freeplay_rad)
    # the model is valid at every speed (flutter.validity), so the reference wing's
    # lowest LCO speed is determined: the fold of LCO 1's branch (IPOPT on the balance
    # and the continuation's lowest fold agree; where IPOPT fails, the lowest fold
    # located on the exact orbits)
    low = res["lowest_lco_speed"]
    assert res["flutter"]["validity"]["invalid_speeds"] == []
    assert low["determined"] is True and low["kind"] == "fold"
    fold = [d for d in res["branches"] if d["id"] == low["branch"]][0]
    folds = [sp["speed"] for sp in fold["special_points"] if sp["type"] == "fold" and
             (low["method"] != "exact" or sp.get("source") == "exact")]
    assert math.isclose(low["speed"], min(folds), rel_tol=1e-6)
    # the case's seed (branches.seeds) with what became of it
    import json
    from html import escape
    (seed,) = json.loads((out / "branches_summary.json").read_text())["seeds"]
    text = (out / "report.html").read_text()
    assert "Branches seeded by time responses" in text
    assert f"<td>{escape(seed['outcome'])}</td>" in text and f"LCO {seed['branch']}" in text


def test_section_report_is_self_contained_and_matches_results(section_run):
    case, out, res = section_run
    page = _page(out)
    _check_self_contained(page, out)
    _check_headline(page, res, case.freeplay_rad)
    low = res["lowest_lco_speed"]
    assert low["determined"] is True and low["kind"] == "fold"
    fold = [d for d in res["branches"] if d["id"] == low["branch"]][0]
    folds = [sp["speed"] for sp in fold["special_points"] if sp["type"] == "fold"]
    assert math.isclose(low["speed"], min(folds), rel_tol=1e-6)
