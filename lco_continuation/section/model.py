"""The typical-section chain in memory: structure, Theodorsen GAFs at the given reduced
frequencies, RFA, state-space model (the same path the staged run takes)."""
from __future__ import annotations

import numpy as np

from ..model import AeroelasticModel
from ..rfa import RFAModel, RFAOptions, fit_rfa
from .structure import section_structure
from .theodorsen import section_gaf


def section_tables(section, hinge_stiffness: float, k):
    """(SectionStructure, k, Q) of the section ``section`` (its parameters as
    :func:`section_structure` reads them): structure at ``hinge_stiffness`` (N m/rad),
    Q(ik) (nk, 3, 3) of Theodorsen's theory for the whole span at ``k``."""
    st = section_structure(section, hinge_stiffness)
    k = np.asarray(k, float)
    Q = section_gaf(k, section.semichord, section.elastic_axis, section.hinge_position,
                    section.span)
    return st, k, Q


def section_model(section, hinge_stiffness: float, k, density: float, mach: float,
                  rfa=RFAOptions(), name: str = "typical_section") -> AeroelasticModel:
    """:class:`AeroelasticModel` of the typical section (Conner et al. 1997): GM, GC, GK0,
    hinge_row = [0, 0, 1] (theta = flap angle beta), b_ref = b, ``density`` (kg/m^3) and
    ``mach`` (Theodorsen: incompressible), the tabulated k, Q and the RFA
    ``rfa`` (an :class:`~lco_continuation.rfa.RFAModel`, or the
    :class:`~lco_continuation.rfa.RFAOptions` to fit one by)."""
    st, k, Q = section_tables(section, hinge_stiffness, k)
    fit = rfa if isinstance(rfa, RFAModel) else fit_rfa(k, Q, rfa)
    return AeroelasticModel(GM=st.GM, GC=st.GC, GK0=st.GK0, hinge_row=st.hinge_row,
                            b_ref=section.semichord, density=density, mach=mach,
                            k=k, Q=Q, name=name, **fit.arrays())
