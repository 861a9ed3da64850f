"""The closing lines of ``lco run``: the headline answers (as the report's first
screen: reporting.answers) and, last, where the report is."""
from __future__ import annotations

from pathlib import Path
from typing import List

from . import answers
from .units import quantity, span


def _flutter_line(results: dict) -> str:
    fa = answers.flutter_answer(results)
    if fa is None:
        return ""
    head = f"linear flutter (K_theta = {quantity(fa['stiffness'], 'N m/rad')}): "
    if fa["speed"] is None:
        return head + (fa.get("reason") or "none in the speed range")
    line = head + f"{quantity(fa['speed'], 'm/s')} at {quantity(fa['frequency_hz'], 'Hz')} ({fa['method']})"
    cc = fa.get("crosscheck") or {}
    if cc.get("speed") is not None:
        line += f"; {cc['method']} {quantity(cc['speed'], 'm/s')} at {quantity(cc['frequency_hz'], 'Hz')}"
    return line


def _lowest_line(results: dict) -> str:
    low = results.get("lowest_lco_speed")
    if not isinstance(low, dict):
        return ""
    if low.get("speed") is None:
        return f"lowest LCO speed: none ({low.get('reason')})"
    bound = "" if low.get("determined") else "at most "
    what = "a fold" if low.get("determined") else f"a bound: {str(low.get('kind')).replace('_', ' ')}"
    return (f"lowest LCO speed: {bound}{quantity(low['speed'], 'm/s')} "
            f"(LCO {low.get('branch')}, {low.get('method')}; {what})")


def _families_line(results: dict, freeplay_rad: float) -> str:
    fams = answers.families(results, freeplay_rad) if isinstance(results.get("branches"), list) else []
    if not fams:
        return ""
    return f"LCO families: {len(fams)}: " + ", ".join(
        f"LCO {f['id']} {span(*f['frequency_hz'], 'Hz', 3)}" for f in fams if f["frequency_hz"])


def closing_lines(results: dict, out_dir, freeplay_rad: float) -> List[str]:
    """The lines ``lco run`` ends with; the last one names report.html (or says the
    run wrote none)."""
    lines = [x.replace("\u00a0", " ") for x in
             (_flutter_line(results), _lowest_line(results), _families_line(results, freeplay_rad)) if x]
    report = Path(out_dir).resolve() / "report.html"
    lines.append(f"report: {report}" if report.exists() else
                 f"report: none in {Path(out_dir).resolve()} (lco run ... --only report writes it)")
    return lines
