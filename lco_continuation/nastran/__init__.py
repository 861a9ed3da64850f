"""NASTRAN bulk data in (structure and aerodynamics of a deck) and SOL 145 decks out
(:mod:`.export`).

Needs pyNastran (the optional extra ``nastran``: ``pip install -e ".[nastran]"``);
docs/nastran.md lists the cards read and the conventions.
"""
from .deck import SUPPORTED, BulkData, DeckError, deck_digest, load_deck, read_deck
from .structure import HingeSpec, NastranStructure, build_structure
from .aero import beam_spline, box_interpolation, ips, panel_grid, spline_motion

__all__ = ["SUPPORTED", "BulkData", "DeckError", "deck_digest", "load_deck", "read_deck",
           "HingeSpec", "NastranStructure", "build_structure", "beam_spline",
           "box_interpolation", "ips", "panel_grid", "spline_motion"]
