"""Harmonic balance of the aeroelastic model with a piecewise-linear hinge (condensed to
the hinge angle's Fourier coefficients)."""
from .problem import DEFAULT_HARMONICS, SPEED, HarmonicBalance

__all__ = ["DEFAULT_HARMONICS", "HarmonicBalance", "SPEED"]
