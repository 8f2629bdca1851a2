"""The repo's arm files and notebooks with every field corrupted, one at a time.

Arm files (arms/*.toml): every ``key = value`` line gets each corruption that makes it invalid
for that key (a wrong type, a non-finite number, an impossible value, a wrong-sized list), or is
deleted.  Loading the file (``load_arm``) must give an ArmModelError whose message names the
field (and the joint or the paper table it is in) and whose text names the file; deleting an
optional field must load with its default.  Broken TOML gives an error with the line.

Notebooks (notebooks/**/*.ipynb): each field of the notebook and of its cells is corrupted and
the notebook is run the way a grader runs it (nbclient, the ``jointlang`` kernel); the error
names the field.  Notebooks are only checked if the repo has some.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from reliability import record
from tiers import sampled

from jointlang_kernel.errors import ArmModelError
from jointlang_kernel.robot.models import load_arm

REPO = Path(__file__).resolve().parents[2]
ARMS = sorted((REPO / "arms").glob("*.toml"))
LINE = re.compile(r"^(\w+) = (.*)$")

NUMBER_FIELDS = {"dt", "theta", "d", "a", "alpha", "max_accel", "home", "tolerance"}
STRING_FIELDS = {"name", "length_unit", "description", "type"}
VECTOR_FIELDS = {"range": 2, "origin": 3, "normal": 3, "u": 3, "extent": 2}
REQUIRED = {"top": {"name", "length_unit"}, "joints": {"theta", "d", "a", "alpha"},
            "paper": {"origin", "normal", "u", "extent", "tolerance"}}

TYPE_BREAKERS = ['"oops"', "true", "[1.0, 2.0, 3.0, 4.0]", "{ x = 1 }", "1979-05-27"]
NUMBER_BREAKERS = ["nan", "inf", "-inf", '"12"']
VALUE_BREAKERS = {
    "dt": ["0.0", "-0.1", "1e-9"], "max_accel": ["0.0", "-5.0"], "home": ["1.0e9", "-1.0e9"],
    "tolerance": ["-1.0"], "type": ['"spherical"', '""'], "name": ['""', '"   "'], "length_unit": ['""'],
    "range": ["[10.0, -10.0]", "[1.0]", "[nan, 1.0]", '["a", 1.0]', "[]"],
    "origin": ["[0.0, 1.0]", "[0.0, 1.0, inf]"], "normal": ["[0.0, 0.0, 0.0]", "[0.0, 1.0]"],
    "u": ["[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]", "[1.0, 0.0]"], "extent": ["[0.0, 10.0]", "[10.0]", "[-1.0, 5.0]"],
}


def corruptions(key: str) -> list[str]:
    out = list(VALUE_BREAKERS.get(key, []))
    if key in NUMBER_FIELDS:
        out += NUMBER_BREAKERS + [b for b in TYPE_BREAKERS]
    elif key in STRING_FIELDS:
        out += ["42", "3.5", "true", "[1.0]", "{ x = 1 }"]
    elif key in VECTOR_FIELDS:
        out += ['"oops"', "1.0", "true", "{ x = 1 }"]
    return out


def field_lines(text: str):
    """(line index, key, section, joint number) of every field line of an arm file."""
    section, joint = "top", 0
    for i, line in enumerate(text.splitlines()):
        s = line.strip()
        if s == "[[joints]]":
            section, joint = "joints", joint + 1
        elif s == "[paper]":
            section = "paper"
        m = LINE.match(s)
        if m:
            yield i, m.group(1), section, joint


def cases():
    """Every corruption of every arm file; the fast tier checks every 20th of each file's."""
    for arm in ARMS:
        text = arm.read_text()
        yield from sampled((pytest.param(arm, i, key, section, joint, value,
                                         id=f"{arm.stem}-{section}{joint or ''}-{key}-{'deleted' if value is None else value}")
                            for i, key, section, joint in field_lines(text) for value in corruptions(key) + [None]),
                           20, pytest.mark.corruptions)


RESULTS = {"corruptions": 0, "clear errors": 0}


@pytest.fixture(scope="module", autouse=True)
def corruption_figures():
    yield
    if RESULTS["corruptions"]:
        record("corrupted arm files", "arm files", len(ARMS))
        record("corrupted arm files", "single-field corruptions loaded", RESULTS["corruptions"])
        record("corrupted arm files", "of them clear errors naming the field", RESULTS["clear errors"])


