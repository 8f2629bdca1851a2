"""Entry point of the kernel process (``python -m jointlang_kernel -f CONNECTION_FILE``)."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> None:
    """Launch the JointLang kernel under ipykernel's application (ports, heartbeat, signals)."""
    # The Python debugger cannot step through JointLang, and kernel.json says so; keeping
    # debugpy out saves its import at start-up and its "frozen modules" warning on stderr.
    sys.modules.setdefault("debugpy", None)  # type: ignore[arg-type]

    from ipykernel.kernelapp import IPKernelApp

    from jointlang_kernel.kernel.kernel import JointLangKernel

    IPKernelApp.launch_instance(argv=argv, kernel_class=JointLangKernel)


if __name__ == "__main__":
    main()
