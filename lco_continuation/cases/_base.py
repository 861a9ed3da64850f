"""Base class of every case-file section: immutable, unknown keys rejected, every field
typed and documented (the docs' case-file reference is generated from these classes)."""
from __future__ import annotations

import math
from typing import ClassVar

from pydantic import BaseModel, ConfigDict, model_validator


class Section(BaseModel):
    """A case-file section. Frozen, strict about unknown keys, no coercion of text to
    numbers."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True,
                              validate_default=True, allow_inf_nan=False)


class Range(Section):
    """The values ``start, start + step, ...`` up to ``stop``: stop is the last value
    when the steps reach it exactly (to 1e-9 of a step), never exceeded. ``start = stop``
    is the one value ``start``; otherwise start > stop and a step larger than
    ``stop - start`` are errors."""

    start: float
    stop: float
    step: float

    #: fraction of a step within which the last step is taken to reach ``stop``
    REACH: ClassVar[float] = 1e-9

    @model_validator(mode="after")
    def _order(self):
        if self.start > self.stop:
            raise ValueError(f"start ({self.start:g}) must not exceed stop ({self.stop:g})")
        if self.stop > self.start and self.step > self.stop - self.start:
            raise ValueError(f"step ({self.step:g}) is larger than the range stop - start "
                             f"({self.stop - self.start:g})")
        return self

    def count(self) -> int:
        """Number of values (computed without building them)."""
        if self.stop == self.start:
            return 1
        return math.floor((self.stop - self.start) / self.step + self.REACH) + 1

    def last(self) -> float:
        """The last of :meth:`values` (computed without building them)."""
        v = self.start + self.step * (self.count() - 1)
        return float(self.stop if abs(v - self.stop) <= self.REACH * self.step else min(v, self.stop))

    def values(self):
        """The values (numpy array); the last is ``stop`` itself when the steps reach it."""
        import numpy as np
        v = self.start + self.step * np.arange(self.count(), dtype=float)
        if abs(v[-1] - self.stop) <= self.REACH * self.step:
            v[-1] = self.stop
        return np.minimum(v, self.stop)
