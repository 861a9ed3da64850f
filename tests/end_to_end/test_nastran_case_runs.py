"""The hand-written deck cases/nastran/plate_flap.bdf (cantilever plate, hinged flap,
CELAS2 actuator) imports and runs the whole ``lco run`` through the command line:
modes, aero, rfa, flutter, branches with the free-play hinge, simulate, map, report; the
report shows the imported planform and boxes. A run test (what it checks is that the
chain completes on an imported model and what it records), on cases/nastran_plate_flap.yaml
with fewer speeds, points and samples so that it takes about a minute."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "nastran_plate_flap.yaml"


@pytest.mark.slow
def test_plate_flap_deck_runs_end_to_end(tmp_path):
    spec = yaml.safe_load(CASE.read_text())
    spec["nastran"]["deck"] = str(ROOT / "cases" / "nastran" / "plate_flap.bdf")
    spec["flight"]["speeds"] = {"start": 10.0, "stop": 70.0, "step": 5.0}
    spec["branches"] = {"max_points": 60, "harmonics": 9}
    spec["simulate"] = [{"speed": 30.0, "theta0_over_delta": 2.0, "duration": 0.3}]
    spec["map"] = {"speeds": {"start": 20.0, "stop": 40.0, "step": 20.0},
                   "theta0_over_delta": [1.0, 3.0], "duration": 0.3}
    spec["rfa"] = {"n_lags": 4, "optimize_lags": False}
    case = tmp_path / "plate_flap.yaml"
    case.write_text(yaml.safe_dump(spec))
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "lco_continuation", "run", str(case), "--out",
                        str(out), "--quiet"], capture_output=True, text=True, timeout=1200,
                       env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert p.returncode == 0, p.stderr
    res = json.loads((out / "results.json").read_text())
    modes = res["modes"]
    assert modes["hinge_element"] == 9001 and modes["n_grids"] == 89
    assert modes["deck"].endswith("plate_flap.bdf")
    # the flap's fictitious-mass basis: 8 modes, the first bending near 6.8 Hz
    assert len(modes["frequencies_hz"]) == 8 and 6.0 < modes["frequencies_hz"][0] < 7.5
    assert res["aero"]["n_panels"] == 96 and res["aero"]["n_control_surface_panels"] == 12
    assert res["flutter"]["speed"] is not None
    assert res["branches"], "no LCO branch of the free-play hinge"
    assert all(b["points"] for b in res["branches"])
    assert res["simulations"][0]["response"] is not None
    assert len(res["map"]["response"]) == 2
    html = (out / "report.html").read_text()
    assert "nastran_model.png" in html and "NASTRAN deck" in html
    assert (out / "nastran_model.png").stat().st_size > 10_000
