"""What counts as a number a robot may answer: finite, and no larger than a world can hold."""

from __future__ import annotations

import numbers

__all__ = ["MAX_MAGNITUDE", "finite_number"]

#: The largest number a robot may answer: a billion km, or 30,000 years of loop time.
MAX_MAGNITUDE = 1e12


def finite_number(value: object, limit: float = MAX_MAGNITUDE) -> float | None:
    """``value`` as a float within ``limit`` in size, or None (NaN, inf, True, "1", 1e300)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        number = float(value)
    except OverflowError:  # an int beyond any float
        return None
    return number if abs(number) <= limit else None  # False for NaN
