"""Case-file section ``limits``: the largest problem a case may ask for. The defaults
fit a 2-core, 24 GiB machine with room to spare (each is 10 to 100 times what the
cases in cases/ need); a case that needs more says so by raising a limit here. The
estimates they bound are made from the case alone, before any work (cases/cost.py)."""
from __future__ import annotations

from pydantic import Field, PositiveFloat, PositiveInt

from ._base import Section

#: highest output sampling rate of a time response, Hz (the same constant as
#: simulate.simulation.MAX_SAMPLE_RATE_HZ): a response of T s has at most T x this + 1
#: samples
MAX_SAMPLE_RATE_HZ = 20000.0


class Limits(Section):
    """Upper bounds of the work and memory a case may need, checked by ``lco check`` and
    before the first stage of ``lco run`` (bad input, exit status 2, when exceeded)."""
    fe_dofs: PositiveInt = Field(
        60_000, description="finite-element degrees of freedom of the wing "
        "(structure.mesh: about 3 (chordwise + 1)(spanwise + 2))")
    aero_boxes: PositiveInt = Field(
        5_000, description="aerodynamic boxes (aero: spanwise_boxes x (chordwise_boxes + "
        "control_surface_chordwise_boxes))")
    aic_entries: PositiveInt = Field(
        50_000_000, description="aerodynamic influence coefficients, boxes^2 x reduced "
        "frequencies (16 bytes each; about 3 microseconds each to compute on one core)")
    speeds: PositiveInt = Field(10_000, description="values of flight.speeds")
    flutter_eigenproblems: PositiveInt = Field(
        1_000_000, description="state-matrix eigenproblems of the flutter stage, "
        "(1 + flutter.hinge_sweep.count) x values of flight.speeds")
    responses: PositiveInt = Field(
        20_000, description="time responses: simulate entries + map speeds x "
        "map.theta0_over_delta values")
    time_samples: PositiveInt = Field(
        100_000_000, description=f"output samples of all time responses (each duration x "
        f"{MAX_SAMPLE_RATE_HZ:g} Hz, the highest output rate, + 1)")
    memory_gib: PositiveFloat = Field(
        8.0, description="expected peak memory of the largest stage, GiB (FE factorization, "
        "AIC table, stored time response)")
