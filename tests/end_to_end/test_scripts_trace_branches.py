"""scripts/trace_branches.py (custom branch studies) on the typical section: it writes the
branches JSON and the two bifurcation diagrams, and its branches are those of the
library call with the same settings (the script adds no numerics of its own)."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from lco_continuation.cases import load_case
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.hb.families import trace_branches
from lco_continuation.api import typical_section_model
from lco_continuation.hb import DEFAULT_HARMONICS
import pytest

#: the slow tier (`-m "not slow"` leaves it out): runs scripts/trace_branches.py end to end
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "conner1997_typical_section.yaml"


def test_trace_branches_script(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "trace_branches.py"), str(CASE),
                        "--out", str(tmp_path), "--max-points", "60"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    out = json.loads((tmp_path / "trace_branches.json").read_text())
    for name in ("trace_amplitude.png", "trace_frequency.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    case = load_case(CASE)
    brs, _ = trace_branches(typical_section_model(case), case.hinge_law(), case.flight.speeds.values(),
                            TraceOptions(harmonics=DEFAULT_HARMONICS, max_points=60,
                                         amplitude_max=case.branches.amplitude_max))
    assert len(out["branches"]) == len(brs) >= 2
    for got, ref in zip(out["branches"], brs):
        assert got["family"] == ref.family
        pk = np.array([p["theta_peak"] for p in got["points"]])
        np.testing.assert_allclose(pk, ref.theta_peak, rtol=1e-12)
