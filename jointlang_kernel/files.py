"""The one rule for every file JointLang writes, and the one for every file it reads.

Writing: a file goes only inside the working folder -- a relative name, no ``..``, no ``~``, no
symbolic link on the way (neither a linked folder nor a linked file), folders made only inside it
(and only where the caller asks).  The bytes go to an unnamed file (``O_TMPFILE``) in the target's
folder, are flushed to disk, and only then get the target's name: a full disk, a failed write or
a SIGKILL leaves the old file as it was and no temporary file behind.  Where the file system has no
unnamed files, a temporary name carrying the writer's pid is used, and the next write in that
folder removes the ones whose writer is dead.  The folders are walked with descriptors opened
without following links, so a link swapped in after the check is refused too.

Reading: regular files only (not a device such as ``/dev/zero``, a FIFO or a folder), at most
:data:`MAX_READ_BYTES`, UTF-8; TOML nested at most :data:`MAX_TOML_DEPTH` levels.  Numbers in arm
and scene files are at most :data:`MAX_MAGNITUDE` in size.  Every refusal is a JointLang error
naming the file.
"""

from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path, PurePosixPath

from jointlang_kernel.errors import JointLangError, JointLangRuntimeError

MAX_READ_BYTES = 4 * 1024 * 1024   # an arm, a scene or a program; the largest shipped file is under 10 KB
MAX_TOML_DEPTH = 8                 # tables and arrays inside each other; an arm file needs 4
MAX_MAGNITUDE = 1e6                # a length, angle, speed or size in an arm or scene file

_TEMP = re.compile(r"\.jointlang-(\d+)-[0-9a-f]+\.tmp\Z")
_DIR_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
_UNNAMED = hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd")   # linkat() needs /proc's fd links


def write_error(shown: str, reason: str, hint: str | None = None) -> JointLangRuntimeError:
    """A file could not be written (the old one, if any, is unchanged): the error carries the path
    and the reason apart (``.shown``, ``.reason``) for the CLI's one-line report."""
    err = JointLangRuntimeError(f"cannot write '{shown}': {reason}", hint=hint)
    err.shown, err.reason = shown, reason
    return err


# ---- writing ------------------------------------------------------------------------------------

def output_path(name, workdir, what: str = "JointLang") -> PurePosixPath:
    """``name`` checked against the write rule, as a clean path relative to ``workdir``.

    Refused: an empty name, an absolute path, ``~``, ``..``, a symbolic link on the way, a file
    standing where a folder should be, and a folder where the file should be."""
    text = str(name) if isinstance(name, (str, os.PathLike)) else None
    if text is None or not text.strip() or "\0" in text:
        raise JointLangRuntimeError(f"{what} needs a file name", hint='e.g. "results/run.m"')
    rel = PurePosixPath(text)
    parts = [p for p in rel.parts if p != "."]
    if rel.is_absolute() or ".." in parts or (parts and parts[0].startswith("~")):
        raise JointLangRuntimeError(
            f"{what} may only write inside the working directory, and '{text}' is outside it",
            hint='use a relative path such as "results/run.m"',
        )
    if not parts:
        raise JointLangRuntimeError(f"{what} cannot write '{text}': it is a folder")
    root = Path(workdir).resolve()
    here = root
    for i, part in enumerate(parts):
        here = here / part
        shown = "/".join(parts[: i + 1])
        try:
            st = here.lstat()
        except FileNotFoundError:
            break
        except OSError as exc:
            raise write_error(text, exc.strerror or str(exc)) from None
        last = i == len(parts) - 1
        if stat.S_ISLNK(st.st_mode):
            raise _link_refused(what, text, shown)
        if not last and not stat.S_ISDIR(st.st_mode):
            raise write_error(text, f"'{shown}' is a file, not a folder")
        if last and stat.S_ISDIR(st.st_mode):
            raise JointLangRuntimeError(f"{what} cannot write '{text}': it is a folder")
        if last and not stat.S_ISREG(st.st_mode):
            raise write_error(text, "it is not a regular file")
    return PurePosixPath(*parts)


