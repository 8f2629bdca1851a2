"""The stored picture of a view, written as SVG: the arm at a pose from above (x, y) and -- when it
leaves its base plane -- from the side (x, z), with its run, the sheet and the table's things.

Not drawn with matplotlib: importing it (figure, Agg backend) and drawing one figure took about two
thirds of the ~1.1 s of kernel CPU a ``%view`` cost, and the picture is redrawn at the end of every
run; this writer puts a few hundred elements in a string in milliseconds.  It draws what that
figure drew, in the colours and legend of ``Plot()``'s trace figure (``robot/trace_style.py``):
grid and ticks, the sheet, the things, the hand (or pen) path, the links (from each frame's origin
along its z by d, then along the next x by a, as the 3D view builds them), the joints, the trace
dots, the ink, the hand's ring and the held thing over it.

Every element carries a class naming what it is ("links", "joints", "hand", "path", "trace", "ink",
"paper", "thing{id}") and each view its frame in arm units (``data-frame="x0 x1 y0 y1"``) beside its
axes box in pixels, so the geometry can be read back.  Coordinates are pixels with two decimals,
non-finite points are left out, and every string is escaped: the same arm, pose, run and things
give the same bytes.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..robot.trace_style import INK_COLOR, PAPER_EDGE, PAPER_FACE, PATH_COLOR, TRACE_COLOR, TRACE_LABEL, runs
from .markup import text as escaped

LINK_COLOR = "#e0662a"
JOINT_COLOR = "#3a3f4b"
HAND_COLOR = "#d7263d"
GRID_COLOR = "#dddddd"
MARGIN = 0.06  # of the framed span, around the arm's reach and the table's things

VIEW_SIZE = 288          # px: each view's square (two side by side: 576 x 288)
PT = 80 / 72             # px per point: the sizes of the figure this replaces (80 dpi)
FONT = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif"
TITLE_TOP, AXES_TOP = 15.0, 42.0
TICK_FONT, TITLE_FONT, VIEW_TITLE_FONT, LEGEND_FONT = 7 * PT, 10 * PT, 9 * PT, 6 * PT
_XML_ILLEGAL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


# -- what is framed -------------------------------------------------------------------
def link_points(arm, q) -> np.ndarray:
    """(2n+1, 3): the arm's skeleton as the 3D view builds it -- from each frame's origin along
    its z axis by the link's d (plus a prismatic joint's value), then along the next x axis by a."""
    frames = arm.frames(q)
    points = [frames[0, :3, 3]]
    for i, joint in enumerate(arm.joints):
        d = joint.d + (0.0 if joint.revolute else float(q[i]))
        points.append(frames[i, :3, 3] + d * frames[i, :3, 2])
        points.append(frames[i + 1, :3, 3])
    return np.array(points)


def _footprint(thing) -> np.ndarray:
    """The corners (x, y) of a thing's outline seen from above (a cylinder as a 32-gon)."""
    x, y, _ = thing.position
    if thing.shape == "cylinder":
        angles = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        return np.column_stack([x + thing.size[0] * np.cos(angles), y + thing.size[0] * np.sin(angles)])
    w, l, _ = thing.size
    yaw = np.radians(thing.yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[-w, -l], [w, -l], [w, l], [-w, l]]) / 2
    return corners @ np.array([[c, s], [-s, c]]) + [x, y]


def _outline(thing, axis_b: int) -> np.ndarray:
    """A thing's outline from above (axis_b 1) or its extent from the side (axis_b 2)."""
    outline = _footprint(thing)
    if axis_b == 2:
        lo, hi = outline[:, 0].min(), outline[:, 0].max()
        z0, z1 = thing.position[2], thing.position[2] + thing.height
        outline = np.array([[lo, z0], [hi, z0], [hi, z1], [lo, z1]])
    return outline


def _paper_corners(paper) -> np.ndarray:
    w, h = paper.extent
    o, u, v = (np.asarray(x, dtype=float) for x in (paper.origin, paper.u, paper.v))
    return np.array([o, o + w * u, o + w * u + h * v, o + h * v])


