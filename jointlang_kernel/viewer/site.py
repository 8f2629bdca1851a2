"""``jointlang site NOTEBOOK|FOLDER... --out FOLDER``: a course as a folder of offline pages.

Each notebook becomes its lecture page (``NAME.replay.html``) and its slides (``NAME.slides.html``)
through the exporters of :mod:`.lecture`, and ``index.html`` links them under the notebooks' own
titles (their first heading).  Every page is self-contained and links are relative, so the folder
works from ``file://`` on a machine with no network, or copied to any web server as it is.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import JointLangError
from ..files import write_file
from .markup import text

INDEX_CSS = """
body { font: 16px/1.5 system-ui, sans-serif; max-width: 52em; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } li { margin: 0.4em 0; } .views { color: #666; font-size: 0.9em; }
a { color: #1a5fb4; }
"""


def course_notebooks(sources) -> list[Path]:
    """The notebooks named, a folder standing for its own ``*.ipynb``, in the order of their names
    (the course's ``01_...``, ``02_...``)."""
    found: list[Path] = []
    for source in sources:
        path = Path(source)
        if path.is_dir():
            found += sorted(p for p in path.glob("*.ipynb") if p.is_file())
        elif path.is_file() and path.suffix == ".ipynb":
            found.append(path)
        else:
            raise JointLangError(f"'{source}' is neither a notebook (.ipynb) nor a folder of notebooks",
                                 hint="name the course's notebooks or their folder, e.g. notebooks/solutions")
    if not found:
        raise JointLangError("no notebook to publish", hint="name a folder that holds .ipynb files")
    stems: dict[str, Path] = {}
    for path in found:
        if path.stem in stems and stems[path.stem].resolve() != path.resolve():
            raise JointLangError(f"two notebooks are both named '{path.stem}': {stems[path.stem]} and {path}",
                                 hint="publish one of them, or rename it")
        stems[path.stem] = path
    return sorted(stems.values(), key=lambda p: p.stem)


def notebook_title(nb, fallback: str) -> str:
    """The notebook's first markdown heading, without its markup."""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#"):
                    title = re.sub(r"[*_`]", "", line.lstrip("#")).strip()
                    if title:
                        return title
    return fallback


def build_site(sources, out) -> Path:
    """Write every notebook's page and slides and the index into ``out``; the index's path.

    ``out`` is the folder the instructor names (made if missing); every page is written inside it by
    the write rule (atomic, no link followed), so a page never lands elsewhere nor half-written."""
    import nbformat

    from .lecture import ReplayHTMLExporter, ReplaySlidesExporter
    from .publish import REPLAY_MIME

    notebooks = course_notebooks(sources)
    target = Path(out)
    entries = []
    try:
        target.mkdir(parents=True, exist_ok=True)
        for path in notebooks:
            nb = nbformat.read(path, as_version=4)
            resources = {"metadata": {"name": path.stem, "path": str(path.parent)}}
            views = sum(REPLAY_MIME in o.get("data", {}) for c in nb.cells for o in c.get("outputs", []))
            names = []
            for exporter in (ReplayHTMLExporter(), ReplaySlidesExporter()):
                body, _ = exporter.from_notebook_node(nb, resources=dict(resources))
                name = path.stem + exporter.file_extension
                write_file(name, body, target, what="jointlang site")
                names.append(name)
            entries.append((notebook_title(nb, path.stem), names, views))
        items = "\n".join(
            f'<li><a href="{text(page)}">{text(title)}</a> &middot; <a href="{text(slides)}">slides</a>'
            f' <span class="views">({views} replay{"" if views == 1 else "s"})</span></li>'
            for title, (page, slides), views in entries)
        index_html = (
            '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="generator" content="JointLang">\n<title>JointLang course</title>\n'
            f"<style>{INDEX_CSS}</style>\n</head>\n<body>\n<h1>JointLang course</h1>\n"
            f'<ol class="jointlang-course">\n{items}\n</ol>\n</body>\n</html>\n')
        index = write_file("index.html", index_html, target, what="jointlang site")
    except OSError as err:
        raise JointLangError(f"could not write the site into '{target}': {err.strerror or err}",
                             hint="check that the folder is writable") from None
    return index
