"""The 3-DOF typical section with a trailing-edge flap (Conner, Tang, Dowell & Virgin
1997): structure, Theodorsen aerodynamics with flap, and the in-memory model chain."""
from .model import section_model, section_tables
from .structure import HINGE_ROW, SectionStructure, section_structure
from .theodorsen import SectionAerodynamics, TFunctions, section_gaf, theodorsen_function

__all__ = ["HINGE_ROW", "SectionAerodynamics", "SectionStructure", "TFunctions",
           "section_gaf", "section_model", "section_structure", "section_tables",
           "theodorsen_function"]
