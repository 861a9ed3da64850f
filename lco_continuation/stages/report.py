"""The per-run report: report.html beside results.json. The answers first (the case
in one line, linear flutter, the lowest LCO speed, the LCO families, warnings, time per
stage: lco_continuation.reporting.headline), then a section per stage with formatted
tables and its figures, then the case and the versions used. One self-contained file:
figures are embedded as data URIs, nothing else is loaded. It reads only what the run
directory holds, so it can be regenerated at any time (``--only report``)."""
from __future__ import annotations

import math
import platform
from html import escape
from pathlib import Path
from typing import Optional

import yaml

from .. import __version__
from ..reporting import detail, headline
from ..reporting.html import page, table

TITLES = {"modes": "Structural modes", "aero": "Unsteady aerodynamics",
          "rfa": "Rational function approximation", "flutter": "Linear flutter",
          "branches": "LCO branches", "simulations": "Time responses", "map": "Response map"}


def _sections(results: dict, out: Path, summary: Optional[dict]) -> list:
    render = {"modes": lambda: detail.modes(results, out),
              "aero": lambda: detail.aero(results, out),
              "rfa": lambda: detail.rfa(results, out),
              "flutter": lambda: detail.flutter(results, out),
              "branches": lambda: detail.branches(results, out, summary),
              "simulations": lambda: detail.simulations(results, out),
              "map": lambda: detail.response_map(results, out)}
    kinds = {"branches": list, "simulations": list}
    present = [s for s in TITLES if isinstance(results.get(s), kinds.get(s, dict))]
    body = ["<nav>Detail: " + " · ".join(f'<a href="#{s}">{TITLES[s]}</a>' for s in present)
            + ' · <a href="#case">Case</a> · <a href="#run">Run</a></nav>']
    for s in present:
        body.append(f'<h2 id="{s}">{TITLES[s]}</h2>' + render[s]())
    return body


def _versions():
    rows = [("lco_continuation", __version__), ("python", platform.python_version()),
            ("platform", platform.platform())]
    for mod in ("numpy", "scipy", "casadi", "matplotlib"):
        try:
            rows.append((mod, getattr(__import__(mod), "__version__", "?")))
        except ImportError:
            rows.append((mod, "not installed"))
    return rows


def render(results: dict, case_dump: dict, out_dir: Path, summary: Optional[dict] = None,
           record: Optional[dict] = None) -> str:
    """HTML text of the report for ``results`` (results.json) in ``out_dir``;
    ``summary`` is branches_summary.json, ``record`` run.json."""
    out = Path(out_dir)
    freeplay = math.radians(float((case_dump.get("hinge") or {}).get("freeplay_deg") or 0.0))
    title = f"lco_continuation report: {results.get('case')}"
    body = [f"<h1>{escape(title)}</h1>",
            headline.render(results, case_dump, summary, record, freeplay)]
    body += _sections(results, out, summary)
    body.append('<h2 id="case">Case</h2><details><summary>The case file as read (with defaults)'
                "</summary><pre>" + escape(yaml.safe_dump(case_dump, sort_keys=False)) + "</pre></details>")
    body.append('<h2 id="run">Run</h2>' + table(_versions(), ("item", "version")))
    return page(title, body)


def run(ctx):
    """Write report.html from results.json and the figures in the run directory."""
    # the stored file, not the in-memory sections: plain JSON values, exactly what was written
    results = ctx.out.read_json("results.json", default=None) or dict(ctx.results)
    summary = ctx.out.read_json("branches_summary.json", default=None)
    record = ctx.out.read_json("run.json", default=None)
    text = render(results, ctx.case.model_dump(mode="json"), ctx.out.path, summary, record)
    path = ctx.out.write_text("report.html", text)
    ctx.log(f"[report] {path.resolve()}")
    return None