def _paper_outline(paper, axis_b: int) -> np.ndarray:
    corners = _paper_corners(paper)
    if axis_b == 1:
        return corners[:, [0, 1]]
    return np.array([[corners[:, 0].min(), corners[:, 2].min()], [corners[:, 0].max(), corners[:, 2].max()]])


def _thing_color(thing) -> str:
    return "#%02x%02x%02x" % tuple(int(c) for c in thing.color)


def picture_limits(arm, q, recording, things=()) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The frame of each view, ((x0, x1), (y0, y1)) from above then ((x0, x1), (z0, z1)) from the
    side: the arm's reach (a disc round the base; from the side, its lowest and highest point),
    the pose, the run, the sheet and the table's things, with a margin."""
    from .scene import arm_reach  # the 3D view's module (meshcat's geometry), needed only here

    radius, z_low, z_high = arm_reach(arm)
    points = [link_points(arm, q)]
    if recording is not None and len(recording):
        points.append(np.asarray(recording.hand))
    if arm.paper is not None:
        points.append(_paper_corners(arm.paper))
    cloud = np.vstack(points)
    cloud = cloud[np.isfinite(cloud).all(axis=1)]
    if not len(cloud):
        cloud = np.zeros((1, 3))
    top_lo = np.minimum(cloud[:, :2].min(axis=0), [-radius, -radius])
    top_hi = np.maximum(cloud[:, :2].max(axis=0), [radius, radius])
    side_lo = np.array([top_lo[0], min(z_low, cloud[:, 2].min())])
    side_hi = np.array([top_hi[0], max(z_high, cloud[:, 2].max())])
    for thing in things:
        top, side = _outline(thing, 1), _outline(thing, 2)
        top_lo, top_hi = np.minimum(top_lo, top.min(axis=0)), np.maximum(top_hi, top.max(axis=0))
        side_lo, side_hi = np.minimum(side_lo, side.min(axis=0)), np.maximum(side_hi, side.max(axis=0))
    side_lo[0], side_hi[0] = top_lo[0], top_hi[0]
    limits = []
    for lo, hi in ((top_lo, top_hi), (side_lo, side_hi)):
        pad = MARGIN * max(float((hi - lo).max()), 1e-9)
        limits.append(((float(lo[0] - pad), float(hi[0] + pad)), (float(lo[1] - pad), float(hi[1] + pad))))
    return limits


def picture_views(arm, q, recording, limits) -> list[tuple[int, str]]:
    """(the axis drawn upwards, the title) of each view: from above, and from the side when the arm,
    at the pose or along its run, leaves its base plane (or twists out of it)."""
    skeleton = link_points(arm, q)
    ran = recording is not None and len(recording) > 0
    z = np.concatenate([skeleton[:, 2], np.asarray(recording.hand)[:, 2] if ran else []])
    z = z[np.isfinite(z)]
    spread = float(np.ptp(z)) if len(z) else 0.0
    views = [(1, "from above (x, y)")]
    if spread > 1e-3 * (limits[0][0][1] - limits[0][0][0]) or any(abs(j.alpha) > 1e-9 for j in arm.joints):
        views.append((2, "from the side (x, z)"))
    return views


# -- numbers and text -----------------------------------------------------------------
def _n(value: float, digits: int = 2) -> str:
    """A finite number with at most ``digits`` decimals, no trailing zeros, never ``-0``."""
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _text(value: object) -> str:
    """Text for the SVG: escaped (markup.text) and without the characters XML forbids."""
    return escaped(_XML_ILLEGAL.sub("", str(value)))


def _ticks(lo: float, hi: float, pixels: float) -> tuple[list[float], int]:
    """Round values inside [lo, hi] about every 30 px, at least two (steps of 1, 2, 2.5 or 5 times a
    power of ten), and the decimals their labels need."""
    raw = (hi - lo) / max(pixels / 30.0, 2.0)
    power = 10.0 ** math.floor(math.log10(raw))
    steps = [m * p for p in (power / 10, power) for m in (1, 2, 2.5, 5)] + [10 * power]
    k = next(i for i, step in enumerate(steps) if step >= raw * (1 - 1e-9))
    while True:
        step = steps[k]
        first, last = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
        if last - first >= 1 or k == 0:
            break
        k -= 1
    mantissa = step / 10.0 ** math.floor(math.log10(step) + 1e-9)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) + (1 if abs(mantissa - 2.5) < 1e-9 else 0)
    return [i * step for i in range(first, last + 1)], decimals


