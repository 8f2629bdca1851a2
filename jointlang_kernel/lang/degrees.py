"""Degree trigonometry as GNU Octave computes it, so sind/cosd/tand equal Octave's results.

sin(x * pi/180) is not exact at multiples of 90 degrees (cos(pi/2) is 6.1e-17): Octave first
reduces the angle to [-180, 180) and returns exact zeros there, which is where arm angles live.
The steps below are Octave 7's (sind.m, cosd.m, tand.m and its mod), operation for operation.
"""

from __future__ import annotations

import math

from jointlang_kernel.errors import JointLangRuntimeError


def _octave_mod(x: float, y: float) -> float:
    """Octave's mod(x, y) for y > 0: x - floor(x/y)*y, and exactly 0 when x/y is whole."""
    q = x / y
    if q == math.floor(q):
        return 0.0
    return x - y * math.floor(q)


def _finite(name: str, x: float) -> None:
    if not math.isfinite(x):
        shown = "Inf" if x > 0 else "-Inf" if x < 0 else "NaN"
        raise JointLangRuntimeError(f"{name}({shown}) is undefined: the angle must be a finite number")


def sind(x: float) -> float:
    """Sine of x degrees; exactly 0 at multiples of 180 and exactly +-1 at odd multiples of 90."""
    _finite("sind", x)
    r = _octave_mod(x - 180.0, 360.0) - 180.0
    if r == -180.0:
        return 0.0
    return math.sin(r / 180.0 * math.pi)


def cosd(x: float) -> float:
    """Cosine of x degrees, as sind(x + 90) (Octave's definition): exactly 0 at odd multiples of 90."""
    _finite("cosd", x)
    return sind(x + 90.0)


def tand(x: float) -> float:
    """Tangent of x degrees: exactly 0 at multiples of 180 and Inf at odd multiples of 90 (as Octave)."""
    _finite("tand", x)
    turns = x / 180.0
    if turns == math.floor(turns):
        return 0.0
    quarter = (x - 90.0) / 180.0
    if quarter == math.floor(quarter):
        return math.inf
    return math.tan(turns * math.pi)
