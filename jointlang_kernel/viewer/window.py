"""The meshcat window: packs commands as meshcat does and keeps what a late view must show.

``meshcat.Visualizer(window=MeshcatWindow(...))`` builds scenes with meshcat's
ordinary API; instead of a ZMQ socket, each command is packed into the bytes
meshcat's websocket carries (``umsgpack.packb(command.lower())``'s, by :mod:`.packing`) and
handed to a *sink* -- the widget's comm, or a recorder in tests.  Commands are
grouped into one message per :meth:`batch`, so a tick of a live run costs one
comm message however many objects move.  The window also keeps the latest
command per object path and property, so a view rendered later (or a second
view of the same widget) is rebuilt exactly by :meth:`replay`.  A *keyed sink*
also receives each command's state key, so a browser can keep the same state
without the kernel's help.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Callable, Iterator

import numpy as np
import umsgpack

from .packing import pack

Sink = Callable[[list[bytes]], None]
StateKey = tuple[str, str, str]
KeyedSink = Callable[[list[bytes], list], None]


def _state_key(lowered: dict) -> tuple[str, str, str] | None:
    """What a command overwrites: a later command with the same key replaces it."""
    kind = lowered.get("type")
    path = lowered.get("path", "")
    if kind == "set_object":
        return ("set_object", path, "")
    if kind == "set_transform":
        return ("set_transform", path, "")
    if kind == "set_property":
        return ("set_property", path, str(lowered.get("property", "")))
    if kind == "set_animation":
        return ("set_animation", "", "")
    if kind == "delete":
        return ("delete", path, "")
    return None


def _under(path: str, prefix: str) -> bool:
    return path == prefix or path.startswith(prefix.rstrip("/") + "/")


class MeshcatWindow:
    """A meshcat window whose transport is a function taking a list of packed commands."""

    def __init__(self, sink: Sink | None = None, keyed_sink: KeyedSink | None = None) -> None:
        self._sink = sink
        self.keyed_sink = keyed_sink
        self._state: dict[StateKey, bytes] = {}
        self._batch: list[tuple[bytes, StateKey | None]] | None = None
        self.messages_sent = 0
        self.bytes_sent = 0

    # -- meshcat's window interface -------------------------------------------------
    def send(self, command) -> None:
        """Pack one meshcat command (anything with ``lower()``), remember it, send it."""
        lowered = command.lower()
        packed = pack(lowered)
        key = _state_key(lowered)
        self._remember(key, packed)
        if self._batch is not None:
            self._batch.append((packed, key))
        else:
            self._emit([(packed, key)])

    # -- batching ---------------------------------------------------------------------
    @contextmanager
    def batch(self) -> Iterator[None]:
        """Send every command issued inside the block as one message (nested blocks join the outer one)."""
        outer = self._batch is None
        if outer:
            self._batch = []
        try:
            yield
        finally:
            if outer:
                pending, self._batch = self._batch, None
                if pending:
                    self._emit(pending)

    # -- replay -----------------------------------------------------------------------
    def replay(self) -> list[bytes]:
        """The packed commands that rebuild the current state in a fresh viewer, in order."""
        return list(self._state.values())

    def replay_keyed(self) -> tuple[list, list[bytes]]:
        """(state keys, packed commands) of :meth:`replay`, for a keyed sink."""
        return [list(k) for k in self._state], list(self._state.values())

    def clear(self) -> None:
        """Forget the remembered state (the scene is being rebuilt from scratch)."""
        self._state.clear()

    @property
    def sink(self) -> Sink | None:
        return self._sink

    @sink.setter
    def sink(self, sink: Sink | None) -> None:
        self._sink = sink

    # -- internals --------------------------------------------------------------------
    def _remember(self, key: StateKey | None, packed: bytes) -> None:
        if key is None:
            return
        if key[0] == "delete":
            prefix = key[1]
            for old in [k for k in self._state if k[1] and _under(k[1], prefix)]:
                del self._state[old]
        self._state.pop(key, None)
        self._state[key] = packed

    def _emit(self, commands: list[tuple[bytes, StateKey | None]]) -> None:
        packed = [p for p, _ in commands]
        self.messages_sent += 1
        self.bytes_sent += sum(len(p) for p in packed)
        if self._sink is not None:
            self._sink(packed)
        if self.keyed_sink is not None:
            self.keyed_sink(packed, [list(k) if k is not None else None for _, k in commands])


def decode(packed: bytes) -> dict:
    """A packed meshcat command as a dict; float32 matrices (ext 0x17) become numpy arrays."""

    def ext(code: int, data: bytes):
        if code == 0x17:
            return np.frombuffer(data, dtype=np.float32)
        if code == 0x16:
            return np.frombuffer(data, dtype=np.uint32)
        return umsgpack.Ext(code, data)

    return umsgpack.unpackb(packed, ext_handlers={c: (lambda e, c=c: ext(c, e.data)) for c in (0x16, 0x17)})