def _text_width(label: str, size: float) -> float:
    return 0.6 * size * len(label)


# -- one view ---------------------------------------------------------------------------
class _Axes:
    """The pixel box of one view and the map from its frame (arm units) into it, equal in x and y."""

    def __init__(self, left: float, top: float, width: float, height: float, frame) -> None:
        (self.x0, self.x1), (self.y0, self.y1) = frame
        self.scale = min(width / (self.x1 - self.x0), height / (self.y1 - self.y0))
        self.width, self.height = self.scale * (self.x1 - self.x0), self.scale * (self.y1 - self.y0)
        self.left = left + (width - self.width) / 2
        self.top = top + (height - self.height) / 2

    def pixels(self, xy: np.ndarray) -> np.ndarray:
        """(k, 2) arm coordinates as (k, 2) pixels, the finite ones only."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        xy = xy[np.isfinite(xy).all(axis=1)]
        return np.column_stack([self.left + (xy[:, 0] - self.x0) * self.scale,
                                self.top + (self.y1 - xy[:, 1]) * self.scale])


def _points(px: np.ndarray) -> str:
    return " ".join(f"{_n(x)},{_n(y)}" for x, y in px)


def _polyline(cls: str, px: np.ndarray, style: str) -> str:
    return f'<polyline class="{cls}" points="{_points(px)}" fill="none" {style}/>'


def _polygon(cls: str, px: np.ndarray, style: str) -> str:
    return f'<polygon class="{cls}" points="{_points(px)}" {style}/>'


def _circles(px: np.ndarray, r: float, style: str) -> list[str]:
    return [f'<circle cx="{_n(x)}" cy="{_n(y)}" r="{_n(r)}" {style}/>' for x, y in px]


def _grid_and_ticks(ax: _Axes) -> list[str]:
    grid, labels = [], []
    xs, x_decimals = _ticks(ax.x0, ax.x1, ax.width)
    ys, y_decimals = _ticks(ax.y0, ax.y1, ax.height)
    bottom, right = ax.top + ax.height, ax.left + ax.width
    for x in xs:
        px = ax.left + (x - ax.x0) * ax.scale
        grid.append(f'<line x1="{_n(px)}" y1="{_n(ax.top)}" x2="{_n(px)}" y2="{_n(bottom)}"/>')
        labels.append(f'<text x="{_n(px)}" y="{_n(bottom + TICK_FONT + 3)}" text-anchor="middle">'
                      f'{_text(_n(x, x_decimals))}</text>')
    for y in ys:
        py = ax.top + (ax.y1 - y) * ax.scale
        grid.append(f'<line x1="{_n(ax.left)}" y1="{_n(py)}" x2="{_n(right)}" y2="{_n(py)}"/>')
        labels.append(f'<text x="{_n(ax.left - 3)}" y="{_n(py + TICK_FONT / 3)}" text-anchor="end">'
                      f'{_text(_n(y, y_decimals))}</text>')
    return [f'<g class="grid" stroke="{GRID_COLOR}" stroke-width="{_n(0.6 * PT)}">', *grid, "</g>",
            f'<g class="ticks" font-size="{_n(TICK_FONT)}" fill="#333333">', *labels, "</g>"]


def _legend(ax: _Axes, entries: list[tuple[str, str]], occupied: np.ndarray) -> list[str]:
    """The legend in the corner of the view where it covers fewest drawn points (upper right first)."""
    swatch, pad, row = 14.0, 4.0, LEGEND_FONT + 3
    width = 3 * pad + swatch + max(_text_width(label, LEGEND_FONT) for _, label in entries)
    height = 2 * pad + row * len(entries) - 3
    corners = [(ax.left + ax.width - width - pad, ax.top + pad), (ax.left + pad, ax.top + pad),
               (ax.left + pad, ax.top + ax.height - height - pad),
               (ax.left + ax.width - width - pad, ax.top + ax.height - height - pad)]

    def covered(corner):
        x, y = corner
        inside = ((occupied[:, 0] >= x) & (occupied[:, 0] <= x + width)
                  & (occupied[:, 1] >= y) & (occupied[:, 1] <= y + height))
        return int(inside.sum())

    x, y = min(corners, key=covered)
    out = [f'<g class="legend" font-size="{_n(LEGEND_FONT)}">',
           f'<rect x="{_n(x)}" y="{_n(y)}" width="{_n(width)}" height="{_n(height)}" rx="2" fill="#ffffff"'
           ' fill-opacity="0.8" stroke="#cccccc" stroke-width="0.8"/>']
    for k, (kind, label) in enumerate(entries):
        cy = y + pad + row * k + LEGEND_FONT / 2
        sx = x + pad
        if kind == "paper":
            out.append(f'<rect class="paper" x="{_n(sx)}" y="{_n(cy - 3)}" width="{_n(swatch)}" height="6"'
                       f' fill="{PAPER_FACE}" stroke="{PAPER_EDGE}" stroke-width="{_n(PT)}"/>')
        elif kind == "trace":
            out.append(f'<circle class="trace" cx="{_n(sx + swatch / 2)}" cy="{_n(cy)}" r="1.6"'
                       f' fill="{TRACE_COLOR}"/>')
        else:
            color, lw = (PATH_COLOR, 0.8) if kind == "path" else (INK_COLOR, 2.0)
            out.append(f'<line class="{kind}" x1="{_n(sx)}" y1="{_n(cy)}" x2="{_n(sx + swatch)}" y2="{_n(cy)}"'
                       f' stroke="{color}" stroke-width="{_n(lw * PT)}"/>')
        out.append(f'<text x="{_n(sx + swatch + pad)}" y="{_n(cy + LEGEND_FONT / 3)}">{_text(label)}</text>')
    out.append("</g>")
    return out


def _axes(frame, left: float) -> _Axes:
    """The view's axes box: as wide as the view less room for the y tick labels it will have."""
    room = 8.0
    for _ in range(2):
        ax = _Axes(left + room, AXES_TOP, VIEW_SIZE - room - 8, VIEW_SIZE - AXES_TOP - 18, frame)
        ys, decimals = _ticks(ax.y0, ax.y1, ax.height)
        room = 8 + max(_text_width(_n(y, decimals), TICK_FONT) for y in ys) if ys else 8.0
    return _Axes(left + room, AXES_TOP, VIEW_SIZE - room - 8, VIEW_SIZE - AXES_TOP - 18, frame)


