"""The Jupyter server's kernel websocket with each message sent at once (TCP_NODELAY), and the
configuration the image gives its single-user servers (:data:`IMAGE_SERVER_CONFIG`).

jupyter_server leaves Nagle's algorithm on for its kernel websockets, so of the small messages
one cell sends back (status, execute_input, execute_reply, status) the later ones wait until the
first is acknowledged, and a receiver with nothing to send acknowledges only when its delayed-ACK
timer runs out (40 ms on Linux): about 40 ms on every cell's round trip, through a hub's proxy or
straight to the server, for any kernel.  jupyter_server has no setting of its own for it; this
connection class is its default one with the flag set::

    c.ServerApp.kernel_websocket_connection_class = "jointlang_kernel.server.NoDelayKernelWebsocketConnection"

(``binder/postBuild`` writes that into the image's Jupyter configuration.)

jupyter_client also keeps a kernel's first ports for its restarts (``cache_ports``, its default
over TCP).  Each server picks free ports on its own, so where many servers start kernels at the
same moment on one machine (a hub's local-process or systemd spawner, a class opening a notebook),
two can pick the same port; the kernel that binds it second fails, and then fails its five
restarts on that same port and is removed (seen once in three 20-student runs of
``benchmarks/hub/run.py``).  Without the cache, each restart picks new ports, so such a kernel is
back after one restart.
"""

from __future__ import annotations

from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection

#: The dotted name the server's configuration takes.
CLASS_NAME = "jointlang_kernel.server.NoDelayKernelWebsocketConnection"

#: The image's single-user server settings (``jupyter_server_config.json`` sections), read by
#: ``binder/postBuild`` and by the hub benchmark's servers.
IMAGE_SERVER_CONFIG = {
    "ServerApp": {"kernel_websocket_connection_class": CLASS_NAME},
    "KernelManager": {"cache_ports": False},
}


class NoDelayKernelWebsocketConnection(ZMQChannelsWebsocketConnection):
    """jupyter_server's kernel websocket connection, its socket without Nagle's algorithm."""

    def connect(self):
        self.websocket_handler.set_nodelay(True)
        return super().connect()
