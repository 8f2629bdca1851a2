"""Draws the kernel's logo (a two-link arm over the letters "JL") into the kernelspec.

A development script, not part of the package: run ``python scripts/logo.py`` to regenerate
``share/jupyter/kernels/jointlang/logo-32x32.png`` and ``logo-64x64.png``;
the PNGs are committed, so installing needs no matplotlib run.
"""

from __future__ import annotations

import math
from pathlib import Path

KERNELSPEC_DIR = Path(__file__).resolve().parents[1] / "share" / "jupyter" / "kernels" / "jointlang"


def draw(path: Path, size: int) -> None:
    """Write a ``size`` x ``size`` PNG logo to ``path``."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, FancyBboxPatch

    fig = Figure(figsize=(1, 1), dpi=size)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.axis("off")
    ax.add_patch(FancyBboxPatch((0.04, 0.04), 0.92, 0.92, boxstyle="round,pad=0,rounding_size=0.18",
                                facecolor="#1f4e79", edgecolor="none"))
    base = (0.24, 0.22)
    q1, q2, l1, l2 = math.radians(62), math.radians(-78), 0.36, 0.34
    elbow = (base[0] + l1 * math.cos(q1), base[1] + l1 * math.sin(q1))
    hand = (elbow[0] + l2 * math.cos(q1 + q2), elbow[1] + l2 * math.sin(q1 + q2))
    width = max(2.0, size / 10)
    ax.plot([base[0], elbow[0], hand[0]], [base[1], elbow[1], hand[1]], color="#f2a900",
            linewidth=width, solid_capstyle="round")
    for point, radius in ((base, 0.075), (elbow, 0.055), (hand, 0.045)):
        ax.add_patch(Circle(point, radius, facecolor="white", edgecolor="#f2a900", linewidth=width / 3))
    ax.text(0.66, 0.16, "JL", color="white", fontsize=size * 0.30, fontweight="bold",
            ha="center", va="bottom", family="DejaVu Sans")
    fig.savefig(path, dpi=size, transparent=True)


def main() -> None:
    KERNELSPEC_DIR.mkdir(parents=True, exist_ok=True)
    for size in (32, 64):
        draw(KERNELSPEC_DIR / f"logo-{size}x{size}.png", size)


if __name__ == "__main__":
    main()
