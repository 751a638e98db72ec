"""Serving a study: the listening socket and uvicorn's server, stopped promptly.

uvicorn alone waits for every open connection when asked to stop, and a participant's stream
lasts a whole run: the server here tells the app's streams to end first (`Closing`)."""

from __future__ import annotations

import socket

from trustcli.errors import InputError


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on host:port (0: a free port); InputError when it is taken."""
    try:
        sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(128)
    except OSError as error:
        raise InputError(
            f"cannot listen on {host}:{port} ({error.strerror})", source="--port"
        ) from None
    return sock


#: SIGTERM (or Ctrl-C) ends every open stream, each telling its page, within this [s].
STOP_WITHIN_S = 2


def _closing_server():
    """uvicorn's Server class, made to tell the app's streams to end as soon as it is asked
    to stop (uvicorn is imported here: the `study` extra)."""
    import uvicorn

    class Closing(uvicorn.Server):
        """uvicorn's server, telling the app's streams to end as soon as it is asked to stop
        (uvicorn alone waits for every open connection, and a stream lasts a whole run)."""

        def __init__(self, config, closing):
            super().__init__(config)
            self.closing = closing

        def handle_exit(self, sig, frame):
            self.closing.set()
            super().handle_exit(sig, frame)

    return Closing


def run_server(app, sock: socket.socket) -> None:
    """Serve `app` (`study.app.create_app`) on `sock` until SIGTERM or Ctrl-C, which end its
    open streams, each telling its page, within STOP_WITHIN_S."""
    import uvicorn

    config = uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        timeout_keep_alive=5,
        timeout_graceful_shutdown=STOP_WITHIN_S,
    )
    _closing_server()(config, app.state.closing).run(sockets=[sock])
