"""Figures of a recording: one per joint (the paper's Figure 14) and the trace (Figure 13).

Each joint's panel draws what the polynomials commanded -- their velocity and the
position it leads to -- dashed in the colours of the actual velocity and position,
so a joint the acceleration limit held back shows as solid lines leaving dashed ones.

Built on ``matplotlib.figure.Figure`` with the Agg canvas only -- no pyplot state,
so figures are independent objects the kernel can display and the CLI can save.
"""

from __future__ import annotations

import io
from pathlib import Path, PurePosixPath

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.files import write_file
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.trace_style import (INK_COLOR, PAPER_EDGE, PAPER_FACE, PATH_COLOR, TRACE_COLOR,
                                                TRACE_LABEL, runs)

POSITION, VELOCITY, ACCELERATION = "red", "blue", "green"


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _joint_axes(ax, rec: Recording, j: int) -> None:
    unit = rec.joint_units[j]
    ax.plot(rec.t, rec.pos[:, j], color=POSITION, label=f"position ({unit})")
    ax.plot(rec.t, rec.vel[:, j], color=VELOCITY, label=f"velocity ({unit}/s)")
    ax.plot(rec.t, rec.acc[:, j], color=ACCELERATION, label=f"acceleration ({unit}/s²)")
    ax.plot(rec.t, rec.cmd_pos[:, j], color=POSITION, linestyle="--", label="commanded position")
    ax.plot(rec.t, rec.cmd_vel[:, j], color=VELOCITY, linestyle="--", label="commanded velocity")
    ax.set_title(f"Joint {j + 1} ({rec.joint_names[j]}) of {rec.arm_name}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{unit}, {unit}/s, {unit}/s²")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")


def joint_figure(rec: Recording, j: int) -> Figure:
    """Position (red), velocity (blue) and acceleration (green) of joint ``j`` (0-based) against time,
    with the commanded position and velocity dashed."""
    fig = _figure(7, 4)
    _joint_axes(fig.add_subplot(), rec, j)
    return fig


def joint_figures(rec: Recording) -> list[Figure]:
    return [joint_figure(rec, j) for j in range(rec.n_joints)]


def joints_figure(rec: Recording) -> Figure:
    """All joints in one figure, one panel per joint (what ``--plot OUT.png`` writes)."""
    fig = _figure(7, 3.2 * rec.n_joints)
    axes = fig.subplots(rec.n_joints, 1, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        _joint_axes(ax, rec, j)
    return fig


def trace_figure(rec: Recording) -> Figure:
    """The hand path with a dot at every traced tick; for the pen arm, the ink on the sheet.

    Planar motion (constant z) is drawn in the x-y plane, other motion in 3-D; with
    a sheet of paper the drawing is in the sheet's own (u, v) coordinates.
    """
    hand, traced, unit = rec.hand, rec.traced, rec.length_unit
    fig = _figure(6, 6)
    if rec.paper is not None:
        # the pen arm's trace is its ink (as in the 3D view): no blue dots where the pen was up
        ax = fig.add_subplot()
        paper = rec.paper
        w, h = paper.extent
        ax.fill([0, w, w, 0], [0, 0, h, h], color=PAPER_FACE, ec=PAPER_EDGE, lw=1, zorder=0, label="paper")
        uvz = paper.coordinates(hand)
        ax.plot(uvz[:, 0], uvz[:, 1], color=PATH_COLOR, lw=0.8, label="pen path")
        ink = rec.ink
        strokes = runs(ink)
        for k, (a, b) in enumerate(strokes):
            seg = uvz[a:b]
            ax.plot(seg[:, 0], seg[:, 1], "-o" if b - a == 1 else "-", color=INK_COLOR, lw=2, ms=2,
                    label="ink" if k == 0 else None)
        ax.set_xlabel(f"along the sheet, u ({unit})")
        ax.set_ylabel(f"across the sheet, v ({unit})")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"Pen drawing of {rec.arm_name} ({int(ink.sum())} inked ticks)")
        ax.legend(loc="best", fontsize="small")
        return fig
    planar = len(hand) == 0 or float(np.ptp(hand[:, 2])) <= 1e-9
    if planar:
        ax = fig.add_subplot()
        ax.plot(hand[:, 0], hand[:, 1], color=PATH_COLOR, lw=0.8, label="hand path")
        if traced.any():
            ax.plot(hand[traced, 0], hand[traced, 1], ".", color=TRACE_COLOR, ms=5, label=TRACE_LABEL)
        if len(hand):
            ax.plot(hand[0, 0], hand[0, 1], "s", color="tab:green", label="start")
            ax.plot(hand[-1, 0], hand[-1, 1], "x", color="tab:red", ms=8, label="end")
        ax.set_xlabel(f"x ({unit})")
        ax.set_ylabel(f"y ({unit})")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    else:
        ax = fig.add_subplot(projection="3d")
        ax.plot(hand[:, 0], hand[:, 1], hand[:, 2], color=PATH_COLOR, lw=0.8, label="hand path")
        if traced.any():
            ax.plot(hand[traced, 0], hand[traced, 1], hand[traced, 2], ".", color=TRACE_COLOR, ms=5,
                    label=TRACE_LABEL)
        ax.set_xlabel(f"x ({unit})")
        ax.set_ylabel(f"y ({unit})")
        ax.set_zlabel(f"z ({unit})")
    ax.set_title(f"Hand trace of {rec.arm_name}, dt = {rec.dt:g} s")
    ax.legend(loc="best", fontsize="small")
    return fig


def run_figures(rec: Recording) -> list[Figure]:
    """What ``Plot()`` shows: one figure per joint, then the trace."""
    return [*joint_figures(rec), trace_figure(rec)]


def save(fig: Figure, path: str | Path, workdir: str | Path, what: str = "JointLang") -> Path:
    """Write ``fig`` by the write rule (``files.write_file``), in the format its suffix names
    (as ``savefig`` does: no suffix is ``.png``); the path written."""
    path = str(path)
    suffix = PurePosixPath(path).suffix
    if not suffix:
        path, suffix = path + ".png", ".png"
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format=suffix[1:].lower())
    except ValueError:
        raise JointLangRuntimeError(f"cannot write '{path}': '{suffix}' is not a picture format",
                                    hint="name the file like 'out.png'") from None
    return write_file(path, buffer.getvalue(), workdir, what=what)

