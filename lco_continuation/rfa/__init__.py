"""Rational function approximation of tabulated GAFs: Karpel's minimum-state method and
Roger's form, one immutable :class:`RFAModel` result."""
from .fit import RFAOptions, default_lag_roots, fit_rfa, minimum_state, roger
from .model import RFAModel, rational_gaf

__all__ = ["RFAModel", "RFAOptions", "default_lag_roots", "fit_rfa", "minimum_state", "rational_gaf", "roger"]
