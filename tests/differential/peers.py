"""The differential cases and the two peers that run their reference halves: gcc and octave-cli.

A case is one file, ``cases/<peer>/<name>.case``::

    // xfail: <the fix it waits for>        (optional)
    // warning: <part of a warning's first line>   (optional, one line per warning JointLang must give)
    --- jointlang
    <the JointLang program>
    --- c                                   (or: --- octave)
    <the same program in C (or Octave)>

Adding a case is adding a file.  The C halves are compiled in one batch (one gcc run for all
translation units, each case's main renamed and every other global symbol made local, linked
into one executable that runs the case named on its command line); the Octave halves run in one
octave-cli process, each in a fresh function workspace, with its output captured by evalc.
"""

from __future__ import annotations

import math
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter

CASES = Path(__file__).resolve().parent / "cases"
_SECTION = re.compile(r"^--- (jointlang|c|octave)[ \t]*$", re.M)


@dataclass(frozen=True)
class Case:
    peer: str          # "c" or "octave"
    name: str
    jointlang: str
    reference: str
    xfail: str | None  # why the case is expected to fail until a fix lands
    warnings: tuple[str, ...] = ()   # the warnings the JointLang half must give (where it says it differs)


def load_cases(peer: str) -> list[Case]:
    cases = []
    for path in sorted((CASES / peer).glob("*.case")):
        text = path.read_text(encoding="utf-8")
        head, *rest = _SECTION.split(text)
        sections = dict(zip(rest[::2], rest[1::2]))
        if set(sections) != {"jointlang", peer}:
            raise ValueError(f"{path}: needs a '--- jointlang' and a '--- {peer}' section")
        m = re.search(r"^// xfail: (.+)$", head, re.M)
        cases.append(Case(peer, path.stem, sections["jointlang"].lstrip("\n"), sections[peer].lstrip("\n"),
                          m.group(1).strip() if m else None,
                          tuple(w.strip() for w in re.findall(r"^// warning: (.+)$", head, re.M))))
    return cases


def run_jointlang(case: Case) -> str:
    """What the JointLang half prints; an error is part of the output (it is then a difference), and
    so is a warning the case does not declare, or a declared one that did not come."""
    out: list[str] = []
    warned: list[str] = []
    interp = Interpreter(write=out.append, warn=warned.append)
    try:
        interp.execute(case.jointlang, f"{case.name}.jc")
    except JointLangError as err:
        out.append("\nJOINTLANG ERROR: " + err.render() + "\n")
    expected = list(case.warnings)
    for w in warned:
        first = w.lstrip("\n").split("\n", 1)[0].replace(": warning: ", ": ", 1)   # FILE:LINE:COL: MESSAGE
        match = next((e for e in expected if e in first), None)
        if match is None:
            out.append("\nJOINTLANG WARNING: " + w + "\n")
        else:
            expected.remove(match)
    out.extend(f"\nMISSING WARNING: {e}\n" for e in expected)
    return "".join(out)


# ---- gcc ---------------------------------------------------------------------------------------

def c_symbol(case: Case) -> str:
    return "jl_case_" + re.sub(r"\W", "_", case.name) + "_main"


_ONLY_MAIN = re.compile(r"\A(?:\s*#include <\w+\.h>)*\s*int main\(void\)\s*\{")


