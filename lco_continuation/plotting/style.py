"""One source of names, numbering and colours for every figure and the report's tables:
LCO families are "LCO <id>" (the results.json branch id, from 1) with their frequency
band, each in its own colour; structural modes are "mode <n>" (from 1) with their
character, each in its own colour. No matplotlib needed to import this module."""
from __future__ import annotations

import re
from typing import Optional, Sequence

#: LCO family colours (tab10 without grey and olive), by family id 1, 2, ...
FAMILY_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                 "#e377c2", "#17becf", "#bcbd22")

#: structural mode colours, by mode number 1, 2, ... (a different palette from the
#: families': Dark2 then Set1)
MODE_COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
               "#a6761d", "#666666", "#e41a1c", "#377eb8", "#4daf4a", "#984ea3")


def family_color(family_id: int) -> str:
    return FAMILY_COLORS[(int(family_id) - 1) % len(FAMILY_COLORS)]


def family_label(family_id: int, freq_lo: Optional[float] = None,
                 freq_hi: Optional[float] = None) -> str:
    """``"LCO 2 (16.1–17.4 Hz)"``: the family's number and frequency band."""
    if freq_lo is None or freq_hi is None:
        return f"LCO {family_id}"
    lo, hi = _three_digits(freq_lo), _three_digits(freq_hi)
    band = lo if lo == hi else f"{lo}–{hi}"
    return f"LCO {family_id} ({band}\u00a0Hz)"


def _three_digits(v: float) -> str:
    import math
    return f"{v:.{max(0, 2 - int(math.floor(math.log10(abs(v)))))}f}" if v else "0"


def mode_color(number: int) -> str:
    return MODE_COLORS[(int(number) - 1) % len(MODE_COLORS)]


def mode_label(number: int, names: Sequence[str] = ()) -> str:
    """``"mode 2 (first torsion)"`` for the 1-based mode ``number``."""
    name = names[number - 1] if 0 < number <= len(names) and names[number - 1] else ""
    return f"mode {number} ({name})" if name else f"mode {number}"


def mode_number(label: str) -> Optional[int]:
    """The mode number of a root-locus branch label ``"mode 3"`` (None for lags)."""
    m = re.match(r"mode (\d+)", label or "")
    return int(m.group(1)) if m else None
