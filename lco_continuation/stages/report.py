"""The per-run report: report.html beside results.json, with each stage's figures and a
short table, the case, and the run's settings and versions. It reads only what the
run directory holds, so it can be regenerated at any time (``--only report``)."""
from __future__ import annotations

import html
import json
import platform
from pathlib import Path

from .. import __version__

#: figures of each section, in the order shown (files that do not exist are skipped)
FIGURES = {
    "modes": ["modes_shapes.png", "modes_vs_stiffness.png"],
    "aero": ["aero_grid.png", "aero_gaf.png"],
    "rfa": ["rfa_fit.png"],
    "flutter": ["flutter_root_locus.png", "flutter_vg.png", "flutter_hinge_sweep.png"],
    "branches": ["branches_amplitude.png", "branches_frequency.png"],
    "simulations": [],
    "map": ["map.png"],
}

TITLES = {"modes": "Structural modes", "aero": "Unsteady aerodynamics",
          "rfa": "Rational function approximation", "flutter": "Linear flutter",
          "branches": "LCO branches", "simulations": "Time responses", "map": "Response map"}


def _fmt(v):
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.5g}"
    if isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v) and len(v) <= 16:
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, (list, dict)):
        s = json.dumps(v)
        return s if len(s) < 160 else s[:157] + "..."
    return str(v)


def _table(rows, header=None) -> str:
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{html.escape(_fmt(c))}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _scalars(section: dict) -> str:
    rows = [(k, v) for k, v in section.items()
            if not (isinstance(v, list) and v and isinstance(v[0], (dict, list)))
            and not isinstance(v, dict)]
    return _table(rows, ("quantity", "value")) if rows else ""


