"""Validation results: named numeric checks and the series a figure is drawn from.

A :class:`Check` is one comparison — a value against a limit — with its unit and whether it passed;
a :class:`ValidationResult` is one §8 test: its checks, the time series (or sweep points) behind its
figure, and notes (where the model deliberately differs from the report). Nothing here runs a
simulation; see the test modules of this package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence


@dataclass(frozen=True)
class Check:
    """One numeric check: ``value`` against ``limit``, ``passed`` decided when it is made.

    ``relation`` says how they compare, as text for the summary ("<=", ">=", "order").
    Build checks with :meth:`at_most`, :meth:`at_least` or :meth:`ordered`, never by hand, so the
    pass/fail decision and its text cannot disagree.
    """

    name: str
    value: Any
    limit: Any
    passed: bool
    unit: str = ""
    relation: str = "<="

    @classmethod
    def at_most(cls, name: str, value: float, limit: float, unit: str = "") -> "Check":
        """Passes if ``value <= limit`` (and the value is a finite number)."""
        value = float(value)
        return cls(name, value, float(limit), math.isfinite(value) and value <= limit, unit, "<=")

    @classmethod
    def at_least(cls, name: str, value: float, limit: float, unit: str = "") -> "Check":
        """Passes if ``value >= limit`` (and the value is a finite number)."""
        value = float(value)
        return cls(name, value, float(limit), math.isfinite(value) and value >= limit, unit, ">=")

    @classmethod
    def ordered(cls, name: str, labelled: Sequence[tuple[str, float]], decreasing: bool = True,
                unit: str = "") -> "Check":
        """Passes if the values are strictly decreasing (or increasing) in the given order.

        ``value`` shows the labelled numbers, ``limit`` the order that was expected.
        """
        values = [float(v) for _, v in labelled]
        pairs = list(zip(values, values[1:]))
        ok = all(math.isfinite(v) for v in values) and all(
            (a > b) if decreasing else (a < b) for a, b in pairs)
        sign = " > " if decreasing else " < "
        shown = ", ".join(f"{label} {v:.6g}" for label, v in labelled)
        return cls(name, shown, sign.join(label for label, _ in labelled), ok, unit, "order")

    def value_text(self) -> str:
        if isinstance(self.value, float):
            return f"{self.value:.6g}"
        return str(self.value)

    def limit_text(self) -> str:
        if self.relation == "order":
            return str(self.limit)
        return f"{self.relation} {self.limit:.6g}"


@dataclass
class ValidationResult:
    """One validation test: checks, the series behind its figure, and notes.

    ``series`` maps a label to a dict of equal-length lists (e.g. ``{"t_s": [...], "speed_m_s":
    [...]}``) or, for a sweep, to whatever the figure needs; ``meta`` holds scalars the figure uses
    (analytic values to draw as reference lines).
    """

    key: str
    title: str
    section: str
    checks: list[Check] = field(default_factory=list)
    series: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def add(self, check: Check) -> Check:
        self.checks.append(check)
        return check

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks) and bool(self.checks)

    @property
    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"{self.key}: no check named {name!r} "
                       f"(checks: {', '.join(c.name for c in self.checks)})")
