"""Case-file sections of the contract (hinge, flight, simulate, map) and of the analysis
stages (aero, rfa, flutter, branches)."""
from __future__ import annotations

from typing import List, Literal, Optional

from pydantic import Field, NonNegativeFloat, PositiveFloat, PositiveInt, model_validator

from ._base import Range, Section


class Hinge(Section):
    stiffness: PositiveFloat = Field(description="K_theta, N m/rad")
    freeplay_deg: NonNegativeFloat = Field(0.0, lt=45.0,
                                           description="delta, half gap, degrees; 0 = linear hinge")
    stiffness_ratio: float = Field(0.0, ge=0.0, le=1.0,
                                   description="a = stiffness inside the gap / K_theta; 0 = pure free-play")


class SpeedRange(Range):
    start: PositiveFloat = Field(description="m/s, the first value")
    stop: PositiveFloat = Field(description="m/s, the last value when the steps reach it "
                                            "exactly, never exceeded; not below start")
    step: PositiveFloat = Field(description="m/s, at most stop - start (unless start = stop)")


class Flight(Section):
    mach: float = Field(ge=0.0, lt=1.0, description="Mach number of the aerodynamics")
    density: PositiveFloat = Field(description="air density, kg/m^3")
    speeds: SpeedRange = Field(description="speed range of the analyses, m/s")


DEFAULT_K = (0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.4)


class Richardson(Section):
    refinement: int = Field(2, ge=2, le=4, description="the fine grid divides every box of the case's "
                            "grid into refinement x refinement boxes (nested grids)")
    order: PositiveFloat = Field(1.0, le=4.0, description="the grids' order of convergence p: "
                                 "Q = Q_fine + (Q_fine - Q_case) / (refinement^p - 1)")


class Aero(Section):
    method: Literal["vlm", "dlm", "dhm", "theodorsen"] = Field(
        "dlm", description="AIC method (theodorsen: typical section only)")
    chordwise_boxes: PositiveInt = Field(8, description="boxes along the wing chord (fixed part)")
    control_surface_chordwise_boxes: PositiveInt = Field(4, description="boxes along the control-surface chord")
    spanwise_boxes: PositiveInt = Field(16, description="boxes along the semi-span")
    reduced_frequencies: List[NonNegativeFloat] = Field(
        list(DEFAULT_K), min_length=4, description="tabulated k = omega b_ref / U; must include 0")
    k_table: Literal["model", "given"] = Field(
        "model", description="model: reduced_frequencies continued by factors 1.4 up to k_margin x the "
        "reduced frequency of the highest retained mode at flight.speeds.start (the fictitious-mass "
        "spoiled mode left out), so that flutter.validity compares every mode with the table at every "
        "speed (wing and NASTRAN cases; aero.md); given: reduced_frequencies alone")
    k_margin: float = Field(1.2, ge=1.0, description="k_table model: the table reaches this multiple of "
                            "the highest mode's reduced frequency at the lowest speed")
    b_ref: Optional[PositiveFloat] = Field(None, description="reference half chord, m (default: half the mean chord)")
    near_field_strips: PositiveInt = Field(
        4, description="dhm: spanwise strips treated by line integration (4 keeps the "
        "reference wing's GAF within 0.2 % of dlm on its default grid, docs/aero.md)")
    integration: Literal["quartic", "parabolic"] = Field(
        "quartic", description="dlm/dhm spanwise kernel integration: quartic with Desmarais's "
        "series (Rodden et al. 1998) or parabolic with Laschka's (Rodden et al. 1971)")
    symmetry: Literal["symmetric", "antisymmetric", "none"] = Field(
        "symmetric", description="mirror image of the wing about the root plane y = 0: "
        "symmetric (reflection plane: wall or symmetric aircraft motion), antisymmetric, "
        "or none (an isolated half wing)")
    richardson: Optional[Richardson] = Field(
        None, description="wing cases: the GAF extrapolated from the case's box grid and a nested finer one "
        "(Richardson), for grid-converged aerodynamics at the cost of the two AIC tables (docs/aero.md)")

    @model_validator(mode="after")
    def _k(self):
        ks = self.reduced_frequencies
        if any(b <= a for a, b in zip(ks, ks[1:])):
            raise ValueError("reduced_frequencies must increase")
        if ks[0] != 0.0:
            raise ValueError("reduced_frequencies must start at 0 (the RFA is exact at k = 0)")
        return self


class RFA(Section):
    method: Literal["minimum_state", "roger"] = Field("minimum_state")
    n_lags: PositiveInt = Field(12, le=20, description="aerodynamic lag states (minimum-state) or lag roots (Roger)")
    lag_roots: Optional[List[float]] = Field(None, description="dimensionless lag roots (negative); default: spread over the k range")
    optimize_lags: bool = Field(True, description="optimize the lag roots with IPOPT")
    optimize_iterations: PositiveInt = Field(1500, description="IPOPT iterations at most when optimizing the lag roots")
    balance_rounds: int = Field(2, ge=0, le=20, description="minimum-state: Lawson reweighting rounds over k towards the minimax fit (0: plain least squares)")
    dissipative: bool = Field(True, description="minimum-state: keep the symmetric part of P2 negative semidefinite, so that far above the fitted k and the lag roots (low speeds, high modes) the fit's damping term is dissipative as the aerodynamics is (not with exact_k; the lag terms are not bounded: flutter.validity checks the model against the table)")
    exact_k: Optional[NonNegativeFloat] = Field(None, description="a second reduced frequency fitted exactly")
    weights: Optional[List[PositiveFloat]] = Field(
        None, description="least-squares weight of each fitted reduced frequency (one per tabulated k up to k_max; default 1)")
    normalization: Literal["element", "running"] = Field(
        "element", description="error scale of the fit and its reported errors: each element's largest "
        "tabulated magnitude (element) or its largest up to each k (running)")
    k_max: Optional[PositiveFloat] = Field(
        None, description="fit the tabulated k up to this value; default the last entry of aero.reduced_frequencies "
        "(the flutter range; the table above it, aero.k_table: model, is the flutter stage's validity check)")
    max_lag_root: float = Field(
        10.0, ge=0.01, le=100.0, description="optimize_lags: the lag roots' magnitudes at most this multiple of the "
        "largest fitted k (rfa.k_max); near the table's end (about 1.7, the default spread's) the fit's extrapolation "
        "above the table is its polynomial part's, which dissipative bounds (docs/linear.md)")

    @model_validator(mode="after")
    def _roots(self):
        if self.lag_roots is not None:
            if len(self.lag_roots) != self.n_lags:
                raise ValueError("lag_roots must have n_lags entries")
            if any(r >= 0 for r in self.lag_roots):
                raise ValueError("lag_roots must be negative")
        return self


