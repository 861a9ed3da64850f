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


def cut(text: str, limit: int = 40) -> str:
    """``text`` itself, or its start and "..." when longer than ``limit`` characters."""
    return text if len(text) <= limit else text[:limit - 3] + "..."


def excerpt(value) -> str:
    """A short repr of ``value`` for an error message: nested and long values are cut
    (``[[1, 2, ...], ...]``), never expanded in full, whatever their size."""
    return cut(_SHORT.repr(value), EXCERPT_CHARS)
