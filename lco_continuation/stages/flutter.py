"""Stage ``flutter``: linear flutter of model.npz at the case's hinge stiffness (root
locus of the state-space model, p-k on the tabulated Q as the cross-check, every
eigenvalue of the model against p-k at every speed as the model's validity check,
flutter.validity) and the hinge-stiffness sweep (``flutter.hinge_sweep``); figures flutter_root_locus.png,
flutter_vg.png, flutter_hinge_sweep.png."""
from __future__ import annotations

import time

from ..flutter import flutter_analysis, log_stiffnesses
from ..flutter.validity import table_limits, window_text


def run(ctx) -> dict:
    case = ctx.case
    model = ctx.model()
    K = case.hinge.stiffness if case.hinge is not None else 0.0
    speeds = case.flight.speeds.values()
    sw = case.flutter.hinge_sweep
    Ks = log_stiffnesses(sw.start, sw.stop, sw.count) if case.hinge is not None else None
    t0 = time.perf_counter()
    res = flutter_analysis(model, K, speeds, sweep_stiffnesses=Ks,
                           tol=case.flutter.speed_tolerance, progress=ctx.progress, note=ctx.note)
    elapsed = time.perf_counter() - t0
    names, hidden = _mode_names(ctx.results.get("modes"))
    ctx.out.savefig("flutter_root_locus.png", res.plot(names, hidden))
    ctx.out.savefig("flutter_vg.png", res.plot_vg(names, hidden))
    if res.sweep is not None:
        ctx.out.savefig("flutter_hinge_sweep.png", res.plot_sweep())
    out = res.section()
    if res.speed is None:
        ctx.log(f"[flutter] {out['reason']} ({elapsed:.1f} s)")
    else:
        cc = out["crosscheck"] or {}
        pk = (f"p-k: {cc['speed']:.3f} m/s, {cc['frequency_hz']:.3f} Hz"
              if cc.get("speed") is not None else f"p-k: {cc.get('reason') or 'no crossing'}")
        ctx.log(f"[flutter] {res.speed:.3f} m/s, {res.frequency_hz:.3f} Hz ({res.flutter.mode}); "
                f"{pk} ({elapsed:.1f} s)")
    _log_validity(ctx, out.get("validity"))
    return out


def _log_validity(ctx, validity) -> None:
    """One line per window where the model and the table disagree (a warning where the
    model is unstable and the table is not), or that they agree."""
    if validity is None:
        return
    resolved_k, spoiled = table_limits(ctx.results)
    for w in validity["windows"]:
        warn = "warning: " if w["kind"] != "unstable_on_table_only" else ""
        ctx.log(f"[flutter] {warn}{window_text(w, resolved_k, spoiled)}")
    rfa = ctx.case.rfa
    if validity["invalid_speeds"] and rfa.method == "minimum_state" and rfa.max_lag_root > 2.0:
        ctx.log(f"[flutter] where the model alone is unstable, its rational approximation extrapolates "
                f"above the fitted reduced frequencies: rfa.max_lag_root about 1.7 (the case: "
                f"{rfa.max_lag_root:g}) keeps the lag roots near the table's end (docs/linear.md)")
    if not validity["windows"]:
        ctx.log(f"[flutter] validity: the state-space model's eigenvalues agree in stability with "
                f"p-k on the table at every speed ({validity['pairs_compared']} pairs)")


def _mode_names(modes) -> tuple:
    """(mode names in order, mode numbers to leave out of the figures: the one spoiled
    by the fictitious mass) from the modes section."""
    modes = modes if isinstance(modes, dict) else {}
    names = tuple(c.get("label", "") if isinstance(c, dict) else str(c)
                  for c in modes.get("mode_characters") or [])
    spoiled = modes.get("fm_spoiled_mode")
    return names, (() if spoiled is None else (int(spoiled),))
