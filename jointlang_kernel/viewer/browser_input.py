"""What the browser sends the kernel, checked before anything acts on it.

A page can send any comm message (a bug, a stale page, a hand-made message), so
every value from it is a number only when finite and in range, and a message the
viewer does not expect is refused with a JointLang message shown in the panel --
never a traitlets traceback, never a silently different arm.
"""

from __future__ import annotations

import math
from typing import Callable

from ..errors import JointLangError

Report = Callable[[JointLangError], None]


class BrowserInputError(JointLangError):
    """A message from the browser that the viewer refuses."""


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def number(value: object, what: str, lo: float | None = None, hi: float | None = None) -> float:
    """``value`` as a finite float within ``[lo, hi]``, or a :class:`BrowserInputError` naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BrowserInputError(f"{what} from the browser is not a number: {_short(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise BrowserInputError(f"{what} from the browser is not a finite number: {_short(value)}")
    if (lo is not None and x < lo) or (hi is not None and x > hi):
        raise BrowserInputError(f"{what} from the browser is {x:g}, outside [{lo:g}, {hi:g}]",
                                hint="the value was refused; the arm did not move")
    return x


def index(value: object, what: str, count: int) -> int:
    """``value`` as an index 0..count-1."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < count:
        raise BrowserInputError(f"{what} from the browser is not one of 0..{count - 1}: {_short(value)}")
    return value


def flag(value: object, what: str) -> bool:
    """``value`` as a bool (a checkbox's state): ``true`` or ``false``, nothing else."""
    if not isinstance(value, bool):
        raise BrowserInputError(f"{what} from the browser is not true or false: {_short(value)}")
    return value


def choice(value: object, what: str, options) -> str:
    """``value`` as one of ``options`` (a menu's labels)."""
    if not isinstance(value, str) or value not in options:
        raise BrowserInputError(f"{what} from the browser is not one of {', '.join(options)}: {_short(value)}")
    return value


def _finite_everywhere(value: object) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, (list, tuple)):
        return all(_finite_everywhere(v) for v in value)
    if isinstance(value, dict):
        return all(_finite_everywhere(v) for v in value.values())
    return True


def _expects(widget, content: dict) -> bool:
    """Whether a custom message is one the widget has a use for: a button's click, or any message
    to a widget that reads its own (and refuses what it does not know)."""
    from ipywidgets import Button, Widget

    if type(widget)._handle_custom_msg is not Widget._handle_custom_msg:
        return True
    return isinstance(widget, Button) and content.get("event") == "click"


def guard_messages(widget, report: Report, *, accepts_updates: bool = True) -> None:
    """Route ``widget``'s comm messages through checks: an update of a trait the widget does not
    sync, a value its trait refuses or a non-finite number, and any method but ``update``,
    ``request_state`` and ``custom``, become one ``report`` (a JointLang message) instead of a
    traitlets traceback.  ``accepts_updates=False``: the kernel owns every value of the widget
    (the browser only sends typed messages), so an update is refused whatever it holds."""
    comm = getattr(widget, "comm", None)
    if comm is None:
        return
    name = type(widget).__name__

    def handle(msg) -> None:
        try:
            data = msg.get("content", {}).get("data", {}) if isinstance(msg, dict) else {}
            method = data.get("method") if isinstance(data, dict) else None
            if method == "update":
                state = data.get("state")
                if not accepts_updates:
                    raise BrowserInputError(f"the browser tried to set {', '.join(map(str, state or {}))} of the {name}, "
                                            "which only the kernel sets")
                if not isinstance(state, dict):
                    raise BrowserInputError(f"a malformed update of the {name} from the browser: {_short(data)}")
                synced = set(widget.keys)
                unknown = sorted(str(k) for k in state if k not in synced)
                if unknown:
                    raise BrowserInputError(f"the browser sent unknown settings ({', '.join(unknown)}) for the {name}")
                if not _finite_everywhere(state):
                    raise BrowserInputError(f"the browser sent a value that is not a finite number for the "
                                            f"{name}: {_short(state)}")
                if "buffer_paths" in data:
                    from ipywidgets.widgets.widget import _put_buffers

                    _put_buffers(state, data["buffer_paths"], msg.get("buffers") or [])
                try:
                    widget.set_state(state)
                except (Exception,) as exc:  # traitlets' TraitError and friends
                    raise BrowserInputError(f"the {name} refused a value from the browser: {exc}") from None
            elif method == "request_state":
                widget.send_state()
            elif method == "custom" and isinstance(data.get("content"), dict):
                if not _expects(widget, data["content"]):
                    raise BrowserInputError(f"the {name} got a message it does not understand: {_short(data)}")
                widget._handle_custom_msg(data["content"], msg.get("buffers") or [])
            else:
                raise BrowserInputError(f"the {name} got a message it does not understand: {_short(data)}")
        except JointLangError as err:
            report(err)
        except Exception as exc:  # a bug: still a message in the panel, not a traceback
            report(JointLangError(f"internal error: {type(exc).__name__}: {exc}",
                                  hint="this is a bug in JointLang, not in your code"))

    comm.on_msg(handle)