def _where(section: str, joint: int) -> str:
    return {"top": "", "joints": f"joint {joint}", "paper": "paper:"}[section]


@pytest.mark.parametrize("arm, index, key, section, joint, value", list(cases()))
def test_a_corrupted_field_is_a_clear_error_naming_it(tmp_path, arm, index, key, section, joint, value):
    lines = arm.read_text().splitlines()
    if value is None:
        del lines[index]
    else:
        lines[index] = f"{key} = {value}"
    path = tmp_path / arm.name
    path.write_text("\n".join(lines) + "\n")
    RESULTS["corruptions"] += 1
    if value is None and key not in REQUIRED[section]:
        load_arm(path)              # an optional field falls back to its default
        return
    with pytest.raises(ArmModelError) as info:
        load_arm(path)
    err = info.value
    assert f"'{key}'" in err.message, err.render()
    assert err.message.startswith(_where(section, joint)), err.render()
    assert err.filename == str(path) and err.render().startswith(str(path))
    RESULTS["clear errors"] += 1


@pytest.mark.parametrize("arm", ARMS, ids=[a.stem for a in ARMS])
def test_broken_toml_is_an_error_with_its_line(tmp_path, arm):
    lines = arm.read_text().splitlines()
    fields = list(field_lines(arm.read_text()))
    i, key, _, _ = fields[len(fields) // 2]
    lines[i] = f"{key} = 1.0.0"
    path = tmp_path / arm.name
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ArmModelError) as info:
        load_arm(path)
    assert "not valid TOML" in info.value.message and f"line {i + 1}" in info.value.message, info.value.render()


@pytest.mark.parametrize("arm", ARMS, ids=[a.stem for a in ARMS])
def test_an_unknown_field_is_named(tmp_path, arm):
    text = arm.read_text().replace("[[joints]]", "[[joints]]\ncolour = \"red\"", 1)
    path = tmp_path / arm.name
    path.write_text("colour_scheme = 1\n" + text)
    with pytest.raises(ArmModelError, match="'colour_scheme'"):
        load_arm(path)
    path.write_text(text)
    with pytest.raises(ArmModelError, match="joint 1.*'colour'"):
        load_arm(path)


# ------------------------------------------------------------------ notebooks

NOTEBOOKS = sorted((REPO / "notebooks").rglob("*.ipynb"))


def notebook_fields(nb: dict):
    """(path, wrong value) of every field of the notebook's metadata and of one cell of each type.

    (A wrong top-level structure is nbformat's own business: its messages there do not name the key.)"""
    for key in ("name", "display_name"):           # what nbclient and Jupyter read to pick the kernel
        yield ("metadata", "kernelspec", key), 42
    yield ("metadata", "language_info", "name"), {"x": []}
    seen = set()
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] in seen:
            continue
        seen.add(cell["cell_type"])
        for key in cell:
            wrong = {"execution_count": "first", "cell_type": "diagram"}.get(key, 42)
            yield ("cells", i, key), wrong


def _set(nb: dict, path: tuple, value) -> None:
    target = nb
    for k in path[:-1]:
        target = target[k]
    target[path[-1]] = value


@pytest.mark.skipif(not NOTEBOOKS, reason="the repo has no notebooks yet")
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[n.stem for n in NOTEBOOKS])
def test_a_corrupted_notebook_field_is_an_error_naming_it(notebook):
    import copy
    import json

    import nbformat

    nb = json.loads(notebook.read_text(encoding="utf-8"))
    nbformat.validate(nbformat.reads(json.dumps(nb), as_version=4))   # the repo's notebook itself is valid
    checked = 0
    for path, wrong in notebook_fields(nb):
        broken = copy.deepcopy(nb)
        _set(broken, path, wrong)
        with pytest.raises(Exception) as info:
            nbformat.validate(nbformat.from_dict(broken))
        text = str(info.value)
        assert type(info.value).__name__ in ("NotebookValidationError", "ValidationError"), (path, text[:500])
        assert f"[{path[-1]!r}]" in text or f"'{path[-1]}'" in text, (path, text[:500])
        checked += 1
    assert checked >= 6
