"""periodic.floquet: the bifurcation a stability change signals, from the multipliers
of the two orbits of a step (stability_change) and from the orbit on the boundary
itself (crossing_type), on multipliers whose answer is known by construction."""
import numpy as np

from lco_continuation.periodic.floquet import Floquet, crossing_type, floquet, stability_change


def _full(*critical):
    """A full-period record: trivial +1 first, then ``critical`` and two stable ones."""
    return Floquet(np.array([1.0, *critical, 0.3, -0.2], complex))


def _mirror(*nu):
    """A symmetric orbit's record from its half-period eigenvalues ``nu`` (with the
    trivial -1 and a stable 0.4), through floquet's own path (multipliers nu^2)."""
    return floquet(np.diag(np.array([-1.0, *nu, 0.4], complex)), True)


def _on_circle(z):
    """The conjugate pair of the unit circle at z's angle."""
    u = np.exp(1j * np.angle(z))
    return u, np.conj(u)


def test_crossing_type_reads_the_largest_multiplier_on_the_circle():
    assert crossing_type(_full(*_on_circle(np.exp(0.4j)))) == "neimark_sacker"
    assert crossing_type(_full(-1.0)) == "period_doubling"
    assert crossing_type(_full(1.0)) == "branch_point"
    assert crossing_type(_mirror(1.0)) == "symmetry_breaking"
    assert crossing_type(_mirror(-1.0)) is None                  # a fold of symmetric orbits
    assert crossing_type(_mirror(1j)) == "period_doubling"       # nu = i: multiplier -1
    assert crossing_type(_mirror(*_on_circle(np.exp(0.25j)))) == "neimark_sacker"
    assert crossing_type(Floquet(np.full(4, np.nan + 0j))) is None


def test_a_pair_that_crosses_and_meets_the_real_axis_in_one_step_is_a_neimark_sacker_point():
    """The typical section's low-frequency LCO near 8.59 m/s (exact branch): a
    symmetric orbit's complex pair of half-period eigenvalues (0.946 +- 0.297i at 8.29
    m/s, inside) crosses the unit circle (0.968 +- 0.250i at the located point) and
    meets the real axis soon after (1.138 and 0.948 at 9.49 m/s). A step from 8.29 to
    9.49 m/s compares a complex pair inside with a real eigenvalue outside and calls it
    symmetry breaking; the located orbit's multipliers say Neimark-Sacker."""
    before = _mirror(0.94571 + 0.29725j, 0.94571 - 0.29725j)
    after = _mirror(1.13775, 0.94784)
    assert stability_change(before, after, False) == "symmetry_breaking"
    assert crossing_type(_mirror(*_on_circle(0.96821 + 0.25014j))) == "neimark_sacker"
