"""Error text for the front end: styled lines over exactly the CLI's text, readable in
JupyterLab's light and dark themes (WCAG contrast from the colours JupyterLab ships)."""

import re
from pathlib import Path

import pytest
from jupyter_core.paths import jupyter_path

from jointlang_kernel.errors import JointLangError, Span
from jointlang_kernel.kernel.tracebacks import colour_traceback

SGR = re.compile(r"\x1b\[([0-9;]*)m")
ANSI_NAMES = ["black", "red", "green", "yellow", "blue", "magenta", "cyan", "white"]


def plain(lines):
    return [SGR.sub("", line) for line in lines]


def an_error():
    return JointLangError("'y' is not declared", Span(2, 1, 2, 2), source="int a;\ny = 1;", filename="In[3]",
                          hint="declare it first, e.g. double y = 1;")


def test_styling_changes_no_character_of_the_rendered_text():
    err = an_error()
    lines = colour_traceback(err.render())
    assert plain(lines) == err.render().split("\n")
    assert lines[0].startswith("\x1b[1m") and lines[-1].startswith("\x1b[1mhint:\x1b[0m")


# ---------------------------------------------------------------- JupyterLab's colours

def _lab_dir() -> Path:
    for base in jupyter_path("lab"):
        if (Path(base) / "themes" / "@jupyterlab" / "theme-light-extension" / "index.css").is_file():
            return Path(base)
    raise AssertionError("JupyterLab's themes are not installed (the test extras install jupyterlab)")


def _rgba(text: str) -> tuple[float, float, float, float]:
    text = text.strip()
    named = {"white": "#ffffff", "black": "#000000"}
    text = named.get(text, text)
    if text.startswith("#"):
        digits = text[1:]
        if len(digits) == 3:
            digits = "".join(c * 2 for c in digits)
        return (int(digits[0:2], 16), int(digits[2:4], 16), int(digits[4:6], 16), 1.0)
    found = re.fullmatch(r"rgba?\(([^)]*)\)", text)
    assert found, f"unreadable colour {text!r}"
    parts = [float(p) for p in found.group(1).split(",")]
    return (parts[0], parts[1], parts[2], parts[3] if len(parts) > 3 else 1.0)


def _over(top, bottom):
    a = top[3]
    return tuple(a * t + (1 - a) * b for t, b in zip(top[:3], bottom[:3])) + (1.0,)


def _luminance(rgb) -> float:
    def channel(c):
        c /= 255
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (channel(c) for c in rgb[:3])
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def contrast(a, b) -> float:
    """WCAG 2 contrast ratio of two opaque colours."""
    hi, lo = sorted((_luminance(a), _luminance(b)), reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def _theme_variable(css: str, name: str) -> str:
    found = re.search(rf"--{name}:([^;]+);", css)
    assert found, f"--{name} not in the theme"
    return found.group(1)


class Theme:
    """What an error output looks like in one JupyterLab theme: its background and text colours."""

    def __init__(self, lab: Path, theme: str, palette: dict[str, tuple]) -> None:
        css = (lab / "themes" / "@jupyterlab" / f"theme-{theme}-extension" / "index.css").read_text()
        page = _rgba(_theme_variable(css, "jp-layout-color0"))
        # error outputs are application/vnd.jupyter.stderr: --jp-rendermime-error-background over the page
        self.background = _over(_rgba(_theme_variable(css, "jp-rendermime-error-background")), page)
        self.default = _over(_rgba(_theme_variable(css, "jp-content-font-color1")), self.background)
        self.palette = palette

    def colour(self, fg: int | None, bold: bool):
        if fg is None:
            return self.default
        if bold and fg < 8:
            fg += 8  # JupyterLab shows bold text of the 8 base colours in the intense colours
        return self.palette[fg]


@pytest.fixture(scope="module")
def themes():
    lab = _lab_dir()
    bundle = next((lab / "static").glob("jlab_core.*.js")).read_text(encoding="utf-8")
    palette = {}
    for i, name in enumerate(ANSI_NAMES):
        for offset, kind in ((0, f"{name}-fg"), (8, f"{name}-intense-fg")):
            found = re.search(r"\.jp-RenderedText pre \.ansi-" + kind + r" \{\s*color: ([^;]+);", bundle)
            assert found, f"JupyterLab's .ansi-{kind} colour not found"
            palette[i + offset] = _rgba(found.group(1))
    return {name: Theme(lab, name, palette) for name in ("light", "dark")}


def styled_runs(line: str):
    """(text, fg, bold) runs of one traceback line, as JupyterLab's ANSI renderer reads the SGR codes."""
    fg, bold, runs, pos = None, False, [], 0
    for match in SGR.finditer(line + "\x1b[m"):
        if match.start() > pos:
            runs.append((line[pos:match.start()], fg, bold))
        pos = match.end()
        for code in [int(c) for c in match.group(1).split(";") if c] or [0]:
            if code == 0:
                fg, bold = None, False
            elif code == 1:
                bold = True
            elif 30 <= code <= 37:
                fg = code - 30
            elif 90 <= code <= 97:
                fg = code - 90 + 8
            elif code == 39:
                fg = None
    return runs


@pytest.mark.parametrize("theme", ["light", "dark"])
def test_every_part_of_an_error_reads_at_4_5_to_1_in_the_theme(themes, theme):
    style = themes[theme]
    lines = colour_traceback(an_error().render())
    checked = 0
    for line in lines:
        for text, fg, bold in styled_runs(line):
            if text.strip():
                ratio = contrast(style.colour(fg, bold), style.background)
                assert ratio >= 4.5, f"{text!r} is {ratio:.2f}:1 on the {theme} error background"
                checked += 1
    assert checked >= 5  # headline, source line, gutter, caret, hint


def test_the_contrast_formula_reads_the_old_cyan_hint_as_unreadable_on_pink(themes):
    cyan = themes["light"].colour(6, bold=False)
    assert contrast(cyan, themes["light"].background) == pytest.approx(1.6, abs=0.05)
