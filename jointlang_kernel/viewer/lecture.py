"""``jupyter nbconvert --to jointlang_html``: a lecture page where every view replays its run in 3D.

The exporter is JupyterLab's HTML page (nbconvert's ``lab`` template) with two
changes: every stored view of the notebook (its :data:`.publish.REPLAY_MIME`
data, written into the notebook at the end of every run) becomes the replay
player that ``%export html`` writes -- play, pause, scrub -- and meshcat's
bundle and the player's script are embedded once per page, however many views
it holds.  The page fetches nothing when opened (the template drops require.js,
MathJax and mermaid, and the exporter the saved widget state, which nbconvert
would load from a CDN), so it works offline from a file.  It is registered as an ``nbconvert.exporters`` entry point.
"""

from __future__ import annotations

import copy
from pathlib import Path

from nbconvert.exporters import HTMLExporter
from traitlets import default

from .publish import REPLAY_MIME

TEMPLATES = Path(__file__).resolve().parent / "templates"


class ReplayHTMLExporter(HTMLExporter):
    """One self-contained HTML page of a notebook whose views replay their recorded runs."""

    export_from_notebook = "JointLang lecture page (HTML, views replay)"

    @default("template_name")
    def _template_name_default(self):
        return "jointlang_html"

    @default("extra_template_basedirs")
    def _default_extra_template_basedirs(self):
        return [str(TEMPLATES), *super()._default_extra_template_basedirs()]

    def from_notebook_node(self, nb, resources=None, **kw):
        from .export import player_markup, player_scripts

        nb = copy.deepcopy(nb)
        # saved widget state would make the page load ipywidgets' renderer from a CDN, and the live
        # widgets need their kernel anyway: the views replay, the other widgets show their text
        nb.metadata.pop("widgets", None)
        players = 0
        for cell in nb.cells:
            for output in cell.get("outputs", []):
                replay = output.get("data", {}).get(REPLAY_MIME)
                if not isinstance(replay, dict):
                    continue
                players += 1
                text = str(replay.get("caption", ""))
                output["data"] = {"text/html": player_markup(replay, text), "text/plain": text}
        body, resources = super().from_notebook_node(nb, resources=resources, **kw)
        if players:
            at = body.rfind("</body>")
            body = body[:at] + player_scripts() + body[at:]
        return body, resources
