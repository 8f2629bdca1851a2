"""The anywidget that carries meshcat commands over the kernel's own comm channel.

No meshcat server, no port: the front end (``widgets/arm_view.js``) asks for the
viewer bundle of the installed ``meshcat`` package over the comm, injects it
once, and applies the packed commands this widget sends as binary buffers.
When a view reports ``ready`` the widget replays its window's state, so a view
opened after the scene was built -- or re-rendered when a notebook is reopened
-- still shows the arm in its current pose.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

import anywidget
import traitlets

from ..resources import widgets_dir
from .window import MeshcatWindow


def _dist() -> Path:
    """meshcat's built viewer (``meshcat/viewer/dist``) inside the installed package."""
    import importlib.util

    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        from ..errors import JointLangError

        raise JointLangError(
            "the 3D view needs the 'meshcat' package, which is not installed",
            hint="install it with 'pip install meshcat'",
        )
    return Path(list(spec.submodule_search_locations)[0]) / "viewer" / "dist"


@lru_cache(maxsize=1)
def meshcat_bundle() -> bytes:
    """The meshcat viewer bundle shipped inside the installed ``meshcat`` package."""
    return (_dist() / "main.min.js").read_bytes()


def bundle_licenses() -> str:
    """The license notices of the third-party code in the bundle (kept with every copy of it)."""
    notice = _dist() / "main.min.js.LICENSE.txt"
    meshcat_license = _dist().parent / "LICENSE"
    parts = [p.read_text(encoding="utf-8", errors="replace") for p in (meshcat_license, notice) if p.is_file()]
    return "\n".join(parts)


class ArmViewWidget(anywidget.AnyWidget):
    """A meshcat viewer in a notebook output, fed by a :class:`MeshcatWindow`."""

    _esm = widgets_dir() / "arm_view.js"
    _css = widgets_dir() / "arm_view.css"

    height = traitlets.Int(420).tag(sync=True)
    overlay = traitlets.Unicode("").tag(sync=True)
    # The first widget of a kernel carries the viewer bundle in its state, so a view shown by a
    # cell that is still running (the kernel cannot answer the bundle request) starts at once.
    _bundle = traitlets.Bytes(b"").tag(sync=True)
    # Names the model on the page, where commands that arrive before its first view are kept.
    _key = traitlets.Unicode("").tag(sync=True)
    _bundle_shipped = False
    _count = 0

    def __init__(self, window: MeshcatWindow | None = None, **kwargs) -> None:
        ArmViewWidget._count += 1
        kwargs.setdefault("_key", f"jointlang-view-{os.getpid()}-{ArmViewWidget._count}")
        if not ArmViewWidget._bundle_shipped:
            kwargs.setdefault("_bundle", meshcat_bundle())
            ArmViewWidget._bundle_shipped = True
        super().__init__(**kwargs)
        self.window = window if window is not None else MeshcatWindow()
        self.window.sink = self._send_commands
        self.views_ready = 0
        self.on_msg(self._on_front_end_message)

    def _send_commands(self, packed: list[bytes]) -> None:
        self.send({"type": "commands"}, buffers=packed)

    def replay(self) -> None:
        """Send the whole current state again (to a view that has just appeared)."""
        state = self.window.replay()
        if state:
            self.send({"type": "commands", "replay": True}, buffers=state)

    def _on_front_end_message(self, _widget, content, _buffers) -> None:
        kind = content.get("type") if isinstance(content, dict) else None
        if kind == "bundle":
            self.send({"type": "bundle"}, buffers=[meshcat_bundle()])
        elif kind == "ready":
            self.views_ready += 1
            self.replay()
