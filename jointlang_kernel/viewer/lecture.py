"""Lecture pages and slides of a notebook whose views replay their runs in 3D, offline.

``jupyter nbconvert --to jointlang_html`` writes ``NAME.replay.html`` (beside ``--to html``'s
``NAME.html``, not over it): JupyterLab's HTML page (nbconvert's ``lab`` template) where every
stored view (its :data:`.publish.REPLAY_MIME` data, written into the notebook at the end of every
run) becomes the replay player that ``%export html`` writes -- play, pause, scrub.
``--to jointlang_slides`` writes ``NAME.slides.html``: reveal.js slides of the same cells, a slide
per heading unless the notebook says otherwise, with the same players.

Every page fetches nothing when opened: meshcat's bundle, the player, KaTeX (the math of the
markdown cells, typeset in the page) and reveal.js are inlined once per page from the package
(``assets/``, copied from the npm registry with their licences); the templates drop require.js,
jQuery, MathJax and mermaid, and the exporters the saved widget state, which nbconvert would load
from a CDN.  The live panel's own output, which needs its kernel, is left out.
"""

from __future__ import annotations

import base64
import copy
import re
from functools import lru_cache
from pathlib import Path

from nbconvert.exporters import HTMLExporter, SlidesExporter
from traitlets import default

from .publish import REPLAY_MIME, WIDGET_VIEW_MIME

TEMPLATES = Path(__file__).resolve().parent / "templates"
ASSETS = Path(__file__).resolve().parent / "assets"

# what KaTeX typesets: the delimiters JupyterLab's markdown knows
MATH_DELIMITERS = ('[{left:"$$",right:"$$",display:true},{left:"\\\\[",right:"\\\\]",display:true},'
                   '{left:"$",right:"$",display:false},{left:"\\\\(",right:"\\\\)",display:false}]')
MATH_SCOPE = ".jp-RenderedMarkdown, .jp-MarkdownOutput"


def _asset(name: str) -> str:
    return (ASSETS / name).read_text(encoding="utf-8")


def _inlined_fonts(css: str, folder: Path) -> str:
    """``css`` with each ``@font-face`` source its woff2 file as a ``data:`` URL (woff and ttf dropped)."""
    def source(match: re.Match) -> str:
        data = base64.b64encode((folder / match.group(1)).read_bytes()).decode("ascii")
        return f'src:url(data:font/woff2;base64,{data}) format("woff2")'

    return re.sub(r'src:url\(([^)]+\.woff2)\) format\("woff2"\)(?:,url\([^)]+\) format\("[a-z]+"\))*', source, css)


def _script_text(js: str) -> str:
    """JavaScript safe inside ``<script>``: no closing tag, no source-map comment a browser would fetch."""
    return re.sub(r"//# sourceMappingURL=\S+", "", js).replace("</script", "<\\/script")


@lru_cache(maxsize=1)
def math_scripts() -> str:
    """KaTeX (style with its fonts, script, auto-render) and the call that typesets the page's markdown."""
    css = _inlined_fonts(_asset("katex/katex.min.css"), ASSETS / "katex")
    licence = _asset("katex/LICENSE").replace("</", "<\\/")
    return (
        f"<style>{css}</style>\n"
        f'<script type="text/plain" class="katex-license">\n{licence}\n</script>\n'
        f"<script>\n{_script_text(_asset('katex/katex.min.js'))}\n</script>\n"
        f"<script>\n{_script_text(_asset('katex/auto-render.min.js'))}\n</script>\n"
        "<script>\n"
        f"for (const el of document.querySelectorAll({MATH_SCOPE!r})) {{\n"
        f"  renderMathInElement(el, {{delimiters: {MATH_DELIMITERS}, throwOnError: false}});\n"
        "}\n"
        "document.body.dataset.jointlangMath = String(document.querySelectorAll('.katex').length);\n"
        "</script>\n"
    )


def reveal_resources() -> dict:
    """reveal.js, its style and the white theme (its web-font import dropped: system fonts), inlined."""
    theme = re.sub(r"@import url\([^)]*\);", "", _asset("reveal/theme/white.css"))
    licence = _asset("reveal/LICENSE").replace("*/", "* /")
    return {
        "reveal_js": f"/*! reveal.js\n{licence}\n*/\n" + _script_text(_asset("reveal/reveal.js")),
        "reveal_css": _asset("reveal/reveal.css"),
        "theme_css": theme,
    }