def build_c(cases: list[Case], workdir: Path) -> Path:
    """One executable holding every case's main; ``exe NAME`` runs case NAME.

    Cases that define nothing but main share one translation unit (the headers are parsed once);
    each other case is a unit of its own whose globals objcopy makes local, so two cases may
    both define f()."""
    shared = [c for c in cases if _ONLY_MAIN.match(c.reference)]
    alone = [c for c in cases if c not in shared]
    together = [f"#define main {c_symbol(c)}\n#line 1 \"{c.name}.c\"\n{c.reference}\n#undef main\n" for c in shared]
    (workdir / "jl_shared.c").write_text("".join(together), encoding="utf-8")
    units = ["jl_shared.c"]
    for case in alone:
        unit = workdir / f"{c_symbol(case)}.c"
        unit.write_text(f"#define main {c_symbol(case)}\n#line 1 \"{case.name}.c\"\n{case.reference}",
                        encoding="utf-8")
        units.append(unit.name)
    _run(["gcc", "-std=gnu11", "-O0", "-w", "-pipe", "-c", *units], workdir)
    for case in alone:
        _run(["objcopy", f"--keep-global-symbol={c_symbol(case)}", f"{c_symbol(case)}.o"], workdir)
    dispatch = ["#include <string.h>", "#include <stdio.h>"]
    dispatch += [f"int {c_symbol(c)}(void);" for c in cases]
    dispatch.append("int main(int argc, char **argv) {")
    dispatch.append("    if (argc != 2) return 2;")
    for c in cases:
        dispatch.append(f'    if (!strcmp(argv[1], "{c.name}")) return {c_symbol(c)}();')
    dispatch += ['    fprintf(stderr, "no case %s\\n", argv[1]);', "    return 2;", "}"]
    (workdir / "dispatch.c").write_text("\n".join(dispatch) + "\n", encoding="utf-8")
    objects = [Path(u).with_suffix(".o").name for u in units]
    _run(["gcc", "-O0", "-w", "-o", "cases", "dispatch.c", *objects, "-lm"], workdir)
    return workdir / "cases"


def run_c(exe: Path, case: Case) -> str:
    proc = subprocess.run([str(exe), case.name], capture_output=True, timeout=30)
    if proc.returncode != 0:
        raise AssertionError(f"the C half of {case.name} exited with {proc.returncode}: {proc.stderr!r}")
    return proc.stdout.decode("utf-8", "surrogateescape")


# ---- octave-cli --------------------------------------------------------------------------------

_MARK = "\x1ejl-case "


def run_octave(cases: list[Case], workdir: Path) -> dict[str, str]:
    """Every case's output from one octave-cli process: {name: stdout, or 'OCTAVE ERROR: ...'}."""
    names = []
    for k, case in enumerate(cases):
        script = f"jl_case_{k}"
        (workdir / f"{script}.m").write_text(case.reference, encoding="utf-8")
        names.append((script, case.name))
    (workdir / "jl_capture.m").write_text(
        "function out = jl_capture(script)\n  out = evalc(script);\nend\n", encoding="utf-8")
    driver = ["scripts = {" + ", ".join(f"'{s}'" for s, _ in names) + "};",
              "labels = {" + ", ".join(f"'{n}'" for _, n in names) + "};",
              "for k = 1:numel(scripts)",
              "  try",
              "    out = jl_capture(scripts{k});",
              "  catch err",
              "    out = ['OCTAVE ERROR: ' err.message];",
              "  end",
              f"  printf('{_MARK.encode('unicode_escape').decode()}%s\\n', labels{{k}});",
              "  fputs(stdout, out);",
              "end"]
    (workdir / "jl_driver.m").write_text("\n".join(driver) + "\n", encoding="utf-8")
    proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--no-history", "jl_driver.m"], cwd=workdir,
                          capture_output=True, timeout=300)
    if proc.returncode != 0:
        raise RuntimeError(f"octave-cli failed: {proc.stderr.decode(errors='replace')}")
    outputs = {}
    for chunk in proc.stdout.decode("utf-8", "surrogateescape").split(_MARK)[1:]:
        name, _, out = chunk.partition("\n")
        outputs[name] = out
    return outputs


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:Inf|NaN|inf|nan)")


def octave_difference(ours: str, theirs: str, rel: float = 1e-12) -> str | None:
    """Why two outputs differ: text must be equal, numbers equal within rel (relative); None if alike."""
    a_text, b_text = _NUMBER.split(ours), _NUMBER.split(theirs)
    a_nums, b_nums = _NUMBER.findall(ours), _NUMBER.findall(theirs)
    if a_text != b_text or len(a_nums) != len(b_nums):
        return "the text differs"
    for x, y in zip(a_nums, b_nums):
        fx, fy = float(x), float(y)
        if math.isnan(fx) and math.isnan(fy):
            continue
        if fx == fy:
            continue
        if math.isinf(fx) or math.isinf(fy) or abs(fx - fy) > rel * max(abs(fx), abs(fy)):
            return f"{x} and {y} differ by more than {rel} relative"
    return None


def _run(cmd: list[str], cwd: Path) -> None:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, timeout=300)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:3])} ... failed:\n{proc.stderr.decode(errors='replace')}")
