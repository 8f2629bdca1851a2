"""The one way text reaches HTML in the viewer: escaped.

Arm and scene files are shared between students, cells are typed by them and values come back from the
browser, so any string may hold markup; every HTML the viewer builds puts such text through ``text``.
"""

from __future__ import annotations

import html


def text(value: object) -> str:
    """``value`` as HTML text: ``&``, ``<``, ``>``, ``"`` and ``'`` escaped (safe in content and attributes)."""
    return html.escape(str(value), quote=True)