def _link_refused(what: str, text: str, shown: str) -> JointLangRuntimeError:
    return JointLangRuntimeError(
        f"{what} does not write through symbolic links, and '{shown}' in '{text}' is one",
        hint="write to a plain file in a plain folder of the working directory",
    )


def write_file(name, data: bytes | str, workdir, *, what: str = "JointLang", make_folders: bool = False) -> Path:
    """Write ``data`` to ``name`` inside ``workdir`` by the write rule; the absolute path written.

    With ``make_folders`` missing folders on the way are made (inside the working folder only).
    A file that existed keeps its permissions; a new one gets 0o666 less the umask."""
    rel = output_path(name, workdir, what)
    shown = rel.as_posix()
    if isinstance(data, str):
        data = data.encode("utf-8")
    root = Path(workdir).resolve()
    fds: list[int] = []
    try:
        fds.append(os.open(root, _DIR_FLAGS))
        for i, part in enumerate(rel.parts[:-1]):
            fds.append(_open_folder(fds[-1], part, make_folders, what, shown, "/".join(rel.parts[: i + 1])))
        _put(fds[-1], rel.name, data, what, shown)
    except JointLangError:
        raise
    except OSError as exc:
        raise write_error(shown, exc.strerror or str(exc),
                             hint="check that the folder exists, is writable and has free space") from None
    finally:
        for fd in fds:
            os.close(fd)
    return root.joinpath(*rel.parts)


def _open_folder(parent: int, part: str, make: bool, what: str, shown: str, prefix: str) -> int:
    try:
        return os.open(part, _DIR_FLAGS, dir_fd=parent)
    except FileNotFoundError:
        if not make:
            raise
        try:
            os.mkdir(part, 0o777, dir_fd=parent)
        except FileExistsError:
            pass
        return _open_folder(parent, part, False, what, shown, prefix)
    except OSError as exc:
        if exc.errno == errno.ELOOP or exc.errno == errno.ENOTDIR and _is_link(parent, part):
            raise _link_refused(what, shown, prefix) from None
        if exc.errno == errno.ENOTDIR:
            raise write_error(shown, f"'{prefix}' is a file, not a folder") from None
        raise


def _is_link(folder: int, name: str) -> bool:
    try:
        return stat.S_ISLNK(os.stat(name, dir_fd=folder, follow_symlinks=False).st_mode)
    except OSError:
        return False


def _put(folder: int, leaf: str, data: bytes, what: str, shown: str) -> None:
    """Write an unnamed file in ``folder``, then give it the name ``leaf`` in one step."""
    try:
        st = os.stat(leaf, dir_fd=folder, follow_symlinks=False)
    except FileNotFoundError:
        st = None
    if st is not None and stat.S_ISLNK(st.st_mode):
        raise _link_refused(what, shown, shown)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise write_error(shown, "something that is not a regular file stands there")
    mode = st.st_mode & 0o7777 if st is not None else 0o666 & ~_umask()
    _sweep(folder)
    temp = None
    try:
        if not _UNNAMED:
            raise OSError(errno.EOPNOTSUPP, os.strerror(errno.EOPNOTSUPP))
        fd = os.open(".", os.O_TMPFILE | os.O_WRONLY | os.O_CLOEXEC, 0o600, dir_fd=folder)
    except OSError as exc:
        if exc.errno not in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOENT):
            raise
        temp = f".jointlang-{os.getpid()}-{os.urandom(6).hex()}.tmp"
        fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600, dir_fd=folder)
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fchmod(fd, mode)
            os.fsync(fd)
            if temp is None:
                if st is None and _link(fd, folder, leaf):
                    return
                temp = f".jointlang-{os.getpid()}-{os.urandom(6).hex()}.tmp"
                _link(fd, folder, temp, must=True)
        finally:
            os.close(fd)
        os.rename(temp, leaf, src_dir_fd=folder, dst_dir_fd=folder)
        temp = None
    finally:
        if temp is not None:
            try:
                os.unlink(temp, dir_fd=folder)
            except OSError:
                pass


