"""The reference wing (cases/bae2004_wing_freeplay.yaml: the study's plate wing, planform
fitted to every linear figure of the study on the case's aerodynamics) through the whole linear chain: doublet-lattice GAFs at M 0.7,
minimum-state RFA, state-space root locus, p-k on the table, and the flutter determinant
with the doublet-lattice AIC evaluated at the exact reduced frequency (independent of
both the table interpolation and the RFA).

Verified: the RFA (at most 2 % normalized error in every element with the default 12
dissipative lags, exact at k = 0), the model's validity at every speed of every wing
case (every eigenvalue of the state space against p-k on the tabulated GAF of the same
mode, flutter.validity: no speed where the model is unstable and the table is not, while
the 8-lag free fit of the same table has such a window), the agreement of methods (root locus and p-k within 1 % in speed and
frequency; state space and tabulated Q give the same flutter within 1 %) and the
published flutter point (the study's Table 2,
196.9 m/s and 79.6 Hz at K = 1000 N m/rad, within 3 % and 2 %: the planform was fitted
to it with the study's other linear figures by scripts/fit_reference_wing.py with p-k
on the tabulated GAF, so this checks the root locus of the RFA state space, which the
fit did not use), and the two minima of flutter speed against hinge stiffness of the
study's Fig. 5 (about 30 m/s, 20 Hz near K = 20 N m/rad; about 125 m/s, 60 Hz near
300 N m/rad), speed and frequency within 10 % but the first minimum's frequency, which
the planform family cannot reach (a strict xfail; docs/structure.md)."""

import numpy as np
import pytest
from scipy.optimize import fsolve

from lco_continuation.flutter import flutter_analysis
from lco_continuation.model import AeroelasticModel

#: the slow tier (`-m "not slow"` leaves it out): the reference wing's linear chain (modes, aero, rfa: about 20 s)
pytestmark = pytest.mark.slow

SPEEDS = np.arange(10.0, 400.1, 5.0)


@pytest.fixture(scope="module")
def wing(reference_wing_rfa):
    case, out, res = reference_wing_rfa
    return case, out, res, AeroelasticModel.from_npz(out / "model.npz")


def test_rfa_accuracy_on_the_reference_wing(wing):
    """RFA accuracy: with the default rfa section (minimum-state, 12 lags, symmetric part
    of P2 negative semidefinite, IPOPT roots, Lawson balancing) every element's
    normalized error is <= 2 % over the fitted k range (the flutter range, k <= 1.4),
    and Q~(0) = Q(0)."""
    case, out, res, model = wing
    r = res["rfa"]
    assert r["method"] == "minimum_state" and r["n_lags"] <= 12
    # negative semidefinite to rounding (the parameterization's -L L^T)
    assert r["P2_symmetric_max_eigenvalue"] <= 1e-12 * np.abs(model.P2).max() and r["k_range"] == [0.0, 1.4]
    assert r["max_normalized_error"] <= 0.02
    assert np.allclose(model.rfa_Q(0.0)[0], model.Q[0], rtol=0, atol=1e-13 * np.abs(model.Q).max())


@pytest.fixture(scope="module")
def flutter_1000(wing):
    return flutter_analysis(wing[3], 1000.0, SPEEDS, tol=1e-3)


def test_root_locus_and_pk_agree_on_the_wing(flutter_1000):
    """Agreement of methods at the study's Table 2 stiffness K = 1000 N m/rad:
    root locus (RFA) and p-k (tabulated Q) within 1 % in speed and frequency."""
    f, c = flutter_1000.flutter, flutter_1000.crosscheck
    assert f is not None and c is not None
    assert c.speed == pytest.approx(f.speed, rel=0.01)
    assert c.frequency_hz == pytest.approx(f.frequency_hz, rel=0.01)


def test_table2_flutter_speed_and_frequency(flutter_1000):
    """Published data: Bae, Inman & Lee (2004) Table 2, root locus (FM):
    196.9 m/s, 79.6 Hz at K_theta = 1000 N m/rad, M 0.7, rho 1.23; tolerances 3 % in
    speed and 2 % in frequency (the root locus of the model). The flutter mode is the
    first torsion-second bending type (not the ~30 Hz bending-torsion one)."""
    f = flutter_1000.flutter
    assert f.speed == pytest.approx(196.9, rel=0.03)
    assert f.frequency_hz == pytest.approx(79.6, rel=0.02)


