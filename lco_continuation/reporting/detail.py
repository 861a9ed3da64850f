"""The report's detail sections, one function per results.json section: formatted
tables (units, sensible digits) and the stage's figures with captions."""
from __future__ import annotations

from collections import Counter
from html import escape
from pathlib import Path
from typing import Optional

from . import answers
from .html import figure, key_value, swatch, table
from .units import number, percent, quantity, span, spans


#: the results' methods of LCO branches (the others: describing-function families)
LCO_METHODS = ("harmonic_balance", "exact")


RESPONSE_MEANING = {
    "decay": "the motion dies out",
    "lco": "a limit-cycle oscillation: sustained, repeating after one period at constant amplitude",
    "periodic": "sustained and repeating, but only after several maxima (harmonics or a subharmonic)",
    "aperiodic": "sustained, never repeating (quasi-periodic or chaotic)",
    "divergent": "the amplitude grows without bound (flutter of the linear system)"}


def modes(results: dict, out: Path) -> str:
    m = results["modes"]
    f, fd = m.get("frequencies_hz") or [], m.get("direct_frequencies_hz") or []
    err = m.get("fm_error_percent") or []
    rows = [[answers.mode_name(results, i + 1), quantity(v, "Hz"),
             quantity(fd[i], "Hz") if i < len(fd) else "–",
             f"{number(err[i], 2)} %" if i < len(err) else "–"] for i, v in enumerate(f)]
    text = [f"<p>{m.get('n_modes', len(f))} modes at the case's hinge stiffness "
            f"{escape(quantity(m.get('hinge_stiffness'), 'N m/rad'))}"
            + (f"; finite-element model of {m['ndof']} DOFs" if m.get("ndof") else "") + ".</p>",
            table(rows, ("mode", "frequency (modal basis)", "frequency (full model)",
                         "basis error"), numeric=(1, 2, 3))]
    if m.get("note"):
        text.append(f"<p>{escape(m['note'])}</p>")
    if m.get("deck"):
        units = m.get("units") or {}
        text.append(key_value([
            ("NASTRAN deck", m["deck"]),
            ("files read", ", ".join(str(f).rsplit("/", 1)[-1] for f in m.get("deck_files") or [])),
            ("grids, DOFs after constraints", f"{m.get('n_grids')}, {m.get('ndof')}"),
            ("deck units", f"length {units.get('length_m')} m, force {units.get('force_n')} N"),
            ("hinge element", m.get("hinge_element") if m.get("hinge_element") is not None else "–")]))
        text.append(figure(out / "nastran_model.png", "The imported model: the deck's "
                           "structural elements and grids (left) and its aerodynamic boxes, "
                           "the control surface's in orange (right)."))
    text.append(figure(out / "modes_shapes.png", "Mode shapes of the modal basis."))
    text.append(figure(out / "modes_vs_stiffness.png", "Mode frequencies against hinge stiffness."))
    return "\n".join(text)


def aero(results: dict, out: Path) -> str:
    a = results["aero"]
    k = a.get("k") or a.get("reduced_frequencies") or []
    rows = [("method", a.get("method"))] + ([("panels", a["n_panels"])] if a.get("n_panels") else []) + [
            ("Mach number", number(a.get("mach"), 3)),
            ("reference semi-chord b_ref", quantity(a.get("b_ref"), "m")),
            ("reduced frequencies k", f"{len(k)}, {number(min(k), 3)} to {number(max(k), 3)}" if k else "–")]
    rich = a.get("richardson")
    if rich:
        rows.append(("Richardson extrapolation",
                     f"from the case's {rich['case_grid_boxes']} boxes and {rich['fine_grid_boxes']} nested "
                     f"boxes (refinement {rich['refinement']}, order {number(rich['order'], 3)}), up to "
                     f"k = {number(rich['extrapolated_up_to_k'], 3)}; largest element change from the fine "
                     f"grid {percent(rich['largest_change_fine_to_extrapolated'])}"))
    if a.get("note"):
        rows.append(("note", a["note"]))
    return "\n".join([key_value(rows),
                      figure(out / "aero_grid.png", "Aerodynamic box grid (with the Richardson "
                             "extrapolation, the fine grid)." if rich else "Aerodynamic box grid."),
                      figure(out / "aero_gaf.png", "Generalized aerodynamic forces Q(ik). Indices "
                             "are the coordinates ξ of the fictitious-mass basis (its modes at "
                             "K_θ = 0 with the fictitious mass), numbered from 1; the structural "
                             "modes at the case's stiffness are the 'mode n' of the other figures.")])