def _view(arm, q, recording, things, held, axis_b, title, frame, left, with_legend) -> list[str]:
    paper = arm.paper
    ran = recording is not None and len(recording) > 0
    hand = np.asarray(recording.hand, dtype=float) if ran else np.zeros((0, 3))
    ink = np.asarray(recording.ink, dtype=bool) if ran and paper is not None else np.zeros(len(hand), bool)
    traced = np.asarray(recording.traced, dtype=bool) if ran and paper is None else np.zeros(len(hand), bool)
    origins = arm.frames(q)[:, :3, 3]
    plane = [0, axis_b]

    ax = _axes(frame, left)
    numbers = " ".join(f"{v:.9g}" for v in (*frame[0], *frame[1]))
    out = [f'<g class="view" data-view="{"above" if axis_b == 1 else "side"}" data-frame="{numbers}">',
           f'<text class="view-title" x="{_n(ax.left + ax.width / 2)}" y="{_n(ax.top - 6)}"'
           f' text-anchor="middle" font-size="{_n(VIEW_TITLE_FONT)}">{_text(title)}</text>',
           f'<rect class="axes" x="{_n(ax.left)}" y="{_n(ax.top)}" width="{_n(ax.width)}"'
           f' height="{_n(ax.height)}" fill="#ffffff"/>',
           *_grid_and_ticks(ax)]
    entries: list[tuple[str, str]] = []
    occupied = [np.zeros((0, 2))]

    def drawn(px):
        occupied.append(px)
        return px

    if paper is not None:
        out.append(_polygon("paper", drawn(ax.pixels(_paper_outline(paper, axis_b))),
                            f'fill="{PAPER_FACE}" stroke="{PAPER_EDGE}" stroke-width="{_n(PT)}"'))
        entries.append(("paper", "paper"))
    for thing in things:
        if thing.id != held:
            out.append(_polygon(f"thing{thing.id}", drawn(ax.pixels(_outline(thing, axis_b))),
                                f'fill="{_thing_color(thing)}" stroke="#333333" stroke-width="{_n(0.6 * PT)}"'))
    if len(hand):
        out.append(_polyline("path", drawn(ax.pixels(hand[:, plane])),
                             f'stroke="{PATH_COLOR}" stroke-width="{_n(0.8 * PT)}" stroke-linejoin="round"'))
        entries.append(("path", "pen path" if paper is not None else "hand path"))
    out.append(_polyline("links", drawn(ax.pixels(link_points(arm, q)[:, plane])),
                         f'stroke="{LINK_COLOR}" stroke-width="{_n(4 * PT)}" stroke-linecap="round"'
                         ' stroke-linejoin="round"'))
    out += ['<g class="joints">',
            *_circles(drawn(ax.pixels(origins[:-1, plane])), 3 * PT, f'fill="{JOINT_COLOR}"'), "</g>"]
    if traced.any():
        out += ['<g class="trace">', *_circles(drawn(ax.pixels(hand[traced][:, plane])), 1.6,
                                               f'fill="{TRACE_COLOR}"'), "</g>"]
        entries.append(("trace", TRACE_LABEL))
    strokes = runs(ink)
    for a, b in strokes:
        px = drawn(ax.pixels(hand[a:b][:, plane]))
        if b - a == 1:
            out += _circles(px, 1.6, f'class="ink" fill="{INK_COLOR}"')
        else:
            out.append(_polyline("ink", px, f'stroke="{INK_COLOR}" stroke-width="{_n(2 * PT)}"'
                                            ' stroke-linecap="round" stroke-linejoin="round"'))
    if strokes:
        entries.append(("ink", "ink"))
    out += _circles(drawn(ax.pixels(origins[-1:, plane])), 0.5 * math.sqrt(90) * PT,
                    f'class="hand" fill="none" stroke="{HAND_COLOR}" stroke-width="{_n(2 * PT)}"')
    for thing in things:
        if thing.id == held:
            out.append(_polygon(f"thing{thing.id} held", drawn(ax.pixels(_outline(thing, axis_b))),
                                f'fill="{_thing_color(thing)}" fill-opacity="0.85" stroke="#111111"'
                                f' stroke-width="{_n(1.2 * PT)}"'))
    out.append(f'<rect class="frame" x="{_n(ax.left)}" y="{_n(ax.top)}" width="{_n(ax.width)}"'
               f' height="{_n(ax.height)}" fill="none" stroke="#333333" stroke-width="{_n(0.8 * PT)}"/>')
    if with_legend and entries:
        out += _legend(ax, entries, np.vstack(occupied))
    out.append("</g>")
    return out


