"""Output throttling: a cell that prints without end must not freeze the browser.

The interpreter's ``printf``/``disp`` write through a :class:`ThrottledWriter`.
It forwards the first ``max_lines`` lines (or ``max_chars`` characters) of a cell
as they happen, then only counts what follows, keeping the last ``tail_lines``
lines. When the cell ends, :meth:`ThrottledWriter.finish` writes the kept tail and
one line saying how much was left out. Forwarding is to a stream resolved at call
time (the kernel's ``sys.stdout``, which ipykernel batches into ``stream``
messages parented to the running request).
"""

from __future__ import annotations

import sys
from collections import deque
from typing import Callable

__all__ = ["ThrottledWriter", "DEFAULT_MAX_LINES", "DEFAULT_MAX_CHARS", "DEFAULT_TAIL_LINES"]

DEFAULT_MAX_LINES = 2000
DEFAULT_MAX_CHARS = 200_000
DEFAULT_TAIL_LINES = 20


def _stdout_write(text: str) -> None:
    sys.stdout.write(text)


class ThrottledWriter:
    """A ``write(text)`` callable that stops forwarding after a per-cell budget."""

    def __init__(
        self,
        sink: Callable[[str], object] = _stdout_write,
        *,
        max_lines: int = DEFAULT_MAX_LINES,
        max_chars: int = DEFAULT_MAX_CHARS,
        tail_lines: int = DEFAULT_TAIL_LINES,
        notice_sink: Callable[[str], object] | None = None,
    ) -> None:
        self.sink = sink
        self.notice_sink = notice_sink or sink
        self.max_lines = max_lines
        self.max_chars = max_chars
        self.tail_lines = tail_lines
        self.max_partial = 2000     # of an endless unfinished line, keep only its end
        self.start_cell()

    def start_cell(self) -> None:
        """Reset the budget; called at the start of every cell."""
        self.lines_shown = 0
        self.chars_shown = 0
        self.lines_dropped = 0
        self.throttled = False
        self.fired = ""             # which budget stopped the forwarding: "lines" or "characters"
        self._partial = ""          # an unfinished dropped line
        self._tail: deque[str] = deque(maxlen=self.tail_lines)

    def __call__(self, text: str) -> None:
        self.write(text)

    def write(self, text: str) -> None:
        if not text:
            return
        if self.throttled:
            self._drop(text)
            return
        lines_left = self.max_lines - self.lines_shown
        chars_left = self.max_chars - self.chars_shown
        newlines = text.count("\n")
        if newlines < lines_left and len(text) <= chars_left:
            self.lines_shown += newlines
            self.chars_shown += len(text)
            self.sink(text)
            return
        # Forward up to the budget (whole lines where possible), drop the rest.
        cut = min(len(text), chars_left)
        pos = -1
        for _ in range(lines_left):
            pos = text.find("\n", pos + 1, cut)
            if pos < 0:
                break
        lines_fired = newlines >= lines_left and (lines_left == 0 or pos >= 0)
        if lines_fired and pos >= 0:
            cut = pos + 1
        self.fired = "lines" if lines_fired else "characters"
        shown = text[:cut]
        if shown:
            self.sink(shown)
        self.lines_shown += shown.count("\n")
        self.chars_shown += len(shown)
        self.throttled = True
        self._drop(text[cut:])

    def _drop(self, text: str) -> None:
        if not text:
            return
        pieces = text.split("\n")
        if len(pieces) == 1:
            self._partial = (self._partial + text)[-self.max_partial:]
            return
        self.lines_dropped += len(pieces) - 1
        finished = [self._partial + pieces[0], *pieces[1:-1]][-self.tail_lines:] if self.tail_lines else []
        self._tail.extend(line[: self.max_partial] for line in finished)
        self._partial = pieces[-1][-self.max_partial:]

    def finish(self) -> None:
        """End of the cell: show the kept tail and how much was left out."""
        if not self.throttled:
            return
        if self.lines_dropped or self._partial:
            hidden = self.lines_dropped - len(self._tail)
            if hidden > 0:
                budget = (f"{self.max_lines} lines" if self.fired == "lines"
                          else f"{self.max_chars:,} characters")
                self.notice_sink(
                    f"warning: output throttled: the cell printed more than {budget}, the most a cell shows; "
                    f"{hidden} line{'s' if hidden != 1 else ''} not shown, the last "
                    f"{len(self._tail) + bool(self._partial)} follow\n"
                )
            tail = "\n".join(self._tail)
            if self._tail:
                tail += "\n"
            if self._partial:
                tail += self._partial
            if tail:
                self.sink(tail)
        self.start_cell()
