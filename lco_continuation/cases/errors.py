"""The error every bad case file raises (``lco`` exits with status 2 on it)."""
from __future__ import annotations

import reprlib


class CaseError(ValueError):
    """Bad input: the message names the key path and what is expected."""


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxdict = 2, 4, 4
_SHORT.maxstring, _SHORT.maxother = 40, 40

#: characters at most of a value quoted in an error message
EXCERPT_CHARS = 80


def excerpt(value) -> str:
    """A short repr of ``value`` for an error message: nested and long values are cut
    (``[[1, 2, ...], ...]``), never expanded in full, whatever their size."""
    text = _SHORT.repr(value)
    return text if len(text) <= EXCERPT_CHARS else text[:EXCERPT_CHARS - 3] + "..."
