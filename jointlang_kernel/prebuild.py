"""What a student's first kernel would build, built once for an image: ``python -m jointlang_kernel.prebuild``.

``python -m jointlang_kernel.prebuild [FOLDER]`` runs where an image is built (``binder/postBuild``),
as the user who owns the installation: it writes the parser tables, matplotlib's font list and the 3D view's compressed bundle into
the installation's shared read-only cache (:mod:`jointlang_kernel.shared_cache`; FOLDER overrides
where), readable by all and writable by none but that user, and fails when a kernel would not
trust what it wrote.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from jointlang_kernel.lang.parser import write_tables
from jointlang_kernel.shared_cache import ENV_VAR, FONT_LISTS, shared_dir, trusted


def write_font_lists(folder: Path) -> list[Path]:
    """matplotlib's font list of this system, built by matplotlib itself in a process of its own
    (matplotlib reads its cache folder once, at its first import), copied into ``folder``."""
    with tempfile.TemporaryDirectory(prefix="jointlang-fontlist-") as scratch:
        subprocess.run([sys.executable, "-c", "import matplotlib.font_manager"], check=True,
                       env=dict(os.environ, MPLCONFIGDIR=scratch))
        built = sorted(Path(scratch).glob("fontlist-v*.json"))
        if not built:
            raise OSError("matplotlib wrote no font list")
        folder.mkdir(parents=True, exist_ok=True)
        return [Path(shutil.copy(path, folder / path.name)) for path in built]


def prebuild(folder: Path) -> list[Path]:
    """Write the shared cache into ``folder``; the files written."""
    folder.mkdir(parents=True, exist_ok=True)
    from jointlang_kernel.viewer.widget import write_shared_bundle  # meshcat's, where it is installed

    written = [Path(write_tables(folder)), *write_font_lists(folder / FONT_LISTS), write_shared_bundle(folder)]
    for path in {folder, folder / FONT_LISTS, *(p.parent for p in written)}:
        path.chmod(0o755)
    for path in written:
        path.chmod(0o644)
    return written


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] in (["-h"], ["--help"]) or len(args) > 1:
        print(__doc__.strip())
        return 0 if args[:1] in (["-h"], ["--help"]) else 2
    folder = Path(args[0]) if args else shared_dir()
    written = prebuild(folder.resolve())
    refused = [p for p in written if not trusted(p)]
    for path in written:
        print(f"wrote {path}")
    if refused:
        print(f"a kernel would not use {', '.join(map(str, refused))}: a folder above it is writable by "
              "others than root and its owner", file=sys.stderr)
        return 1
    if args and folder.resolve() != shared_dir().resolve():
        print(f"kernels read it with {ENV_VAR}={folder.resolve()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
