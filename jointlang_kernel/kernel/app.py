"""Entry point of the kernel process (``python -m jointlang_kernel -f CONNECTION_FILE``)."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> None:
    """Launch the JointLang kernel under ipykernel's application (ports, heartbeat, signals)."""
    # The Python debugger cannot step through JointLang, and kernel.json says so; keeping
    # debugpy out saves its import at start-up and its "frozen modules" warning on stderr.
    sys.modules.setdefault("debugpy", None)  # type: ignore[arg-type]
    # JointLang answers completion requests itself; IPython's completer, which the kernel's shell
    # still builds, imports jedi when it can (a seventh of ipykernel's import time) and copes without.
    sys.modules.setdefault("jedi", None)  # type: ignore[arg-type]
    # lark imports the third-party `regex` module whenever it is installed, though JointLang's grammar
    # uses only `re`; nothing else in this process needs it, and its import is a sizeable part of
    # the session build the first cell waits for.
    sys.modules.setdefault("regex", None)  # type: ignore[arg-type]

    from jointlang_kernel.kernel.runner import process_runner

    process_runner()    # the session's build (numpy, lark, the language) starts beside ipykernel's imports

    from ipykernel.kernelapp import IPKernelApp

    from jointlang_kernel.kernel.kernel import JointLangKernel

    IPKernelApp.launch_instance(argv=argv, kernel_class=JointLangKernel)


if __name__ == "__main__":
    main()
