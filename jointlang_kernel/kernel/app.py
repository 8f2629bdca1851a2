"""Entry point of the kernel process (``python -m jointlang_kernel -f CONNECTION_FILE``)."""

from __future__ import annotations


def main(argv: list[str] | None = None) -> None:
    """Launch the JointLang kernel under ipykernel's application (ports, heartbeat, signals)."""
    from ipykernel.kernelapp import IPKernelApp

    from jointlang_kernel.kernel.kernel import JointLangKernel

    IPKernelApp.launch_instance(argv=argv, kernel_class=JointLangKernel)


if __name__ == "__main__":
    main()