def lecture_notebook(nb, *, slides: bool = False):
    """A copy of ``nb`` for a static page: its views as replay players, no live panel, no widget state;
    for slides without slide marks, a new slide at every heading."""
    from .export import player_markup

    nb = copy.deepcopy(nb)
    # saved widget state would make the page load ipywidgets' renderer from a CDN, and the live
    # widgets need their kernel anyway: the views replay, the other widgets show their text or table
    nb.metadata.pop("widgets", None)
    players = 0
    for cell in nb.cells:
        outputs = cell.get("outputs", [])
        kept = []
        for output in outputs:
            data = output.get("data", {})
            replay = data.get(REPLAY_MIME)
            if isinstance(replay, dict):
                players += 1
                text = str(replay.get("caption", ""))
                output["data"] = {"text/html": player_markup(replay, text), "text/plain": text}
            elif WIDGET_VIEW_MIME in data:
                data.pop(WIDGET_VIEW_MIME)
                if set(data) <= {"text/plain"}:
                    continue  # a live panel: the replay beside it takes its place
            kept.append(output)
        if outputs:
            cell["outputs"] = kept
    if slides and not any("slideshow" in cell.get("metadata", {}) for cell in nb.cells):
        for cell in nb.cells:
            if cell.cell_type == "markdown" and cell.source.lstrip().startswith("#"):
                cell.metadata["slideshow"] = {"slide_type": "slide"}
    nb.metadata["jointlang_players"] = players
    return nb


def _has_math(nb) -> bool:
    return any(cell.cell_type == "markdown" and re.search(r"\$|\\\(|\\\[", cell.source) for cell in nb.cells)


def _page_scripts(nb) -> str:
    from .export import player_scripts

    scripts = math_scripts() if _has_math(nb) else ""
    if nb.metadata.get("jointlang_players"):
        scripts += player_scripts()
    return scripts


def _with_scripts(body: str, scripts: str) -> str:
    at = body.rfind("</body>")
    return body[:at] + scripts + body[at:]


def _named_in_full(resources) -> None:
    """``--output demo.html`` names the whole file: no second extension (nbconvert strips only
    the last one, so ``.replay.html`` would be added to it)."""
    if str(resources.get("unique_key", "")).lower().endswith((".html", ".htm")):
        resources["output_extension"] = ""


class _LecturePage(HTMLExporter):
    """What both lecture exporters share: the project's templates, and the scripts added to the
    page (math, the replay player) after nbconvert wrote it."""

    slides = False  # the notebook prepared for reveal.js (one slide per cell group)

    @default("template_extension")
    def _template_extension_default(self):
        return ".html.j2"

    @default("extra_template_basedirs")
    def _default_extra_template_basedirs(self):
        return [str(TEMPLATES), *super()._default_extra_template_basedirs()]

    def from_notebook_node(self, nb, resources=None, **kw):
        nb = lecture_notebook(nb, slides=self.slides)
        body, resources = super().from_notebook_node(nb, resources=resources, **kw)
        _named_in_full(resources)
        return _with_scripts(body, _page_scripts(nb)), resources


class ReplayHTMLExporter(_LecturePage):
    """One self-contained HTML page of a notebook whose views replay their recorded runs."""

    export_from_notebook = "JointLang lecture page (HTML, views replay)"

    @default("file_extension")
    def _file_extension_default(self):
        return ".replay.html"

    @default("template_name")
    def _template_name_default(self):
        return "jointlang_html"


class ReplaySlidesExporter(_LecturePage, SlidesExporter):
    """reveal.js slides of a notebook, its views replaying, its math typeset, nothing fetched."""

    export_from_notebook = "JointLang slides (reveal.js, views replay)"
    slides = True

    @default("file_extension")
    def _file_extension_default(self):
        return ".slides.html"

    @default("template_name")
    def _template_name_default(self):
        return "jointlang_slides"

    def _init_resources(self, resources):
        resources = super()._init_resources(resources)
        resources["jointlang"] = reveal_resources()
        return resources
