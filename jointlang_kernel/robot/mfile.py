"""The MATLAB/Octave ``.m`` export of a recording.

The script defines ``t`` (N x 1), ``pos``, ``vel``, ``acc`` (N x J, column j is
joint j), ``cmd_pos`` and ``cmd_vel`` (what the polynomials commanded, N x J) and
``hand`` (N x 3), with objects on the table ``objects`` (N x 4M: each thing's
position and yaw) and ``object_names``, every number as the shortest text that reads back to the same
double (``0.3``, not ``0.30000000000000004``), then plots them as the tool does,
the commanded series dashed.  The plotting is skipped where there is no graphics
toolkit (``octave-cli`` on a server), so the data always loads.  The file is
written by the one write rule (``jointlang_kernel.files``): inside the working
folder, atomically, with the permissions of any file the user creates.
"""

from __future__ import annotations

from pathlib import Path, PurePosixPath

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.files import output_path, write_file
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


def write_m(rec: Recording, path: str | Path, workdir: str | Path, *, make_folders: bool = True) -> Path:
    """Write the .m file of ``rec`` at ``path`` inside ``workdir`` by the write rule (``files.write_file``);
    the absolute path written.  A failure is a JointLangRuntimeError naming the path; the old file stays."""
    return write_file(path, m_script(rec), workdir, what="ExportM()", make_folders=make_folders)


def resolve_export_path(path: str, workdir: str | Path) -> PurePosixPath:
    """An export path from student code checked by the write rule: relative to ``workdir``, inside it."""
    if not isinstance(path, str) or not path.strip():
        raise JointLangRuntimeError("ExportM() needs a file name, e.g. ExportM(\"run.m\")")
    target = output_path(path, workdir, "ExportM()")
    if not target.name.endswith(".m"):
        raise JointLangRuntimeError(f"ExportM() writes a MATLAB script, so '{path}' must end in .m")
    return target