class StiffnessSweep(Section):
    start: PositiveFloat = Field(1.0, description="N m/rad, the first value")
    stop: PositiveFloat = Field(1e4, description="N m/rad, the last value; greater than start")
    count: PositiveInt = Field(60, ge=2, description="log-spaced values")

    @model_validator(mode="after")
    def _order(self):
        if not self.stop > self.start:
            raise ValueError(f"stop ({self.stop:g}) must be greater than start ({self.start:g})")
        return self


class Flutter(Section):
    hinge_sweep: StiffnessSweep = Field(default_factory=StiffnessSweep)
    speed_tolerance: PositiveFloat = Field(1e-3, description="m/s")


class BranchSeed(Section):
    speed: PositiveFloat = Field(description="m/s, within flight.speeds")
    theta0_over_delta: float = Field(description="initial flap angle / delta of the time response")
    duration: PositiveFloat = Field(2.0, description="s of time response before its orbit is solved by shooting")


class Branches(Section):
    harmonics: Optional[PositiveInt] = Field(None, le=64, description="harmonic-balance harmonics (default: by convergence)")
    parameter: Literal["speed", "stiffness", "stiffness_ratio", "freeplay"] = Field("speed")
    max_points: PositiveInt = Field(400, description="points at most in each direction of continuation from a branch's seed (a branch traced both ways has up to twice this)")
    amplitude_max: PositiveFloat = Field(20.0, description="stop a branch at theta_peak/delta above this")
    method: Literal["harmonic_balance", "describing_function", "both", "exact"] = Field(
        "both", description="'harmonic_balance' branches, the 'describing_function' families, 'both', or "
                            "'exact': each family's branches of exact periodic orbits alone, seeded by the "
                            "balance at one point and continued through its switching-sequence changes, "
                            "and where one ends short of the family's speeds up to three more seeded "
                            "beyond it (in speed; docs/nonlinear.md)")
    speed: Optional[PositiveFloat] = Field(
        None, description="m/s: fixed speed of a continuation in a hinge parameter (default: mid-range)")
    parameter_range: Optional[List[float]] = Field(
        None, min_length=2, max_length=2,
        description="[min, max] of a hinge-parameter continuation, in the case's units (freeplay in "
                    "degrees; default: 0.1 to 2 times the case's value, stiffness_ratio 0 to 1); min < max")
    floquet: bool = Field(True, description="exact periodic orbit and Floquet multipliers at every point")
    seeds: List[BranchSeed] = Field(
        default_factory=list,
        description="time responses from a flap release whose periodic orbit (solved by shooting from "
                    "the response's end) seeds a branch of its own, continued both ways in speed: LCOs "
                    "the describing function does not reach (an isola); a seed on a branch already "
                    "traced is reported, not traced again (parameter speed; method harmonic_balance or both: "
                    "the balance seeded by the orbit's Fourier coefficients; method exact: the branch of exact "
                    "orbits seeded by the orbit's switching sequence)")

    @model_validator(mode="after")
    def _range(self):
        r = self.parameter_range
        if r is not None and not r[0] < r[1]:
            raise ValueError(f"parameter_range: expected [min, max] with min < max, got {r}")
        if self.method == "exact" and self.parameter != "speed":
            raise ValueError(f"method: 'exact' continues in speed only (parameter is '{self.parameter}'); "
                             f"use method 'harmonic_balance' for a hinge parameter (its points read their exact orbits from the "
                             f"family's exact branch in that parameter)")
        if self.method == "exact" and not self.floquet:
            raise ValueError("method: 'exact' needs floquet: true (its points are the exact orbits)")
        if self.seeds and (self.parameter != "speed" or self.method == "describing_function"):
            raise ValueError("seeds: branches seeded by time responses are continued in speed by the harmonic "
                             f"balance or as exact orbits (parameter 'speed', method 'harmonic_balance', 'both' "
                             f"or 'exact'; got parameter '{self.parameter}', method '{self.method}')")
        return self


class Simulation(Section):
    speed: PositiveFloat = Field(description="m/s")
    theta0_over_delta: float = Field(description="initial flap angle / delta")
    duration: PositiveFloat = Field(description="s")
    method: Literal["exact", "RK45", "DOP853"] = Field(
        "exact", description="exact piecewise-linear flow, or scipy's RK45/DOP853 (rtol 1e-8, restarted at the switches)")


class ResponseMap(Section):
    speeds: SpeedRange
    theta0_over_delta: List[float] = Field(min_length=1)
    duration: PositiveFloat = Field(2.0, description="s per simulation")