def _section_body(name, sec) -> str:
    parts = []
    if name == "flutter" and isinstance(sec, dict):
        parts.append(_scalars(sec))
        cc = sec.get("crosscheck")
        if isinstance(cc, dict):
            parts.append("<p>Cross-check</p>" + _table(cc.items(), ("quantity", "value")))
        sweep = sec.get("hinge_sweep") or []
        if sweep:
            keys = list(sweep[0].keys())
            step = max(1, len(sweep) // 12)
            parts.append(f"<p>Hinge-stiffness sweep ({len(sweep)} values, every {step}th shown)</p>"
                         + _table([[r.get(k) for k in keys] for r in sweep[::step]], keys))
    elif name == "branches" and isinstance(sec, list):
        rows = []
        for b in sec:
            pts = b.get("points", [])
            sp = b.get("speed_range") or ([min(p["speed"] for p in pts), max(p["speed"] for p in pts)] if pts else [])
            err = b.get("hb_theta_peak_error")
            rows.append([b.get("id"), b.get("family"), b.get("method"), b.get("harmonics"),
                         len(pts), sum(1 for p in pts if p.get("exact_orbit")), sp,
                         None if err is None else f"{100 * err:.2f} %", b.get("status"),
                         ", ".join(f"{s.get('type')} @ {s.get('speed', float('nan')):.4g} m/s"
                                   for s in b.get("special_points", []))])
        parts.append(_table(rows, ("id", "family", "method", "H", "points", "exact orbits",
                                   "speed range", "balance vs exact theta_peak", "status",
                                   "special points")) if rows else "<p>No branches.</p>")
    elif name == "branches" and isinstance(sec, dict):
        parts.append(_scalars(sec))
    elif name == "simulations" and isinstance(sec, list):
        rows = [[s.get("speed"), s.get("theta0_over_delta"), s.get("response"),
                 s.get("frequency_hz"), s.get("theta_peak"), s.get("file")] for s in sec]
        parts.append(_table(rows, ("speed m/s", "theta0/delta", "response", "frequency Hz",
                                   "theta_peak rad", "file")))
    elif name == "map" and isinstance(sec, dict):
        labels = sec.get("response") or []
        speeds = sec.get("speeds") or []
        t0 = sec.get("theta0_over_delta") or []
        if labels and speeds:
            rows = [[s] + list(r) for s, r in zip(speeds, labels)]
            parts.append(_table(rows, ["speed m/s \\ theta0/delta"] + list(t0)))
        extra = {k: v for k, v in sec.items() if k not in ("response", "theta_peak", "speeds",
                                                         "theta0_over_delta")}
        if extra:
            parts.append(_scalars(extra))
    elif isinstance(sec, dict):
        parts.append(_scalars(sec))
    return "\n".join(parts)


def _lowest_speed(out_dir: Path) -> str:
    """The lowest LCO speed three ways (branches_summary.json), with its warning."""
    try:
        low = json.loads((out_dir / "branches_summary.json").read_text()).get("lowest_lco_speed")
    except (OSError, ValueError):
        return ""
    if not low:
        return ""
    rows = [[d.get("branch"), d.get("speed"), d.get("status"), d.get("active_bound"),
             d.get("continuation_fold"), d.get("relative_difference")] for d in low.get("per_branch", [])]
    tang = low.get("tang_rule") or {}
    out = ["<p>Lowest LCO speed: min U subject to the harmonic balance (IPOPT), per branch, "
           "against the continuation's fold; Tang's rule "
           f"{tang.get('speed', float('nan')):.6g} m/s at K_theta = {tang.get('stiffness', float('nan')):.4g} N m/rad</p>",
           _table(rows, ("branch", "IPOPT speed m/s", "status", "active bound", "continuation fold m/s",
                         "relative difference (to the fold; at a bound, to the lowest point)"))]
    for key in ("artefact_warning", "note"):
        if low.get(key):
            out.append(f"<p><b>{key.replace('_', ' ')}:</b> {html.escape(str(low[key]))}</p>")
    return "\n".join(out)


def _figures(out_dir: Path, names) -> str:
    return "\n".join(f'<figure><img src="{n}" alt="{n}"><figcaption>{n}</figcaption></figure>'
                     for n in names if (out_dir / n).exists())


def render(results: dict, case_dump: dict, out_dir: Path) -> str:
    """HTML text of the report for ``results`` (results.json) in ``out_dir``."""
    title = f"lco_continuation report: {html.escape(str(results.get('case')))}"
    body = [f"<h1>{title}</h1>"]
    order = ["modes", "aero", "rfa", "flutter", "branches", "simulations", "map"]
    present = [s for s in order if s in results]
    body.append("<p>Sections: " + ", ".join(f'<a href="#{s}">{TITLES[s]}</a>' for s in present)
                + "</p>")
    for s in present:
        body.append(f'<h2 id="{s}">{TITLES[s]}</h2>')
        body.append(_section_body(s, results[s]))
        if s == "branches":
            body.append(_lowest_speed(out_dir))
        figs = list(FIGURES.get(s, []))
        if s == "simulations" and isinstance(results[s], list):
            figs += sorted(p.name for p in out_dir.glob("sim_*.png"))
        body.append(_figures(out_dir, figs))
    body.append("<h2>Case</h2><pre>" + html.escape(json.dumps(case_dump, indent=1)) + "</pre>")
    body.append("<h2>Run</h2>" + _table([("lco_continuation", __version__),
                                         ("python", platform.python_version()),
                                         ("platform", platform.platform())] +
                                        _versions(), ("item", "version")))
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
             "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
             "padding:2px 6px;font-size:90%}figure{display:inline-block;margin:0.5em}"
             "img{max-width:520px}pre{background:#f4f4f4;padding:0.5em;font-size:80%}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>"
            f"<style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def _versions():
    rows = []
    for mod in ("numpy", "scipy", "casadi", "matplotlib"):
        try:
            m = __import__(mod)
            rows.append((mod, getattr(m, "__version__", "?")))
        except ImportError:
            rows.append((mod, "not installed"))
    return rows


def run(ctx):
    """Write report.html from results.json and the figures in the run directory."""
    # the stored file, not the in-memory sections: plain JSON values, exactly what was written
    results = ctx.out.read_json("results.json", default=None) or dict(ctx.results)
    text = render(results, ctx.case.model_dump(mode="json"), ctx.out.path)
    ctx.out.write_text("report.html", text)
    return None
