"""The case file's sections as the library's typed options: the one place where a case
object becomes what the numerics take."""
from __future__ import annotations

from ..rfa import RFAOptions


def _tuple(values):
    return None if values is None else tuple(float(v) for v in values)


def rfa_options(spec) -> RFAOptions:
    """:class:`RFAOptions` of a case's ``rfa`` section."""
    return RFAOptions(method=spec.method, n_lags=spec.n_lags, lag_roots=_tuple(spec.lag_roots),
                      optimize_lags=spec.optimize_lags,
                      optimize_iterations=spec.optimize_iterations,
                      balance_rounds=spec.balance_rounds, dissipative=spec.dissipative,
                      exact_k=spec.exact_k, weights=_tuple(spec.weights),
                      normalization=spec.normalization, max_lag_root=spec.max_lag_root)
