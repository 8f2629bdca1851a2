"""The stored view's picture, read back from the HTML a saved notebook keeps (the SVG is the image of
its ``<figure>``; no other output carries it, so nbconvert's LaTeX and PDF exports take the caption)."""

from __future__ import annotations

import base64
import re

_IMAGE = re.compile(r'<img src="data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)"')


def stored_svg(data: dict) -> str:
    """The SVG text of a stored view's mime bundle ``data``."""
    found = _IMAGE.search(data["text/html"])
    assert found, data["text/html"][:200]
    return base64.b64decode(found.group(1)).decode("utf-8")
