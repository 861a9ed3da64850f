"""Numbers as an engineer reads them: a sensible count of significant digits and the
unit, e.g. ``quantity(275.709, "m/s")`` -> ``"275.7 m/s"``."""
from __future__ import annotations

import math
from typing import Optional, Sequence


def number(value, digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits (no exponent between 1e-4 and 1e6);
    ``"–"`` for None."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "–"
    if v == 0:
        return "0"
    if 1e-4 <= abs(v) < 1e6:
        decimals = max(0, digits - 1 - int(math.floor(math.log10(abs(v)))))
        return f"{v:.{decimals}f}"
    return f"{v:.{digits - 1}e}"


def quantity(value, unit: str, digits: int = 4) -> str:
    """``value`` with its ``unit`` (a non-breaking space between), ``"–"`` for None."""
    if value is None:
        return "–"
    if unit == "%":
        return f"{number(value, digits)} %"
    return f"{number(value, digits)}\u00a0{unit}" if unit else number(value, digits)


def percent(fraction, digits: int = 3) -> str:
    """A fraction as a percentage: 0.01382 -> ``"1.38 %"``."""
    return "–" if fraction is None else f"{number(100.0 * float(fraction), digits)} %"


def span(lo, hi, unit: str, digits: int = 4) -> str:
    """A range ``"lo–hi unit"`` (a single value where lo equals hi to ``digits``)."""
    if lo is None or hi is None:
        return "–"
    a, b = number(lo, digits), number(hi, digits)
    text = a if a == b else f"{a}–{b}"
    return f"{text}\u00a0{unit}" if unit else text


def spans(ranges: Sequence[Sequence[float]], unit: str, digits: int = 4,
          empty: Optional[str] = "none") -> str:
    """Several ranges, comma separated (``empty`` where there are none)."""
    if not ranges:
        return empty
    return ", ".join(span(a, b, "", digits) for a, b in ranges) + f"\u00a0{unit}"
