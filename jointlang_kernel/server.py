"""The Jupyter server's kernel websocket with each message sent at once (TCP_NODELAY).

jupyter_server leaves Nagle's algorithm on for its kernel websockets, so of the small messages
one cell sends back (status, execute_input, execute_reply, status) the later ones wait until the
first is acknowledged, and a receiver with nothing to send acknowledges only when its delayed-ACK
timer runs out (40 ms on Linux): about 40 ms on every cell's round trip, through a hub's proxy or
straight to the server, for any kernel.  jupyter_server has no setting of its own for it; this
connection class is its default one with the flag set::

    c.ServerApp.kernel_websocket_connection_class = "jointlang_kernel.server.NoDelayKernelWebsocketConnection"

(``binder/postBuild`` writes that into the image's Jupyter configuration.)
"""

from __future__ import annotations

from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection

#: The dotted name the server's configuration takes.
CLASS_NAME = "jointlang_kernel.server.NoDelayKernelWebsocketConnection"


class NoDelayKernelWebsocketConnection(ZMQChannelsWebsocketConnection):
    """jupyter_server's kernel websocket connection, its socket without Nagle's algorithm."""

    def connect(self):
        self.websocket_handler.set_nodelay(True)
        return super().connect()
