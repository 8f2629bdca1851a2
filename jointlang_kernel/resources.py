"""Where the data files shipped with the package live.

In a wheel, ``arms/`` and ``widgets/`` are copied into the package; in a source
checkout (editable install, tests run from the repository) they sit beside it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

_PACKAGE = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    inside = _PACKAGE / name
    if inside.is_dir():
        return inside
    return _PACKAGE.parent / name


def arms_dir() -> Path:
    """The folder holding the shipped arm models (``*.toml``)."""
    return _data_dir("arms")


def widgets_dir() -> Path:
    """The folder holding the viewer's front-end sources."""
    return _data_dir("widgets")


def user_cache_dir() -> Path | None:
    """The per-user cache folder (``$XDG_CACHE_HOME/jointlang``, else ``~/.cache/jointlang``), made when
    missing; ``None`` when it cannot be written (then nothing is cached).  Not the shared temp dir,
    whose files another user could plant."""
    import os

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "jointlang"
    try:
        base.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return base if os.access(base, os.W_OK) else None


def cached_bytes(name: str, make: Callable[[], bytes], valid: Callable[[bytes], bool] = bool) -> bytes:
    """The bytes of the per-user cache file ``name`` when it exists and ``valid`` accepts them, else
    ``make()``'s, written there atomically (a temporary file renamed over it, so that two kernels
    starting together never read half a file).  ``name`` must say everything the bytes depend on.
    Without a writable cache folder, ``make()`` every time."""
    import os
    import tempfile

    base = user_cache_dir()
    if base is None:
        return make()
    path = base / name
    try:
        data = path.read_bytes()
        if valid(data):
            return data
    except OSError:
        pass
    data = make()
    try:
        fd, tmp = tempfile.mkstemp(dir=base, prefix=f".{name}.")
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(data)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass  # a full or read-only disk: the bytes are still right, only not kept
    return data
