"""A setting's value checked against its limits: a bad one is a message for the field, never a
traceback, and the value already saved stays."""

from __future__ import annotations

import math
from dataclasses import dataclass


class FieldError(ValueError):
    """``field`` (a settings key) got a value it cannot take; ``str(e)`` says why, for a person."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Limits:
    label: str
    unit: str
    lo: float
    hi: float

    def check(self, field: str, value) -> float:
        """``value`` as a float within [lo, hi], else ``FieldError`` naming the field."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise FieldError(field, f"{self.label}: {value!r} is not a number") from None
        if not math.isfinite(v):
            raise FieldError(field, f"{self.label}: must be a finite number")
        if not self.lo <= v <= self.hi:
            unit = f" {self.unit}" if self.unit else ""
            raise FieldError(field, f"{self.label} must be between {self.lo:g} and "
                                    f"{self.hi:g}{unit}, got {v:g}")
        return v
