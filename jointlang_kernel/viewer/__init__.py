"""The live 3D arm view: meshcat over the kernel's own comm channel.

* :class:`HeadlessView` -- a robot observer that records the meshcat commands it
  would send (tests, and any place without a browser);
* :class:`ArmViewWidget` -- the anywidget carrying those commands to the browser;
* :func:`view_panel` (``%view``), :func:`dh_editor` (``%dh``),
  :func:`show_camera` (``%camera``) and :func:`export_html` (``%export html``).
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    # meshcat imports its ZMQ server module, which uses a deprecated pyzmq API; the view never
    # starts that server (it talks over the kernel's comm), so the warning is noise for students.
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat  # noqa: F401

from .view import ArmView, HeadlessView, WidgetView
from .widget import ArmViewWidget


def view_panel(session, **kwargs):
    """The ``%view`` panel: the 3D arm beside joint sliders and controls (an ipywidgets box).

    Displaying it also writes its stored view (see :mod:`.publish`)."""
    from .panel import view_panel as build
    from .publish import publish_view_panel

    box = build(session, **kwargs)
    publish_view_panel(box)
    return box


def dh_editor(session):
    """The ``%dh`` editor: an editable table of the arm's DH parameters (an ipywidgets box);
    displayed, it keeps the table as HTML for pages without the kernel."""
    from .dh_table import dh_editor as build
    from .publish import publish_dh_editor

    box = build(session)
    publish_dh_editor(box, session)
    return box


def show_camera(session):
    """``%camera``: the camera's picture beside every live view; returns the output for under the cell."""
    from .camera_view import show_camera as show

    return show(session)


def export_html(session, path):
    """Write the self-contained replay page of the last run; returns the path written."""
    from .export import export_html as write

    return write(session, path)


__all__ = ["ArmView", "ArmViewWidget", "HeadlessView", "WidgetView", "dh_editor", "export_html", "show_camera",
           "view_panel"]