def picture_svg(arm, q, recording, things=(), held: int = 0) -> str:
    """The arm at pose ``q`` with the run and the table's ``things`` as an SVG document: from above
    (x, y) and -- when the arm leaves its base plane -- from the side (x, z), the legend (in the first
    view, an entry for each kind of thing drawn) and the title ``"{arm} ({unit})"``; the held thing
    (id ``held``) is drawn over the hand's ring."""
    limits = picture_limits(arm, q, recording, things)
    views = picture_views(arm, q, recording, limits)
    width, height = VIEW_SIZE * len(views), VIEW_SIZE
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="jointlang-picture" width="{width}" height="{height}"'
           f' viewBox="0 0 {width} {height}" font-family="{FONT}">',
           f'<rect class="background" width="{width}" height="{height}" fill="#ffffff"/>',
           f'<text class="title" x="{_n(width / 2)}" y="{_n(TITLE_TOP)}" text-anchor="middle"'
           f' font-size="{_n(TITLE_FONT)}">{_text(f"{arm.name} ({arm.length_unit})")}</text>']
    for index, (axis_b, title) in enumerate(views):
        out += _view(arm, q, recording, things, held, axis_b, title, limits[axis_b - 1], index * VIEW_SIZE,
                     with_legend=index == 0)
    out.append("</svg>")
    return "\n".join(out) + "\n"
