"""The kernel's log: ipykernel's per-message debug records are not made when no handler would write
them, and every record a handler would write still is (``--log-level``, ``--debug``)."""

from __future__ import annotations

import logging

from jointlang_kernel.kernel.kernel import _skip_debug_records_no_handler_takes


def _app_log(name: str, handler_level: int) -> tuple[logging.Logger, list[logging.LogRecord]]:
    """A logger as traitlets makes an application's: at DEBUG, not propagating, one handler."""
    log = logging.getLogger(name)
    log.setLevel(logging.DEBUG)
    log.propagate = False
    written: list[logging.LogRecord] = []
    handler = logging.Handler(handler_level)
    handler.emit = written.append
    log.handlers[:] = [handler]
    return log, written


def test_debug_records_are_not_made_when_the_handlers_take_only_warnings():
    log, written = _app_log("jointlang-test-quiet", logging.WARNING)
    _skip_debug_records_no_handler_takes(log)
    assert not log.isEnabledFor(logging.DEBUG)
    log.debug("message %s", "dropped")
    log.warning("kept")
    assert [r.getMessage() for r in written] == ["kept"]


def test_debug_records_are_still_written_with_a_debug_handler():
    log, written = _app_log("jointlang-test-debug", logging.DEBUG)
    _skip_debug_records_no_handler_takes(log)
    log.debug("kept")
    assert [r.getMessage() for r in written] == ["kept"]
