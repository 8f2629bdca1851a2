"""The MATLAB/Octave ``.m`` export of a recording.

The script defines ``t`` (N x 1), ``pos``, ``vel``, ``acc`` (N x J, column j is
joint j), ``cmd_pos`` and ``cmd_vel`` (what the polynomials commanded, N x J) and
``hand`` (N x 3), with objects on the table ``objects`` (N x 4M: each thing's
position and yaw) and ``object_names``, every number as the shortest text that reads back to the same
double (``0.3``, not ``0.30000000000000004``), then plots them as the tool does,
the commanded series dashed.  The plotting is skipped where there is no graphics
toolkit (``octave-cli`` on a server), so the data always loads.  The file is
written atomically (temp file + rename) with the permissions of any file the
user creates (the umask), not the temp file's private ones.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.robot.recording import Recording


def m_number(x: float) -> str:
    """The shortest MATLAB text that reads back to exactly ``x`` (Python's repr, without a bare '.0')."""
    if x != x:
        return "NaN"
    if x in (float("inf"), float("-inf")):
        return "Inf" if x > 0 else "-Inf"
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _matrix(name: str, data: np.ndarray) -> str:
    data = np.atleast_2d(np.asarray(data, dtype=float))
    rows = "\n".join(" ".join(m_number(x) for x in row.tolist()) for row in data)
    return f"{name} = [\n{rows}\n];\n"


def _q(text: str) -> str:
    """Text safe inside a single-quoted MATLAB string (and on one comment line)."""
    return text.replace("'", "''").replace("\n", " ")


def _cell(strings) -> str:
    return "{" + ", ".join("'" + _q(s) + "'" for s in strings) + "}"


def m_script(rec: Recording) -> str:
    """The text of the .m file for ``rec``."""
    names = [f"Joint {j + 1} ({n})" for j, n in enumerate(rec.joint_names)]
    head = [
        f"% JointLang recording of arm '{rec.arm_name}': {len(rec)} samples, dt = {rec.dt:g} s.",
        "% t: time (s); pos, vel, acc: one column per joint (degrees for revolute joints,",
        f"% {rec.length_unit} for prismatic ones; per s and per s^2); hand: x y z ({rec.length_unit}).",
        "% cmd_pos, cmd_vel: what the velocity polynomials commanded (the position they lead to, and",
        "% their velocity); the arm falls behind them where its acceleration limit held it back.",
        "% Runs in MATLAB and GNU Octave; the plots are skipped when no graphics toolkit is available.",
        "",
    ]
    body = [
        _matrix("t", rec.t.reshape(-1, 1)),
        _matrix("pos", rec.pos),
        _matrix("vel", rec.vel),
        _matrix("acc", rec.acc),
        _matrix("cmd_pos", rec.cmd_pos),
        _matrix("cmd_vel", rec.cmd_vel),
        _matrix("hand", rec.hand),
        f"joint_names = {_cell(names)};",
        f"joint_units = {_cell(rec.joint_units)};",
        *_objects(rec),
        "",
        "jl_can_plot = usejava('awt') || ~isempty(getenv('DISPLAY'));",
        "if exist('OCTAVE_VERSION', 'builtin')",
        "  jl_can_plot = ~isempty(available_graphics_toolkits()) && ~isempty(getenv('DISPLAY'));",
        "end",
        "if jl_can_plot",
        "  try",
        "    for j = 1:size(pos, 2)",
        "      figure;",
        "      plot(t, pos(:, j), 'r', t, vel(:, j), 'b', t, acc(:, j), 'g', ...",
        "           t, cmd_pos(:, j), 'r--', t, cmd_vel(:, j), 'b--');",
        "      title(joint_names{j}, 'Interpreter', 'none');",
        "      xlabel('time (s)');",
        "      u = joint_units{j};",
        "      ylabel([u ', ' u '/s, ' u '/s^2']);",
        "      legend('position', 'velocity', 'acceleration', 'commanded position', 'commanded velocity');",
        "      grid on;",
        "    end",
        "    figure;",
        "    plot(hand(:, 1), hand(:, 2), '.-');",
        "    axis equal;",
        f"    title('Hand trace of {_q(rec.arm_name)}', 'Interpreter', 'none');",
        f"    xlabel('x ({_q(rec.length_unit)})');",
        f"    ylabel('y ({_q(rec.length_unit)})');",
        "  catch jl_err",
        "    disp(['plots skipped: ' jl_err.message]);",
        "  end",
        "end",
        "clear jl_can_plot jl_err j u;",
    ]
    return "\n".join(head) + "\n".join(body) + "\n"


def _objects(rec: Recording) -> list[str]:
    """With things on the table: ``objects`` (N x 4M; columns 4k-3 to 4k are thing k's bottom centre x, y, z
    and its yaw in degrees, NaN before it was placed) and ``object_names``."""
    objects = rec.objects
    if objects.shape[1] == 0:
        return []
    names = list(rec.object_kinds) + [f"thing {k + 1}" for k in range(len(rec.object_kinds), objects.shape[1])]
    return [
        f"% objects: columns 4k-3:4k are thing k's bottom centre x y z ({_q(rec.length_unit)}) and yaw (deg).",
        _matrix("objects", objects.reshape(len(rec), -1)).rstrip("\n"),
        f"object_names = {_cell(names)};",
    ]


def write_m(rec: Recording, path: str | Path, *, workdir: str | Path | None = None) -> Path:
    """Write the .m file atomically; a failure is a JointLangRuntimeError naming the path.

    With ``workdir`` (an ExportM() path, already resolved inside it) missing folders are
    created and the path is named relative to it in messages.
    """
    path = Path(path)
    shown = _shown(path, workdir)
    text = m_script(rec)
    try:
        if workdir is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
        mode = _new_file_mode(path)
        fd, tmp = tempfile.mkstemp(prefix=".jointlang-", suffix=".m.tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.chmod(tmp, mode)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
    except OSError as exc:
        raise JointLangRuntimeError(
            f"cannot write '{shown}': {exc.strerror or exc}",
            hint="check that the folder is writable and that no file stands where a folder should be",
        ) from None
    return path


def _shown(path: Path, workdir: str | Path | None) -> str:
    if workdir is not None:
        try:
            return path.relative_to(Path(workdir).resolve()).as_posix()
        except ValueError:
            pass
    return str(path)


def _new_file_mode(path: Path) -> int:
    """The mode the file gets: an existing file keeps its own, a new one gets 0o666 less the umask."""
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        return 0o666 & ~_umask()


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


def resolve_export_path(path: str, workdir: str | Path) -> Path:
    """An export path from student code, resolved under ``workdir``; outside it is an error."""
    if not isinstance(path, str) or not path.strip():
        raise JointLangRuntimeError("ExportM() needs a file name, e.g. ExportM(\"run.m\")")
    try:
        root = Path(workdir).resolve()
        target = (root / path).resolve()
    except (OSError, ValueError, RuntimeError):
        raise JointLangRuntimeError(f"ExportM() cannot use the file name {path!r}") from None
    if target != root and root not in target.parents:
        raise JointLangRuntimeError(
            f"ExportM() may only write inside the working directory, and '{path}' is outside it",
            hint="use a relative path such as \"results/run.m\"",
        )
    if not target.name.endswith(".m"):
        raise JointLangRuntimeError(f"ExportM() writes a MATLAB script, so '{path}' must end in .m")
    if target.is_dir():
        raise JointLangRuntimeError(f"ExportM() cannot write '{path}': it is a folder")
    return target
