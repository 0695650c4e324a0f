"""`physmem mcp` (also `physmem-mcp`): PhysMem as an MCP server, over stdio or streamable HTTP.

The key comes from ``--key`` or, kept out of the process list, from ``PHYSMEM_KEY``.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

from physmem_client.mcp.spaces import HIDDEN, SpaceClients

if TYPE_CHECKING:
    from physmem_client.mcp.server import PhysMemServer

LOOPBACK = ("127.0.0.1", "localhost", "::1")
LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR")
log = logging.getLogger("physmem.mcp")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--server",
        default=os.environ.get("PHYSMEM_URL", "http://127.0.0.1:8000"),
        help="the PhysMem service (default $PHYSMEM_URL or http://127.0.0.1:8000)",
    )
    parser.add_argument("--key", help="API key (default $PHYSMEM_KEY, which keeps it out of ps)")
    parser.add_argument(
        "--space",
        default=os.environ.get("PHYSMEM_SPACE", ""),
        help="the space tools act on when a call names none (default $PHYSMEM_SPACE)",
    )
    parser.add_argument("--transport", choices=["stdio", "http"], default="stdio")
    parser.add_argument("--host", default="127.0.0.1", help="http only (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8765, help="http only (default 8765)")
    parser.add_argument("--log-level", choices=LEVELS, default="WARNING", help="on stderr")


class ScrubbingFormatter(logging.Formatter):
    """Formats as usual, then blanks the key wherever it shows, tracebacks included."""

    def __init__(self, secret: str) -> None:
        super().__init__("%(asctime)s %(levelname)s %(name)s: %(message)s")
        self._secret = secret

    def format(self, record: logging.LogRecord) -> str:
        return super().format(record).replace(self._secret, HIDDEN)


def _log_to_stderr(level: str, secret: str) -> None:
    # stdout carries the protocol on stdio: every log line goes to stderr.
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(ScrubbingFormatter(secret))
    logging.basicConfig(level=level, handlers=[handler], force=True)
    # httpx logs every request at INFO; only its warnings are news here.
    logging.getLogger("httpx").setLevel(max(logging.WARNING, logging.getLevelName(level)))


async def _stdio(server: PhysMemServer) -> None:
    async with server.spaces:
        await server.run_stdio_async()


async def _http(server: PhysMemServer, host: str, port: int, level: str) -> None:
    import uvicorn

    app = server.streamable_http_app(host=host)
    config = uvicorn.Config(
        app, host=host, port=port, log_level=level.lower(), log_config=None, access_log=False
    )
    async with server.spaces:
        await uvicorn.Server(config).serve()


def run(args: argparse.Namespace) -> int:
    key = args.key or os.environ.get("PHYSMEM_KEY", "")
    if not key:
        print("physmem mcp: no key: pass --key or set PHYSMEM_KEY", file=sys.stderr)
        return 2
    try:
        import anyio

        from physmem_client.mcp.server import build_server
    except ImportError as error:
        print(
            f"physmem mcp: {error.name} is missing: pip install 'physmem-client[mcp]'",
            file=sys.stderr,
        )
        return 2
    _log_to_stderr(args.log_level, key)
    server = build_server(SpaceClients(args.server, key, args.space))
    if args.transport == "stdio":
        anyio.run(_stdio, server)
        return 0
    if args.host not in LOOPBACK:
        log.warning(
            "serving MCP on %s: whoever reaches this port acts with the key's rights", args.host
        )
    anyio.run(_http, server, args.host, args.port, args.log_level)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="physmem-mcp", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))
