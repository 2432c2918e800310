"""The station's web server (extra ``station``: Starlette and uvicorn).

Routes: ``/`` the page, ``/static/...`` its script and style (package data, no build
step), ``/ws`` the WebSocket (binary messages: feed JPEGs at ``feed_fps``; text messages:
``setup`` once, ``state`` whenever it changes and every second, ``ok`` / ``error`` replies to
commands), ``POST /api/command`` (a command as JSON; 400 with the field named when invalid)
and ``GET /api/state``. It binds to 127.0.0.1 unless ``host`` says otherwise, and refuses
commands and WebSockets whose ``Origin`` is another site's.
"""

from __future__ import annotations

import asyncio
import json
from importlib import resources
from typing import Any

from ..errors import BiDemoSynError, MissingExtraError
from .requests import RequestError, parse_command
from .station import Station

STATIC = ("station.js", "station.css")
"""The files served under ``/static/`` (``station/web/``)."""


def _starlette():
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as exc:
        raise MissingExtraError(exc.name or "starlette", "station", "bidemosyn station") from None


def same_origin(headers) -> bool:
    """True unless the request names an ``Origin`` other than the page's own host: another
    site open in the operator's browser may not drive the station."""
    from urllib.parse import urlsplit

    origin = headers.get("origin")
    return origin is None or urlsplit(origin).netloc == headers.get("host")


def _web(name: str) -> bytes:
    return resources.files("bidemosyn.station").joinpath("web", name).read_bytes()


def build_app(station: Station):
    """The Starlette app serving ``station``."""
    _starlette()
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.requests import Request
    from starlette.responses import JSONResponse, Response
    from starlette.routing import Route, WebSocketRoute
    from starlette.websockets import WebSocket, WebSocketDisconnect

    async def index(request: Request) -> Response:
        return Response(_web("index.html"), media_type="text/html; charset=utf-8",
                        headers={"Cache-Control": "no-store"})

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in STATIC:
            return JSONResponse({"error": f"no static file {name!r}", "field": "path"}, status_code=404)
        kind = "text/javascript" if name.endswith(".js") else "text/css"
        return Response(_web(name), media_type=f"{kind}; charset=utf-8", headers={"Cache-Control": "no-store"})

    async def run_command(raw: Any) -> dict[str, Any]:
        try:
            cmd = parse_command(raw, station.objects, station.size)
            return await run_in_threadpool(station.command, cmd)
        except RequestError as exc:
            return exc.to_json()
        except BiDemoSynError as exc:
            return {"type": "error", "field": getattr(exc, "field", None) or "type", "message": str(exc)}

    async def api_command(request: Request) -> Response:
        if not same_origin(request.headers):
            return JSONResponse({"type": "error", "field": "origin", "message": "field 'origin': commands come "
                                 "from the station's own page only"}, status_code=403)
        body = await request.body()
        reply = await run_command(body)
        return JSONResponse(reply, status_code=400 if reply["type"] == "error" else 200)

    async def api_state(request: Request) -> Response:
        return JSONResponse({**station.state(), "setup": station.setup(), "frames": station.frames()})

    async def api_last_png(request: Request) -> Response:
        version, capture, png = station.picture()
        if not png:
            return JSONResponse({"error": "no cycle yet", "field": "path"}, status_code=404)
        return Response(png, media_type="image/png", headers={
            "Cache-Control": "no-store", "X-Picture-Version": str(version), "X-Capture": capture or ""})

    async def ws(socket: WebSocket) -> None:
        if not same_origin(socket.headers):
            await socket.close(code=1008)
            return
        await socket.accept()
        period = 1.0 / station.config.feed_fps
        sent_state, sent_setup, last_state_t = -1, None, 0.0
        loop = asyncio.get_running_loop()

        async def receive() -> None:
            while True:
                msg = await socket.receive_text()
                await socket.send_text(json.dumps(await run_command(msg)))

        reader = asyncio.create_task(receive())
        try:
            while not reader.done():
                t0 = loop.time()
                setup = station.setup()
                if setup != sent_setup:
                    await socket.send_text(json.dumps(setup))
                    sent_setup = setup
                version, jpeg = station.jpeg()
                if jpeg:
                    await socket.send_bytes(jpeg)
                if station.state_version != sent_state or t0 - last_state_t > 1.0:
                    sent_state, last_state_t = station.state_version, t0
                    await socket.send_text(json.dumps(station.state()))
                await asyncio.wait([reader], timeout=max(0.0, period - (loop.time() - t0)))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            reader.cancel()

    routes = [Route("/", index), Route("/static/{name}", static), Route("/api/command", api_command, methods=["POST"]),
              Route("/api/state", api_state), Route("/api/last.png", api_last_png), WebSocketRoute("/ws", ws)]
    return Starlette(routes=routes)


class Server:
    """uvicorn serving the app in this process; :meth:`start` returns once it listens."""

    def __init__(self, station: Station, host: str = "127.0.0.1", port: int = 8765):
        _starlette()
        import uvicorn

        self.station = station
        config = uvicorn.Config(build_app(station), host=host, port=port, log_level="warning", lifespan="off",
                                ws_max_size=1 << 16, ws="websockets-sansio")
        self.server = uvicorn.Server(config)

    @property
    def port(self) -> int:
        """The port it listens on (the one given, or the one picked for port 0)."""
        for s in self.server.servers:
            for sock in s.sockets:
                return int(sock.getsockname()[1])
        return 0

    def run(self) -> None:
        """Serve until interrupted (Ctrl-C)."""
        self.server.run()

    def start(self) -> "Server":
        """Serve on a background thread (tests, benchmarks)."""
        import threading
        import time

        self._thread = threading.Thread(target=self.server.run, name="station-server", daemon=True)
        self._thread.start()
        while not self.server.started:
            if not self._thread.is_alive():
                raise BiDemoSynError("the station's web server did not start (is the port in use?)")
            time.sleep(0.02)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        if getattr(self, "_thread", None) is not None:
            self._thread.join(timeout=10)


def serve(station: Station, host: str = "127.0.0.1", port: int = 8765) -> None:
    """Serve the page of ``station`` until interrupted."""
    Server(station, host, port).run()
