"""Checks of values that the models accept but that cannot run (each found by trying it: without the check
it ended in a Python traceback at the first step, or in a run that can never finish).

* ``check_finite`` before the models: ``.inf`` and ``.nan`` (or ``"inf"``) where a number is expected; some
  crash the models' own geometry checks, the others the first step.
* ``check_runnable`` after them: bounds that depend on other fields or on double precision.

The errors read like the models' own: file (and line), key, value, allowed range; ``(from --set)`` when
the value came from an override.
"""

from __future__ import annotations

import math
import typing
from typing import Any

from .errors import ConfigError
from .models import CaseConfig
from .schema import annotation_at, strip_optional

# The time loop matches sample times to 1e-9 (relative) and divides each interval by the CFL step: an
# interval or a step limit shorter than this fraction of max(1, time.end) divided by zero or overflowed.
MIN_TIME_FRACTION = 1e-6
# A relative residual below double precision's round-off cannot be reached: the solve never converges.
MIN_TOLERANCE = 2.3e-16
# Beyond these ratios the blended density or viscosity put the solver's matrices out of double precision's
# range (singular factorisation at a viscosity ratio of 1e300, non-finite values at a density ratio of 1e-300).
RATIO_RANGE = (1e-12, 1e12)


def _is_number_annotation(annotation) -> bool:
    annotation = strip_optional(annotation)
    if annotation in (float, int):
        return True
    if typing.get_origin(annotation) is tuple:
        return all(strip_optional(a) in (float, int) or a is Ellipsis for a in typing.get_args(annotation))
    return False


def _non_finite(value) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, str):
        try:
            return not math.isfinite(float(value))
        except ValueError:
            return False
    return False


def _line(doc, loc: tuple, from_override: bool):
    return doc.line_of(loc) if (doc is not None and not from_override) else None


def _overridden(key: str, overridden) -> bool:
    return any(key == k or key.startswith(k + ".") for k in overridden)


def check_finite(data: dict, *, file, doc=None, overridden=frozenset(), source: str = "") -> None:
    """``ConfigError`` for the first number-valued key of the raw mapping that holds an infinity or a NaN."""

    def visit(node: Any, loc: tuple):
        if isinstance(node, dict):
            for k, v in node.items():
                visit(v, loc + (str(k),))
            return
        annotation = annotation_at(CaseConfig, loc) if loc else None
        if isinstance(node, (list, tuple)) and not _is_number_annotation(annotation):
            for i, v in enumerate(node):
                visit(v, loc + (str(i),))
            return
        if annotation is None or not _is_number_annotation(annotation):
            return
        values = node if isinstance(node, (list, tuple)) else [node]
        if any(_non_finite(v) for v in values):
            key = ".".join(loc)
            from_override = _overridden(key, overridden)
            raise ConfigError(file, key, f"{node!r} is not a finite number{source if from_override else ''}",
                              line=_line(doc, loc, from_override), hint="expected a finite number (not .inf or .nan)")

    visit(data, ())


def check_runnable(config: CaseConfig, *, file, doc=None, overridden=frozenset(), source: str = "") -> None:
    """``ConfigError`` for the first value of ``config`` that the models allow but that cannot run."""

    def fail(key: str, value, message: str, hint: str):
        from_override = _overridden(key, overridden)
        raise ConfigError(file, key, f"{value!r} {message}{source if from_override else ''}",
                          line=_line(doc, tuple(key.split(".")), from_override), hint=hint)

    t, n, ph = config.time, config.numerics, config.physics
    shortest = MIN_TIME_FRACTION * max(1.0, t.end)
    for key, value in (("time.interval", t.interval), ("time.frame_interval", t.frame_interval),
                       ("numerics.dt_max", n.dt_max)):
        if value is not None and value < shortest:
            fail(key, value, "is too short for the time loop",
                 f"must be ≥ {shortest:g} ({MIN_TIME_FRACTION:g} × max(1, time.end))")
    for key, value in (("numerics.pressure_tolerance", n.pressure_tolerance),
                       ("numerics.viscous_tolerance", n.viscous_tolerance)):
        if value < MIN_TOLERANCE:
            fail(key, value, "cannot be reached in double precision",
                 f"must be ≥ {MIN_TOLERANCE:g} and < 1")
    lo, hi = RATIO_RANGE
    for key, value in (("physics.density_ratio", ph.density_ratio), ("numerics.viscosity_ratio", n.viscosity_ratio)):
        if not lo <= value <= hi:
            fail(key, value, "is out of the range the solver can hold", f"must be ≥ {lo:g} and ≤ {hi:g}")