def _link(fd: int, folder: int, name: str, must: bool = False) -> bool:
    """Give the unnamed file ``fd`` the name ``name``; False if that name is taken (unless ``must``)."""
    try:
        os.link(f"/proc/self/fd/{fd}", name, dst_dir_fd=folder, follow_symlinks=True)
    except FileExistsError:
        if must:
            raise
        return False
    return True


def _sweep(folder: int) -> None:
    """Remove the temporary files of writers that died (SIGKILL, power loss) before renaming them."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        match = _TEMP.match(name)
        if match is None or int(match.group(1)) == os.getpid() or _alive(int(match.group(1))):
            continue
        try:
            os.unlink(name, dir_fd=folder)
        except OSError:
            pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def _umask() -> int:
    """The process umask (read from /proc where possible: setting it to read it races other threads)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# ---- reading ------------------------------------------------------------------------------------

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"),
          (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"))


def read_text(path, *, what: str = "file", error: type[JointLangError] = JointLangError,
              limit: int = MAX_READ_BYTES, shown: str | None = None) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes; anything else is ``error``."""
    shown = str(path) if shown is None else shown

    def fail(message: str, hint: str | None = None) -> JointLangError:
        return error(f"{what} '{shown}' {message}", hint=hint, filename=shown)

    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except FileNotFoundError:
        raise fail("does not exist") from None
    except (OSError, ValueError) as exc:
        raise fail(f"cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")
            raise fail(f"is {kind}, not a regular file", hint="give the path of a .toml or .jc text file")
        too_big = fail(f"is larger than the limit of {_size(limit)}",
                       hint="arm, scene and program files are text files of a few KB")
        if st.st_size > limit:
            raise too_big
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise too_big
    except OSError as exc:
        raise fail(f"cannot be read: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    try:
        return b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise fail(f"is not UTF-8 text (byte {exc.start + 1} is 0x{exc.object[exc.start]:02x})") from None


def _size(n: int) -> str:
    return f"{n // (1024 * 1024)} MB" if n % (1024 * 1024) == 0 else f"{n} bytes"


def parse_toml(text: str, filename: str, error: type[JointLangError] = JointLangError) -> dict:
    """TOML text to a table, nested at most :data:`MAX_TOML_DEPTH` levels."""
    import tomllib   # here: a program that never loads an arm or a scene reads no TOML (start-up of `jointlang run`)

    deep = error(f"the TOML is nested more than {MAX_TOML_DEPTH} levels deep", filename=filename,
                 hint="an arm or scene file needs tables and lists only a few levels deep")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"not valid TOML: {exc}", filename=filename) from None
    except RecursionError:
        raise deep from None
    stack = [(data, 1)]
    while stack:
        value, depth = stack.pop()
        if depth > MAX_TOML_DEPTH:
            raise deep
        children = value.values() if isinstance(value, dict) else value
        stack.extend((v, depth + 1) for v in children if isinstance(v, (dict, list)))
    return data


def load_toml(path, *, what: str, error: type[JointLangError] = JointLangError, shown: str | None = None) -> dict:
    """Read a TOML file by the read rule."""
    shown = str(path) if shown is None else shown
    return parse_toml(read_text(path, what=what, error=error, shown=shown), shown, error)


def sane_number(value) -> str | None:
    """Why ``value`` is not a number an arm or scene file may hold, or None if it is one."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"must be a number, got {value!r}"
    if isinstance(value, float) and value != value or value in (float("inf"), float("-inf")):
        return f"must be finite, got {value!r}"
    if abs(value) > MAX_MAGNITUDE:
        return f"must be at most {MAX_MAGNITUDE:g} in size, got {value!r}"
    return None
