"""Exact periodic orbits of continuous piecewise-affine systems: region flows
(flows.py), switching sequences (sequence.py), the switching-time boundary-value
problem and its continuation problem (switching.py), the segment certificate
(certificate.py), Floquet multipliers (floquet.py), branches continued through
switching-sequence changes (branch.py) and single shooting (shooting.py)."""
from .branch import BranchEnd, ExactBranch, ExactOptions, orbit_at, trace_orbits
from .floquet import Floquet, floquet
from .sequence import SwitchingSequence
from .switching import SwitchingOrbit, SwitchingProblem

__all__ = ["BranchEnd", "ExactBranch", "ExactOptions", "Floquet", "SwitchingOrbit", "SwitchingProblem",
           "SwitchingSequence", "floquet", "orbit_at", "trace_orbits"]
