"""Case-file schema: unknown keys, types, ranges and key paths in messages."""
import pytest

from lco_continuation.cases import CaseError, parse_case


def _wing():
    return {"name": "w", "structure": {"planform": {"root_chord": 1.0, "tip_chord": 0.5,
                                                     "semi_span": 2.0}},
            "hinge": {"stiffness": 3000.0, "freeplay_deg": 0.125},
            "flight": {"mach": 0.7, "density": 1.23,
                       "speeds": {"start": 10.0, "stop": 250.0, "step": 10.0}}}


def test_valid_wing_defaults():
    c = parse_case(_wing())
    assert c.model == "wing" and c.structure.control_surface is None
    assert c.aero.reduced_frequencies[0] == 0.0
    assert list(c.flight.speeds.values())[-1] == pytest.approx(250.0)


@pytest.mark.parametrize("edit, path", [
    (lambda d: d.update(bogus=1), "bogus: unknown key"),
    (lambda d: d["hinge"].update(stiffness="abc"), "hinge.stiffness"),
    (lambda d: d["structure"].update(thickness=-0.1), "structure.thickness"),
    (lambda d: d["flight"].pop("density"), "flight.density: Field required"),
    (lambda d: d["flight"].update(mach=1.2), "flight.mach"),
    (lambda d: d["structure"].update(control_surface={"span_start": 0.8, "span_end": 0.5}),
     "structure.control_surface"),
    (lambda d: d.update(simulate=[{"speed": 100.0, "duration": 1.0}]), "simulate.0.theta0_over_delta"),
    (lambda d: d.update(aero={"richardson": {"refinement": 1}}), "aero.richardson.refinement"),
    (lambda d: d.update(aero={"richardson": {"order": 0}}), "aero.richardson.order"),
    (lambda d: d.update(rfa={"max_lag_root": 0.0}), "rfa.max_lag_root"),
])
def test_errors_name_the_key_path(edit, path):
    d = _wing()
    edit(d)
    with pytest.raises(CaseError) as e:
        parse_case(d)
    assert path in str(e.value)


def test_rfa_max_lag_root_reaches_the_fit():
    from lco_continuation.stages.options import rfa_options
    assert rfa_options(parse_case(_wing()).rfa).max_lag_root == 10.0
    d = _wing()
    d["rfa"] = {"max_lag_root": 1.7}
    assert rfa_options(parse_case(d).rfa).max_lag_root == 1.7


def test_yaml12_floats_and_no_infinity(tmp_path):
    """``72e9`` is a number in a case file (YAML 1.1 would read it as text); .inf is refused."""
    from lco_continuation.cases import load_case
    text = ("name: w\nstructure:\n  material: {youngs_modulus: 72e9}\n"
            "  planform: {root_chord: 1.0, tip_chord: 5e-1, semi_span: 2}\n"
            "flight: {mach: 0.7, density: 1.23, speeds: {start: 10, stop: 250, step: 10}}\n")
    p = tmp_path / "c.yaml"
    p.write_text(text)
    c = load_case(p)
    assert c.structure.material.youngs_modulus == 72e9
    assert c.structure.planform.tip_chord == 0.5
    p.write_text(text.replace("density: 1.23", "density: .inf"))
    with pytest.raises(CaseError, match="flight.density"):
        load_case(p)


def test_case_reference_is_up_to_date():
    """docs/case_reference.md is generated from the schema (scripts/make_case_reference.py)."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, str(root / "scripts" / "make_case_reference.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr + "\nrun: python scripts/make_case_reference.py"


def test_richardson_is_for_wing_cases_only():
    """aero.richardson refines the wing's box grid: the typical section has none, a
    NASTRAN deck's boxes are its own."""
    with pytest.raises(CaseError, match="aero.richardson: for wing cases only"):
        parse_case({"name": "s", "model": "typical_section", "hinge": {"stiffness": 1.0},
                    "flight": {"mach": 0.0, "density": 1.2, "speeds": {"start": 5.0, "stop": 20.0, "step": 5.0}},
                    "aero": {"method": "theodorsen", "richardson": {}}})