def test_state_space_matches_exact_doublet_lattice_flutter(wing, flutter_1000):
    """The flutter determinant det(-w^2 GM + i w GC + GK - q Q_DLM(ik)) = 0 solved with
    the doublet-lattice AIC computed at the exact k (no table, no RFA; with the case's
    aero.richardson, the GAF of its grid and of the nested one extrapolated at that k)
    gives the root locus's flutter within 1 % in speed and frequency."""
    from lco_continuation.aero import aic_table, grid_for_case, refined_grid_for_case
    from lco_continuation.aero.gaf import gaf, motion_from_structure
    from lco_continuation.aero.richardson import extrapolated
    from lco_continuation.structure import build_structure
    case, out, res, m = wing
    a, rich = case.aero, case.aero.richardson
    grids = [grid_for_case(case)] + ([] if rich is None else [refined_grid_for_case(case, rich.refinement)])
    structure, modes = build_structure(case.structure), np.load(out / "structure.npz")["modes"]
    motions = [motion_from_structure(structure, g, modes) for g in grids]
    cache = {}

    def gaf_on(grid, motion, k):
        tab = aic_table(grid.corners, case.flight.mach, np.array([0.0, k]), m.b_ref,
                        method=a.method, integration=a.integration,
                        symmetry=a.symmetry, near_field_strips=a.near_field_strips)
        return gaf(tab, motion, grid.areas).Q[1:]

    def Q(k):
        if k not in cache:
            tables = [gaf_on(g, mo, k) for g, mo in zip(grids, motions)]
            cache[k] = (tables[0] if rich is None else
                        extrapolated(tables[0], tables[1], rich.refinement, rich.order))[0]
        return cache[k]
    GK = m.generalized_stiffness(1000.0)

    def det(x):
        U, w = x
        Z = -w ** 2 * m.GM + 1j * w * m.GC + GK - 0.5 * m.density * U ** 2 * Q(w * m.b_ref / U)
        d = np.linalg.det(Z) / np.linalg.det(GK)
        return [d.real, d.imag]
    f = flutter_1000.flutter
    U, w = fsolve(det, [f.speed, 2 * np.pi * f.frequency_hz], xtol=1e-10)
    assert np.max(np.abs(det([U, w]))) < 1e-9
    assert f.speed == pytest.approx(U, rel=0.01)
    assert f.frequency_hz == pytest.approx(w / (2 * np.pi), rel=0.01)


WING_CASES = ("bae2004_wing_freeplay", "bae2004_wing_bilinear", "bae2004_wing_bilinear_a02")


def _linear_chain(case) -> dict:
    """What the modes, aero, rfa and flutter stages read of a wing case (the hinge: its
    stiffness; free-play and stiffness ratio are the nonlinear law's)."""
    d = case.model_dump(mode="json")
    return {"hinge_stiffness": d["hinge"]["stiffness"],
            **{key: d[key] for key in ("model", "structure", "aero", "rfa", "flight", "flutter")}}


@pytest.mark.parametrize("name", WING_CASES)
def test_the_model_is_valid_at_every_speed_of_every_wing_case(wing, name):
    """Every wing case is valid: for each, at its hinge stiffness and every speed
    of its range, no eigenvalue of the state-space model is unstable where p-k on the
    tabulated GAF (the model's k table, up to 1.2 x the highest physical mode's k at the
    lowest speed) is stable or has no root to compare (flutter.validity); the three
    cases share the linear model (their linear chain reads the same keys), so the
    reference wing's model.npz is theirs. The table covers every physical mode at every
    speed: mode 7 (255 Hz) is compared from 10 m/s."""
    from pathlib import Path
    from lco_continuation.cases import load_case
    case, out, res, model = wing
    other = load_case(Path(__file__).resolve().parents[2] / "cases" / f"{name}.yaml")
    assert _linear_chain(other) == _linear_chain(case)
    fa = flutter_analysis(model, other.hinge.stiffness, other.flight.speeds.values(),
                          tol=other.flutter.speed_tolerance)
    assert fa.validity.invalid_speeds() == ()
    assert fa.section()["validity"]["invalid_speeds"] == []       # results.json's, as the stage writes it
    assert fa.pk.valid[:7, 0].all()


