"""The installation's read-only cache: what a student's first kernel would otherwise build.

A first kernel builds lark's parser tables, matplotlib's font list and the 3D view's compressed
meshcat bundle into the student's own cache, over a second on a small machine.  An image build
runs ``python -m jointlang_kernel.prebuild`` once, which writes them into
``<sys.prefix>/share/jointlang/cache`` (or ``$JOINTLANG_SHARED_CACHE``); a kernel then reads the
tables and the bundle from there, and copies the font list into the student's matplotlib cache
before matplotlib is first imported.

A file there is used only when it and every folder above it belong to root or to this user and
nobody else may write them (a folder with the sticky bit, like /tmp, may be shared): the tables
are a pickle, the font list names the files FreeType opens and the bundle is script every page of
a view runs, so another user must not be able to plant any of them.
"""

from __future__ import annotations

import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

ENV_VAR = "JOINTLANG_SHARED_CACHE"
FONT_LISTS = "matplotlib"   # the folder of matplotlib's font lists inside the shared cache


def shared_dir() -> Path:
    """Where the installation's shared cache is (it may not exist)."""
    return Path(os.environ.get(ENV_VAR) or Path(sys.prefix) / "share" / "jointlang" / "cache")


def _safe(info: os.stat_result, folder: bool) -> bool:
    if info.st_uid not in (0, os.getuid()):
        return False
    others_may_write = info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
    return not others_may_write or (folder and bool(info.st_mode & stat.S_ISVTX) and info.st_uid == 0)


def trusted(path: Path) -> bool:
    """Whether ``path`` is a regular file that only root or this user can have written or replaced."""
    try:
        real = Path(os.path.realpath(path))
        info = os.stat(real)
        if not stat.S_ISREG(info.st_mode) or not _safe(info, folder=False):
            return False
        return all(_safe(os.stat(folder), folder=True) for folder in real.parents)
    except OSError:
        return False


def shared_file(name: str) -> Path | None:
    """The shared cache's file ``name``, if it is there and trusted."""
    path = shared_dir() / name
    return path if trusted(path) else None


def matplotlib_cache_dir() -> Path | None:
    """The folder matplotlib reads its font list from, by matplotlib's own rule on Linux
    (``$MPLCONFIGDIR``, else ``$XDG_CACHE_HOME/matplotlib``, else ``~/.cache/matplotlib``);
    None elsewhere, where the rule differs and no font list is copied."""
    if not sys.platform.startswith(("linux", "freebsd")):
        return None
    if os.environ.get("MPLCONFIGDIR"):
        return Path(os.environ["MPLCONFIGDIR"])
    try:
        return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "matplotlib"
    except RuntimeError:    # no home directory
        return None


def seed_font_list() -> None:
    """Copy the shared font lists into this user's matplotlib cache where it has none, so that
    matplotlib's first import reads a list instead of scanning every font of the system.  Costs a
    few ``stat`` calls when there is nothing to copy; any failure leaves matplotlib to build its own."""
    source = shared_dir() / FONT_LISTS
    try:
        lists = sorted(source.glob("fontlist-v*.json"))
    except OSError:
        return
    target = matplotlib_cache_dir() if lists else None
    if target is None:
        return
    for font_list in lists:
        if (target / font_list.name).exists() or not trusted(font_list):
            continue
        copy = None
        try:
            target.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=target, prefix=".fontlist-", delete=False) as copy:
                with open(font_list, "rb") as original:
                    shutil.copyfileobj(original, copy)
            os.replace(copy.name, target / font_list.name)   # whole or not at all, if two kernels race
        except OSError:
            if copy is not None:
                Path(copy.name).unlink(missing_ok=True)
            return
