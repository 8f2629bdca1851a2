"""The anywidget that carries meshcat commands over the kernel's own comm channel.

No meshcat server, no port, and nothing the view needs travels over the
kernel's shell channel, which is not served while a cell runs: every widget
carries meshcat's viewer bundle, gzip-compressed, in its state (one binary
buffer of its ``comm_open``; the browser inflates it with
``DecompressionStream`` and injects it once per page), and each message of
packed commands names the state key of every command, so the model in the
browser keeps the current scene itself and a view rendered at any time -- in
a cell that is still running, a second output of the same model -- is drawn
without asking the kernel.  A view of a model the page restored from the kernel
(a reloaded page, a second tab) has no such history and reports ``ready``; the
kernel then replays its window's state when it is next idle.

Messages from the browser: ``{"type": "ready"}`` (a view with no history of the
scene), ``{"type": "camera"}`` (the camera pane's refresh button), ``{"type":
"model"}`` (a page made the model) and ``{"type": "drawing", "id": n}`` (a view of
it draws, in answer to the kernel's ``{"type": "run", "id": n}`` at the end of the
``%view`` that shows it and before a paced run; these two are also heard by
:mod:`.side_lane` as they arrive, while a cell runs); any other is refused
(:mod:`.browser_input` says so in the panel).
"""

from __future__ import annotations

import gzip
import threading
import time
import uuid
from functools import lru_cache
from pathlib import Path
from typing import Callable

import anywidget
import traitlets

from ..resources import cached_bytes, widgets_dir
from ..shared_cache import shared_file
from . import side_lane
from .browser_input import BrowserInputError
from .window import MeshcatWindow

LANE_MESSAGES = ("model", "drawing")


def _lane_content(data) -> dict | None:
    """The content of a custom message the lane hears (``model``, ``drawing``), else None."""
    content = data.get("content") if isinstance(data, dict) and data.get("method") == "custom" else None
    return content if isinstance(content, dict) and content.get("type") in LANE_MESSAGES else None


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


def _gzip_name_and_check() -> tuple[str, Callable[[bytes], bool]]:
    """The cache file name of the compressed bundle (meshcat's version, the bundle's size and
    mtime) and a check that a copy is whole (gzip's last 4 bytes: the size mod 2**32)."""
    from importlib.metadata import PackageNotFoundError, version

    stat = (_dist() / "main.min.js").stat()
    try:
        release = version("meshcat")
    except PackageNotFoundError:
        release = "unknown"

    def whole(data: bytes) -> bool:
        return data[:2] == b"\x1f\x8b" and int.from_bytes(data[-4:], "little") == stat.st_size % 2**32

    return f"meshcat-{release}-{stat.st_size}-{stat.st_mtime_ns}.js.gz", whole


def _compress_bundle() -> bytes:
    return gzip.compress(meshcat_bundle(), compresslevel=9, mtime=0)


@lru_cache(maxsize=1)
def meshcat_bundle_gzip() -> bytes:
    """The bundle gzip-compressed (about a quarter of its size), with fixed bytes (no timestamp).
    Level 9 takes some 50 ms, so the compressed copy is read from the installation's shared
    cache (:mod:`jointlang_kernel.prebuild` writes it there) or else kept in the per-user cache;
    a copy that is not whole is made again."""
    name, whole = _gzip_name_and_check()
    shared = shared_file(name)
    if shared is not None:
        try:
            data = shared.read_bytes()
            if whole(data):
                return data
        except OSError:
            pass
    return cached_bytes(name, _compress_bundle, whole)


def write_shared_bundle(folder: Path) -> Path:
    """Write the compressed bundle into the shared cache ``folder`` (an image's build); its path."""
    name, _ = _gzip_name_and_check()
    path = folder / name
    path.write_bytes(_compress_bundle())
    return path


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

    height = traitlets.Int(420, help="Height of the 3D canvas in pixels.").tag(sync=True)
    overlay = traitlets.Unicode("", help="Message shown over the arm (a limit trip); '' hides it.").tag(sync=True)
    camera_png = traitlets.Bytes(
        b"", help="The camera picture shown beside the canvas, PNG bytes (one binary buffer); empty: no pane.",
    ).tag(sync=True)
    camera_caption = traitlets.Unicode("", help="The line under the camera picture (when it was taken).").tag(sync=True)
    _bundle_gz = traitlets.Bytes(
        b"", help="meshcat's viewer bundle, gzip-compressed: every view can start without the kernel's help.",
    ).tag(sync=True)
    _key = traitlets.Unicode(
        "", help="Names the model's scene store on the page (the module's code is shared by every model).",
    ).tag(sync=True)

    a_page_answered = threading.Event()  # a page made the model of some view of this kernel

    def __init__(self, window: MeshcatWindow | None = None, **kwargs) -> None:
        kwargs.setdefault("_bundle_gz", meshcat_bundle_gzip())
        kwargs.setdefault("_key", f"jointlang-view-{uuid.uuid4().hex}")
        super().__init__(**kwargs)
        self.window = window if window is not None else MeshcatWindow()
        self.window.keyed_sink = self._send_commands
        # called when a view's refresh button asks for a fresh camera picture
        self.camera_requested: Callable[[], None] | None = None
        self.front_end_seen = threading.Event()  # a page made this model (heard even while a cell runs)
        self._drawing: tuple[int, threading.Event] | None = None
        self.opened = time.monotonic()  # when the model went to the pages (its comm_open)
        self.has_lane = side_lane.route(self, self._hear)

    def _hear(self, data) -> None:
        """A message on its way to the kernel (any thread): a page made the model, a view draws."""
        content = _lane_content(data)
        if content is None:
            return
        self.front_end_seen.set()
        ArmViewWidget.a_page_answered.set()
        asked = self._drawing
        if content["type"] == "drawing" and asked is not None and content.get("id") == asked[0]:
            asked[1].set()

    def ask_drawing(self, run_id: int, drawing: threading.Event) -> None:
        """Ask the pages whether a view of this model draws; ``drawing`` is set when one answers."""
        self._drawing = (run_id, drawing)
        self.send({"type": "run", "id": run_id})

    def _send_commands(self, packed: list[bytes], keys: list) -> None:
        self.send({"type": "commands", "keys": keys}, buffers=packed)

    def replay(self) -> None:
        """Send the whole current state again (to a view whose model has no history of it)."""
        keys, state = self.window.replay_keyed()
        if state:
            self.send({"type": "commands", "keys": keys, "replay": True}, buffers=state)

    def _handle_custom_msg(self, content, buffers) -> None:
        self._on_front_end_message(self, content, buffers)

    def _on_front_end_message(self, _widget, content, _buffers) -> None:
        """A message of the view in the browser (a refusal raises, for the panel to show)."""
        kind = content.get("type") if isinstance(content, dict) else None
        if kind == "ready":
            self.replay()
        elif kind in LANE_MESSAGES:
            self._hear({"method": "custom", "content": content})
        elif kind == "camera":
            if self.camera_requested is not None:
                self.camera_requested()
        else:
            raise BrowserInputError(f"the 3D view got a message it does not understand: type {kind!r}")