def test_the_check_finds_the_window_of_a_free_fit(wing):
    """The same check on the 8-lag fit without the dissipative constraint (rfa section
    n_lags: 8, dissipative: false) of the same table finds the low-speed window where
    the model is unstable and the table is not (mode 7, 255 Hz, at 10-23.6 m/s, k up to
    37.7): the check can fail on this wing."""
    from lco_continuation.rfa import RFAOptions, fit_rfa
    case, out, res, model = wing
    keep = model.k <= 1.4 + 1e-12
    fit = fit_rfa(model.k[keep], model.Q[keep], RFAOptions(n_lags=8, dissipative=False))
    a = model.to_arrays()
    a.update(fit.arrays())
    free = AeroelasticModel.from_arrays(a)
    v = flutter_analysis(free, case.hinge.stiffness, case.flight.speeds.values()).validity
    bad = [w for w in v.windows if w.kind == "unstable_in_model_only"]
    assert v.invalid_speeds() and bad[0].start == case.flight.speeds.start
    assert all(hi < 100.0 for lo, hi in v.invalid_speeds())


def test_hinge_sweep_labels_every_point(wing):
    """The 60-value sweep 1..1e4 N m/rad of the wing over 10..400 m/s (timing in
    docs/performance/flutter.md): every flutter point carries a mode label, and the
    lowest flutter speed varies with the stiffness (the study's Fig. 5 shows jumps)."""
    from lco_continuation.flutter import hinge_sweep, log_stiffnesses
    sw = hinge_sweep(wing[3], log_stiffnesses(1.0, 1e4, 60), SPEEDS)
    found = [c for c in sw.flutter if c is not None]
    assert len(found) >= 50
    assert all(c.mode.startswith("mode ") for c in found)
    assert len({c.origin for c in found}) >= 3


def test_case_flutter_meets_the_nested_grid_study(wing, tmp_path_factory):
    """The grid study (docs/aero.md, "Nested grids of the case's planform":
    scripts/grid_study.py --grids case --nested): the case's own grid and the grids nested
    in it, every box divided 2 x 2, 3 x 3 and 4 x 4 (192 to 3072 boxes), converge at
    first order (observed orders 1.01-1.05 at K = 1000), Richardson's estimate from the
    finest triple 195.98 m/s (195.68-195.98 from all four triples). The case's table
    (aero.richardson: its 192 boxes and the 768 nested in them, p = 1) gives p-k flutter at
    K = 1000 within 0.5 % of it, where the case's grid alone is 9 % above it."""
    import dataclasses
    from lco_continuation.api import changed
    from lco_continuation.flutter import pk_flutter
    from lco_continuation.pipeline import run_case
    case, _, res, model = wing
    assert res["aero"]["richardson"]["case_grid_boxes"] == 192
    assert res["aero"]["richardson"]["fine_grid_boxes"] == 768
    out = tmp_path_factory.mktemp("wing_plain_grid")
    run_case(changed(case, {"aero.richardson": None}), out, only=["aero"], quiet=True, log=lambda m: None)
    with np.load(out / "model.npz") as z:
        plain = dataclasses.replace(model, k=z["k"], Q=z["Q"])
    speeds = np.arange(150.0, 230.1, 5.0)
    case_grid = pk_flutter(plain, 1000.0, speeds).flutter
    rich = pk_flutter(model, 1000.0, speeds).flutter
    assert case_grid.speed / 195.98 - 1 > 0.06
    assert abs(rich.speed / 195.98 - 1) < 0.005, rich.speed


