"""NASTRAN bulk data in (structure and aerodynamics of a deck) and SOL 145 decks out.

Needs pyNastran (the optional extra ``nastran``: ``pip install -e ".[nastran]"``);
docs/nastran.md lists the cards read and the conventions.
"""
from .deck import SUPPORTED, BulkData, DeckError, read_deck
from .structure import HingeSpec, NastranStructure, build_structure
from .aero import panel_grid, spline_motion, ips

__all__ = ["SUPPORTED", "BulkData", "DeckError", "read_deck", "HingeSpec",
           "NastranStructure", "build_structure", "panel_grid", "spline_motion", "ips"]