def rfa(results: dict, out: Path) -> str:
    r = results["rfa"]
    rows = [("method", str(r.get("method", "")).replace("_", " ")), ("lag states", r.get("n_lags")),
            ("largest normalized error", percent(r.get("max_normalized_error"))),
            ("rms normalized error", percent(r.get("rms_normalized_error"))),
            ("lag roots (dimensionless)", ", ".join(number(v, 3) for v in r.get("lag_roots") or [])),
            ("reduced-frequency range fitted", span(*(r.get("k_range") or [None, None]), "")),
            ("final refit within tolerance", "yes" if r.get("converged") else "no"),
            ("solver record", r.get("message", ""))]
    return "\n".join([key_value(rows), figure(out / "rfa_fit.png",
                      "Rational approximation against the tabulated Q(ik): the worst-fitted "
                      "elements (indices from 1, as in the aerodynamics figure).")])


def _sweep_table(sweep: list) -> str:
    step = max(1, len(sweep) // 12)
    rows = [[quantity(r.get("stiffness"), "N m/rad", 3), quantity(r.get("speed"), "m/s"),
             quantity(r.get("frequency_hz"), "Hz"), r.get("mode") or ""] for r in sweep[::step]]
    return (f"<p>Hinge-stiffness sweep: {len(sweep)} stiffnesses, every {step}th shown.</p>"
            + table(rows, ("K_θ", "flutter speed", "frequency", "mode"), numeric=(0, 1, 2)))


def flutter(results: dict, out: Path) -> str:
    fl = results["flutter"]
    cc = fl.get("crosscheck") if isinstance(fl.get("crosscheck"), dict) else {}
    rows = [[fl.get("method"), quantity(fl.get("speed"), "m/s"), quantity(fl.get("frequency_hz"), "Hz"),
             fl.get("mode") or ""]]
    if cc:
        rows.append([cc.get("method"), quantity(cc.get("speed"), "m/s"),
                     quantity(cc.get("frequency_hz"), "Hz"), cc.get("mode") or ""])
    parts = [table(rows, ("method", "speed", "frequency", "flutter mode"), numeric=(1, 2)),
             f"<p>Unstable speeds of the linear model: {escape(spans(fl.get('unstable_windows') or [], 'm/s'))}."]
    invalid = (fl.get("validity") or {}).get("invalid_speeds") or []
    if invalid:
        parts[-1] += (f" Unstable where the tabulated aerodynamics (p-k) is not (the model "
                      f"is not valid there): {escape(spans(invalid, 'm/s'))}.")
    parts[-1] += "</p>"
    if fl.get("hinge_sweep"):
        parts.append(_sweep_table(fl["hinge_sweep"]))
    cap = _physical_caption(results)
    parts += [figure(out / "flutter_root_locus.png", "Root locus at the case's hinge stiffness." + cap),
              figure(out / "flutter_vg.png", "V-g and V-f diagrams (lines: root locus; circles: p-k)." + cap),
              figure(out / "flutter_hinge_sweep.png", "Lowest flutter speed against hinge stiffness.")]
    return "\n".join(parts)


def _physical_caption(results: dict) -> str:
    spoiled = (results.get("modes") or {}).get("fm_spoiled_mode")
    if spoiled is None:
        return ""
    return (f" Mode {spoiled}, spoiled by the fictitious mass (not physical), is left out of the "
            "frequency axes.")


def _special_points(sps: list) -> str:
    """``fold at 141.4 m/s; Neimark-Sacker at 141.6 m/s (3 points)`` (repeats counted)."""
    count = Counter((s.get("type", ""), number(s.get("speed"), 4)) for s in sps)
    return "; ".join(f"{t.replace('_', '-')} at {v} m/s" + (f" ({n} points)" if n > 1 else "")
                     for (t, v), n in count.items()) or "–"


def branches(results: dict, out: Path, summary: Optional[dict]) -> str:
    rows = []
    for b in results["branches"]:
        pts = b.get("points") or []
        s = [p["speed"] for p in pts]
        err = b.get("hb_theta_peak_error")
        name = swatch(answers.family_color(b["id"]), f"LCO {b['id']}") \
            if b.get("method") in LCO_METHODS else escape(f"DF {b['id']}")
        H = b.get("harmonics")
        rows.append([name, escape(str(b.get("method", "")).replace("_", " ")), escape("–" if H is None else str(H)),
                     len(pts), sum(1 for p in pts if p.get("exact_orbit")),
                     escape(span(min(s), max(s), "m/s") if s else "–"),
                     escape(percent(err) if err is not None else "–"),
                     escape(_special_points(b.get("special_points") or [])),
                     escape(str(b.get("status", "")))])
    parts = [table(rows, ("branch", "method", "H", "points", "exact orbits", "speed range",
                          "balance vs exact θ_peak", "special points", "status"),
                   numeric=(3, 4), raw=tuple(range(9))) if rows else "<p>No branches.</p>",
             _seeds(summary), _lowest_per_branch(summary)]
    parts.append(figure(out / "branches_amplitude.png",
                        "LCO amplitude θ_peak / δ against speed; colour: family (as in the tables), "
                        "solid: stable, dashed: unstable (Floquet)."))
    parts.append(figure(out / "branches_frequency.png", "LCO frequency against speed."))
    return "\n".join(parts)


def _seeds(summary: Optional[dict]) -> str:
    """The case's ``branches.seeds``: each time response and what became of it (the
    branch it seeded, the branch its orbit lies on, or why it seeded none)."""
    recs = (summary or {}).get("seeds") or []
    rows = [[quantity(r.get("speed"), "m/s"), number(r.get("theta0_over_delta"), 3),
             quantity(r.get("duration"), "s"),
             f"LCO {r['branch']}" if r.get("branch") is not None else "none",
             str(r.get("outcome", ""))] for r in recs]
    if not rows:
        return ""
    return ("<h3>Branches seeded by time responses</h3><p>The flap released from θ0 at the "
            "speed; the orbit its response settles on, solved by shooting, seeds a branch unless "
            "it lies on one traced before.</p>"
            + table(rows, ("speed", "θ0 / δ", "duration", "branch", "outcome"), numeric=(0, 1, 2)))


def _lowest_per_branch(summary: Optional[dict]) -> str:
    """Per family its lowest speed: IPOPT's minimum on a harmonic-balance branch, the
    lowest exact orbit or fold on a branch of exact orbits, against the continuation's
    fold."""
    low = (summary or {}).get("lowest_lco_speed") or {}
    per = low.get("per_branch") or []
    if not per:
        return ""
    exact = all(d.get("method") == "exact" for d in per)
    rows = [[f"LCO {d.get('branch')}", quantity(d.get("speed"), "m/s"),
             "exact orbits" if d.get("method") == "exact" else f"IPOPT {d.get('status', '')}".strip(),
             str(d.get("active_bound") or "none").replace("_", " "),
             quantity(d.get("continuation_fold"), "m/s"),
             "–" if d.get("relative_difference") is None else f"{d['relative_difference']:.1e}"]
            for d in per]
    text = ("The lowest exact orbit or located fold of each branch of exact orbits (branches.method: "
            "exact), against its lowest located fold." if exact else
            "Minimum speed subject to the harmonic-balance equations (IPOPT), against the continuation's fold.")
    return ("<h3>Lowest speed per family</h3><p>" + text + "</p>"
            + table(rows, ("family", "lowest speed", "method", "bound active",
                           "continuation fold", "relative difference"), numeric=(1, 4, 5)))


def _family_ids(results: dict) -> dict:
    """An LCO branch's ``family`` text -> "LCO <id>"."""
    br = results.get("branches") if isinstance(results.get("branches"), list) else []
    return {b.get("family"): f"LCO {b['id']}" for b in br if b.get("method") in LCO_METHODS}


def simulations(results: dict, out: Path) -> str:
    rows, figs = [], []
    names = _family_ids(results)
    for i, s in enumerate(results["simulations"]):
        fam = names.get(s.get("family"), s.get("family")) if s.get("family") else "–"
        rows.append([quantity(s.get("speed"), "m/s"), number(s.get("theta0_over_delta"), 3),
                     s.get("response") or s.get("status", ""), quantity(s.get("frequency_hz"), "Hz"),
                     number(s.get("theta_peak_over_delta"), 3), fam])
        if s.get("plot"):
            figs.append(figure(out / s["plot"], f"Time response at {quantity(s.get('speed'), 'm/s')}, "
                               f"θ0/δ = {number(s.get('theta0_over_delta'), 3)}: {s.get('response')}."))
    return "\n".join([table(rows, ("speed", "θ0 / δ", "response", "frequency", "θ_peak / δ",
                                   "matching branch"), numeric=(0, 1, 3, 4)), _meanings()] + figs)


def _meanings() -> str:
    return "<p>Responses: " + "; ".join(f"<b>{k}</b>: {escape(v)}" for k, v in RESPONSE_MEANING.items()) + ".</p>"


def response_map(results: dict, out: Path) -> str:
    m = results["map"]
    counts = m.get("counts") or {}
    text = ", ".join(f"{k} {v}" for k, v in counts.items()) if isinstance(counts, dict) else ""
    sp = m.get("speeds") or []
    intro = (f"<p>{len(sp)} speeds ({escape(span(min(sp), max(sp), 'm/s'))}) × "
             f"{len(m.get('theta0_over_delta') or [])} initial flap angles θ0/δ "
             f"({escape(', '.join(number(v, 3) for v in m.get('theta0_over_delta') or []))})"
             + (f"; responses: {escape(text)}" if text else "") + ".</p>") if sp else ""
    return "\n".join([intro, _meanings(), figure(out / "map.png",
                      "Response map: each cell one time response; colour: response type (LCOs by family).")])