#: Bae, Inman & Lee 2004, Fig. 5 (read from the text: "about"): the two minima of flutter
#: speed against hinge stiffness, (K range searched in N m/rad, speed m/s, frequency Hz);
#: the ranges are scripts/make_validation.py's, each bracketing one of the study's minima
#: ("near K_theta = 20" and "near 300") and none of the other
FIG5_MINIMA = (((5.0, 60.0), 30.0, 20.0), ((100.0, 800.0), 125.0, 60.0))

FIRST_MINIMUM_FREQUENCY = (
    "unreachable by the planform family: the first minimum lies at the first flap-mode "
    "switch and its frequency is locked to the first bending mode (about 0.98 of it; ours "
    "15.65 Hz, -22 %), so 20 Hz needs a first bending near 20.4 Hz, 31 % above Table 1's "
    "15.61 Hz, which the fit holds to 2 % (docs/structure.md, \"Fig. 5's first minimum "
    "cannot reach 20 Hz\")")


@pytest.fixture(scope="module")
def fig5_minima(wing):
    """The lowest flutter crossing in each range of FIG5_MINIMA, over the stiffnesses of
    the case's own sweep (flutter.hinge_sweep: 60 log-spaced values, 1 to 1e4 N m/rad)
    that lie in it, root locus over the case's speeds (10-300 m/s): what the flutter
    stage writes to results.json's hinge_sweep, restricted to the two ranges."""
    from lco_continuation.flutter import hinge_sweep, log_stiffnesses
    case, out, res, model = wing
    sw = case.flutter.hinge_sweep
    Ks = log_stiffnesses(sw.start, sw.stop, sw.count)
    minima = []
    for (lo, hi), _, _ in FIG5_MINIMA:
        inside = Ks[(Ks >= lo) & (Ks <= hi)]
        s = hinge_sweep(model, inside, case.flight.speeds.values(), tol=case.flutter.speed_tolerance)
        found = [(c.speed, i) for i, c in enumerate(s.flutter) if c is not None]
        assert found, f"no flutter for K in [{lo:g}, {hi:g}]"
        i = min(found)[1]
        # a minimum of the sweep, not the end of the range searched
        assert 0 < i < inside.size - 1, (lo, hi, inside[i])
        minima.append(s.flutter[i])
    return minima


@pytest.mark.parametrize("which", (0, 1), ids=("K_near_20", "K_near_300"))
def test_fig5_minimum_flutter_speed(fig5_minima, which):
    """Published data: Bae, Inman & Lee (2004) Fig. 5, the lowest flutter speed about
    30 m/s near K_theta = 20 N m/rad and about 125 m/s near 300 N m/rad, each within
    10 % (the tolerance for a value the study gives as "about")."""
    _, ref, _ = FIG5_MINIMA[which]
    assert fig5_minima[which].speed == pytest.approx(ref, rel=0.10)


@pytest.mark.parametrize("which", (
    pytest.param(0, marks=pytest.mark.xfail(strict=True, reason=FIRST_MINIMUM_FREQUENCY)),
    1), ids=("K_near_20", "K_near_300"))
def test_fig5_minimum_flutter_frequency(fig5_minima, which):
    """Published data: Bae, Inman & Lee (2004) Fig. 5, the flutter frequency at the two
    minima, about 20 Hz (near K_theta = 20 N m/rad) and about 60 Hz (near 300 N m/rad),
    each within 10 %."""
    _, _, ref = FIG5_MINIMA[which]
    assert fig5_minima[which].frequency_hz == pytest.approx(ref, rel=0.10)


def test_fig5_first_minimum_frequency_is_locked_to_first_bending(wing, fig5_minima):
    """The reason the first minimum's frequency is a strict xfail above: it is the first
    bending mode's, 0.980-0.983 of it in every fit of the family (docs/structure.md), so
    that no planform holding Table 1's first bending reaches the study's 20 Hz."""
    _, _, res, _ = wing
    f_bending = res["modes"]["frequencies_hz"][0]
    assert 0.975 < fig5_minima[0].frequency_hz / f_bending < 0.99, (fig5_minima[0].frequency_hz, f_bending)
    assert 20.0 / f_bending > 1.2          # the study's 20 Hz lies far above it
