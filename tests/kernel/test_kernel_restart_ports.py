"""The image's servers restart a kernel on new ports (``IMAGE_SERVER_CONFIG``'s ``cache_ports``):
a kernel that lost a port to another server's kernel starting at the same moment comes back after
one restart instead of failing every restart on that same port. Pinned on jupyter_client's own
KernelManager with the real kernel, restarted as the server's restarter restarts a kernel that
died while starting (``newports=True``); jupyter_client's default keeps the first ports."""

from __future__ import annotations

import pytest
from jupyter_client.manager import KernelManager
from traitlets.config import Config

from jointlang_kernel.server import IMAGE_SERVER_CONFIG
from kernels import kernel_env

pytestmark = [pytest.mark.slow, pytest.mark.timeout(180)]

PORTS = ("shell_port", "iopub_port", "stdin_port", "hb_port", "control_port")


def _ports_over_a_restart(tmp_path, config: Config) -> tuple[tuple[int, ...], tuple[int, ...]]:
    km = KernelManager(kernel_name="jointlang", config=config)
    km.start_kernel(env=kernel_env(tmp_path / "ipython"), cwd=str(tmp_path))
    try:
        before = tuple(getattr(km, name) for name in PORTS)
        km.restart_kernel(now=True, newports=True)
        after = tuple(getattr(km, name) for name in PORTS)
        kc = km.client()
        kc.start_channels()
        try:
            kc.wait_for_ready(timeout=60)   # the restarted kernel answers on its ports
        finally:
            kc.stop_channels()
        return before, after
    finally:
        km.shutdown_kernel(now=True)


def test_with_the_images_configuration_a_restart_takes_new_ports(tmp_path):
    before, after = _ports_over_a_restart(tmp_path, Config(IMAGE_SERVER_CONFIG))
    assert before != after


def test_jupyter_clients_default_restarts_on_the_first_ports(tmp_path):
    before, after = _ports_over_a_restart(tmp_path, Config())
    assert before == after      # the loser of a port race fails each restart on the same port
