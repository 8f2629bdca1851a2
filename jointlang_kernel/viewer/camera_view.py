"""``%camera``: the camera's current picture beside the live 3D view, and under the cell.

Every live ``%view`` panel of the robot shows the picture in the camera pane
next to its canvas (the widget's ``camera_png`` trait: PNG bytes, one binary
buffer; its refresh button asks for a fresh picture, and the panel retakes it
when a run ends or the table changes).  Under the cell goes a
stored picture -- the figure with u/v axes as ``image/png`` and as
``text/html`` -- so a saved notebook, ``nbconvert`` and a page without a live
view still show it.  While a live view shows the picture beside it, the view's
style sheet hides that duplicate (only its caption stays); without a live view
it is the picture itself.
"""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass, field

import numpy as np

from jointlang_kernel.robot.camera import picture_now

from .live import live_panels
from .markup import text

STORED_CLASS = "jointlang-stored-camera"
BESIDE_VIEW_CLASS = "jointlang-camera-beside-view"  # the live view's style hides these pictures


@dataclass(frozen=True)
class CameraPicture:
    """What the camera sees at one moment: the pixels and the line that says when."""

    rgb: np.ndarray      # (rows, cols, 3) uint8, row 1 at the top
    caption: str

    _encoded: dict = field(default_factory=dict, compare=False, repr=False)  # each PNG, made once

    def png(self) -> bytes:
        """The pixels themselves as PNG (one pixel per camera pixel; the same bytes every time),
        encoded once however many panes show it, without matplotlib."""
        if "pixels" not in self._encoded:
            from PIL import Image

            buffer = io.BytesIO()
            Image.fromarray(self.rgb, "RGB").save(buffer, format="png")
            self._encoded["pixels"] = buffer.getvalue()
        return self._encoded["pixels"]

    def figure_png(self) -> bytes:
        """The picture on u/v axes (as ImShow shows an image), PNG bytes: the one matplotlib figure."""
        if "figure" in self._encoded:
            return self._encoded["figure"]
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        from jointlang_kernel.robot.vision import rgb_figure

        figure = rgb_figure(self.rgb, self.caption)
        FigureCanvasAgg(figure)
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", bbox_inches="tight", metadata={"Software": None})
        self._encoded["figure"] = buffer.getvalue()
        return self._encoded["figure"]


def take_picture(robot) -> CameraPicture:
    """The camera's picture of the table, the things and the arm as they are now."""
    rgb = picture_now(robot.workspace, robot.arm, robot.q)
    rows, cols = rgb.shape[:2]
    return CameraPicture(rgb, f"camera at t = {robot.time:g} s ({cols} \u00d7 {rows} px)")


class StoredCamera:
    """The under-the-cell output of ``%camera`` (a mime bundle IPython displays)."""

    def __init__(self, picture: CameraPicture, *, beside_view: bool) -> None:
        self.picture = picture
        self.beside_view = beside_view

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        png = base64.b64encode(self.picture.figure_png()).decode("ascii")
        label = text(self.picture.caption)
        classes = STORED_CLASS + (f" {BESIDE_VIEW_CLASS}" if self.beside_view else "")
        return {
            "image/png": png,
            "text/html": (f'<figure class="{classes}" style="margin: 4px 0">'
                          f'<img src="data:image/png;base64,{png}" alt="{label}">'
                          f'<figcaption style="font-size: 12px; opacity: 0.8">{label}</figcaption></figure>'),
            "text/plain": self.picture.caption,
        }


def show_camera(session) -> StoredCamera:
    """Take the picture, put it beside every live view of the session's robot, and return what
    goes under the cell."""
    picture = take_picture(session.robot)
    panels = live_panels(session.robot)
    for panel in panels:
        panel.show_camera(picture)
    return StoredCamera(picture, beside_view=bool(panels))
