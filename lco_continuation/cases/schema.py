"""The case file: one typed, immutable :class:`CaseSpec` (pydantic), unknown keys
rejected, defaults in one place. ``lco check`` and every stage read it from here."""
from __future__ import annotations

from typing import List, Literal, Optional

from pydantic import Field, model_validator

from ._base import Section
from .analysis import RFA, Aero, Branches, Flight, Flutter, Hinge, ResponseMap, Simulation
from .limits import Limits
from .nastran import NastranModel
from .structure import TypicalSection, WingStructure


class CaseSpec(Section):
    """A whole case. ``model`` selects the plate wing, a wing read from a NASTRAN deck or
    the 3-DOF typical section."""
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$",
                      description="case name (letters, digits, _ . -); recorded in results.json")
    model: Literal["wing", "nastran", "typical_section"] = Field(
        "wing", description="plate wing with control surface, a wing from a NASTRAN "
        "bulk-data deck, or the 3-DOF typical section")
    structure: Optional[WingStructure] = Field(None, description="wing model (model: wing)")
    nastran: Optional[NastranModel] = Field(None, description="the deck (model: nastran; docs/nastran.md)")
    typical_section: Optional[TypicalSection] = Field(None, description="model: typical_section")
    hinge: Optional[Hinge] = Field(None, description="control-surface hinge (required when there is one)")
    flight: Flight = Field(description="flight condition of the analyses")
    aero: Aero = Field(default_factory=Aero, description="unsteady aerodynamics (stage aero)")
    rfa: RFA = Field(default_factory=RFA, description="rational function approximation (stage rfa)")
    flutter: Flutter = Field(default_factory=Flutter, description="linear flutter (stage flutter)")
    branches: Branches = Field(default_factory=Branches, description="LCO branches (stage branches)")
    simulate: List[Simulation] = Field(default_factory=list, description="time responses (stage simulate)")
    map: Optional[ResponseMap] = Field(None, description="response map over speed and initial flap angle (stage map)")
    limits: Limits = Field(default_factory=Limits, description="largest problem the case may ask for "
                           "(checked before any work; raise a limit to allow a larger case)")

    @model_validator(mode="after")
    def _kind(self):
        if self.model != "nastran" and self.nastran is not None:
            raise ValueError(f"nastran: not allowed when model is {self.model!r}")
        if self.model == "nastran":
            if self.nastran is None:
                raise ValueError("nastran: required when model is 'nastran'")
            for other in ("structure", "typical_section"):
                if getattr(self, other) is not None:
                    raise ValueError(f"{other}: not allowed when model is 'nastran'")
            if (self.nastran.hinge is None) != (self.hinge is None):
                raise ValueError("hinge: give both hinge (the law) and nastran.hinge (the "
                                 "deck's hinge element or grids), or neither")
            if self.aero.method == "theodorsen":
                raise ValueError("aero.method: 'theodorsen' is for the typical section only")
            if self.aero.richardson is not None:
                raise ValueError("aero.richardson: for wing cases only (the deck's boxes are not refined)")
        elif self.model == "wing":
            if self.structure is None:
                raise ValueError("structure: required when model is 'wing'")
            if self.typical_section is not None:
                raise ValueError("typical_section: not allowed when model is 'wing'")
            if self.structure.control_surface is not None and self.hinge is None:
                raise ValueError("hinge: required when the wing has a control surface")
            if self.aero.method == "theodorsen":
                raise ValueError("aero.method: 'theodorsen' is for the typical section only")
        else:
            if self.typical_section is None:
                object.__setattr__(self, "typical_section", TypicalSection())
            if self.structure is not None:
                raise ValueError("structure: not allowed when model is 'typical_section'")
            if self.hinge is None:
                raise ValueError("hinge: required for the typical section (the flap hinge)")
            if self.aero.richardson is not None:
                raise ValueError("aero.richardson: for wing cases only (the typical section has no box grid)")
        return self

    @model_validator(mode="after")
    def _seed_speeds(self):
        if not self.branches.seeds:
            return self
        sp = self.flight.speeds
        lo, hi = sp.start, sp.last()
        for i, seed in enumerate(self.branches.seeds):
            if not lo <= seed.speed <= hi:
                raise ValueError(f"branches.seeds.{i}.speed: {seed.speed:g} m/s is outside flight.speeds "
                                 f"({lo:g}-{hi:g} m/s), where the branches are traced")
        return self

    @property
    def has_hinge(self) -> bool:
        """True when the model has a control-surface hinge (nonlinear analyses apply)."""
        return self.hinge is not None

    @property
    def freeplay_rad(self) -> float:
        """Half gap delta, rad (0 without a hinge)."""
        import math
        return math.radians(self.hinge.freeplay_deg) if self.hinge is not None else 0.0

    def hinge_law(self):
        """The case's hinge law (:class:`~lco_continuation.nonlinear.FreeplayBilinear`)."""
        from ..nonlinear import FreeplayBilinear
        h = self.hinge
        return FreeplayBilinear(h.stiffness, self.freeplay_rad, h.stiffness_ratio)
