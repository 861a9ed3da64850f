"""The report's first screen: the case in one line, linear flutter, the lowest LCO
speed, the LCO families, warnings and unconverged solvers, time per stage. Elements
that carry a headline figure have an ``id`` (``flutter-speed``, ``lowest-lco-speed``,
...) and a ``data-value`` attribute with the results.json number, so that a reader (and
the tests) can match the page to results.json."""
from __future__ import annotations

from html import escape
from typing import Optional

from . import answers
from .html import box, swatch, table
from .units import number, quantity, span, spans

STAGE_TITLES = {"modes": "modes", "aero": "aerodynamics", "rfa": "rational approximation",
                "flutter": "linear flutter", "branches": "LCO branches",
                "simulate": "time responses", "map": "response map", "report": "report"}


def _value(id_: str, value, text: str) -> str:
    data = "" if value is None else f' data-value="{value!r}"'
    return f'<span id="{id_}"{data}>{escape(text)}</span>'


def flutter_card(results: dict) -> str:
    fa = answers.flutter_answer(results)
    if fa is None:
        return ""
    if fa["speed"] is None:
        body = f'<div class="big">{_value("flutter-speed", None, "no flutter")}</div>' \
               f'<div class="why">{escape(fa.get("reason") or "")}</div>'
    else:
        cc = fa.get("crosscheck") or {}
        body = (f'<div class="big">{_value("flutter-speed", fa["speed"], quantity(fa["speed"], "m/s"))}'
                f' at {_value("flutter-frequency", fa["frequency_hz"], quantity(fa["frequency_hz"], "Hz"))}</div>'
                f'<div class="why">{escape(fa["mechanism"])}. Method: {escape(str(fa["method"]))}.')
        if cc.get("speed") is not None:
            body += (f" Cross-check, {escape(str(cc.get('method')))}: "
                     f"{_value('flutter-crosscheck-speed', cc['speed'], quantity(cc['speed'], 'm/s'))} at "
                     f"{_value('flutter-crosscheck-frequency', cc['frequency_hz'], quantity(cc['frequency_hz'], 'Hz'))}.")
        body += "</div>"
    k = quantity(fa.get("stiffness"), "N m/rad")
    return (f'<div class="answer"><b>Linear flutter</b> (linear hinge, K_θ = {escape(k)})'
            f"{body}</div>")


def _others(low: dict) -> str:
    o = low.get("others") or {}
    items = []
    fold = o.get("continuation_fold")
    if fold:
        items.append(f"lowest fold found by continuation {quantity(fold['speed'], 'm/s')} (LCO {fold['branch']})")
    tang = o.get("tang_rule")
    if tang:
        items.append(f"Tang's rule (linear flutter over the effective stiffnesses, an estimate) "
                     f"{quantity(tang['speed'], 'm/s')} at K_θ = {quantity(tang['stiffness'], 'N m/rad')}")
    if o.get("describing_function_lowest") is not None:
        items.append(f"describing function (first harmonic only) {quantity(o['describing_function_lowest'], 'm/s')}")
    return ("Other estimates: " + "; ".join(items) + ".") if items else ""


def lowest_card(results: dict) -> str:
    low = results.get("lowest_lco_speed")
    if not isinstance(low, dict):
        return ""
    if low.get("speed") is None:
        big = _value("lowest-lco-speed", None, "no LCO")
    else:
        prefix = "" if low.get("determined") else "≤ "
        big = _value("lowest-lco-speed", low["speed"], prefix + quantity(low["speed"], "m/s"))
        big += f' <span style="font-size:60%">(LCO {escape(str(low.get("branch")))}, {escape(str(low.get("method")))})</span>'
    return (f'<div class="answer"><b>Lowest LCO speed</b><div class="big">{big}</div>'
            f'<div class="why">{escape(low.get("reason") or "")}.</div>'
            f'<div class="why">{escape(_others(low))}</div></div>')


def family_table(results: dict, freeplay_rad: float) -> str:
    rows = []
    for f in answers.families(results, freeplay_rad):
        label = swatch(answers.family_color(f["id"]), f"LCO {f['id']}")
        rows.append([label, span(*f["frequency_hz"], "Hz", 3) if f["frequency_hz"] else "–",
                     span(*f["speed"], "m/s"), spans(f["stable"], "m/s"),
                     spans(f["unstable"], "m/s"),
                     span(*f["theta_peak_over_delta"], "", 3) if f["theta_peak_over_delta"] else "–",
                     _harmonics(f), f"{f['exact_orbits']} of {f['points']}", _end(f["status"])])
    if not rows:
        return "<p>No LCO families.</p>"
    return ('<table id="families">' + table(rows, (
        "family", "frequency band", "speed range", "stable (Floquet)", "unstable (Floquet)",
        "θ_peak / δ", "H", "exact orbits", "ends"), raw=(0,))[len("<table>"):])


def _harmonics(f: dict) -> str:
    """The family's H, or what stands for it (exact orbits alone, the describing function)."""
    if f.get("harmonics") is not None:
        return str(f["harmonics"])
    return {"exact": "exact orbits", "describing_function": "DF"}.get(f.get("method"), "–")


def _end(status: str) -> str:
    """A branch's end, shortened to the reasons (the detail section has the full text)."""
    if not status or status == "completed":
        return "completed (amplitude limit or speed range)"
    text = status.replace("stopped: ", "")
    return text if len(text) < 120 else text[:117] + "…"


def stage_times(record: Optional[dict]) -> str:
    st = (record or {}).get("stages") or {}
    parts = []
    for s, e in st.items():
        t = e.get("seconds")
        if t is None:
            continue
        act = {"ran": "", "reused": " reused", "not_run": " earlier run"}.get(e.get("action"), "")
        parts.append(f"{STAGE_TITLES.get(s, s)} {number(t, 2)} s{act}")
    if not parts:
        return ""
    return f'<p class="why" id="stage-times">Time per stage: {escape("; ".join(parts))}.</p>'


def render(results: dict, case: dict, summary: Optional[dict], record: Optional[dict],
           freeplay_rad: float) -> str:
    """HTML of the first screen."""
    warn = answers.warnings(results, summary)
    unconv = answers.unconverged(results, summary)
    return "\n".join([
        f'<p class="case" id="case-line">{escape(answers.case_line(results, case))}</p>',
        '<div class="answers">' + flutter_card(results) + lowest_card(results) + "</div>",
        "<h3>LCO families</h3>" + family_table(results, freeplay_rad)
        if isinstance(results.get("branches"), list) else "",
        box("Warnings", warn), box("Solvers that did not converge", unconv),
        box("Points without an exact periodic orbit", answers.without_exact_orbits(results)),
        stage_times(record)])
