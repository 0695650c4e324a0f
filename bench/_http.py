"""A lean HTTP/1.1 keep-alive client over asyncio streams, for load generation only.

A general client spends milliseconds of CPU per request; on a two-core machine that shares its
cores with the server, the generator would then measure itself. This one sends prebuilt bytes
and reads a Content-Length body, nothing more.
"""

from __future__ import annotations

import asyncio
import json
from typing import Any
from urllib.parse import urlencode, urlsplit


class Connection:
    def __init__(self, base_url: str, key: str) -> None:
        parts = urlsplit(base_url)
        self.host, self.port = parts.hostname or "127.0.0.1", parts.port or 80
        self.headers = f"Host: {self.host}:{self.port}\r\nAuthorization: Bearer {key}\r\n"
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def _open(self) -> tuple[asyncio.StreamReader, asyncio.StreamWriter]:
        if self.reader is None or self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        return self.reader, self.writer

    async def request(
        self, method: str, path: str, body: Any = None, params: dict[str, Any] | None = None
    ) -> tuple[int, bytes]:
        """One request; a keep-alive connection the server closed while idle is reopened once,
        as any HTTP client does (every request sent here is safe to repeat)."""
        try:
            return await self._request(method, path, body, params)
        except (ConnectionError, asyncio.IncompleteReadError):
            await self.close()
            return await self._request(method, path, body, params)

    async def _request(
        self, method: str, path: str, body: Any, params: dict[str, Any] | None
    ) -> tuple[int, bytes]:
        if params:
            path = f"{path}?{urlencode(params)}"
        payload = b"" if body is None else json.dumps(body).encode()
        head = f"{method} {path} HTTP/1.1\r\n{self.headers}Content-Length: {len(payload)}\r\n"
        if payload:
            head += "Content-Type: application/json\r\n"
        reader, writer = await self._open()
        writer.write(head.encode() + b"\r\n" + payload)
        await writer.drain()
        status_line = await reader.readline()
        if not status_line:
            await self.close()
            raise ConnectionError("the server closed the connection")
        status = int(status_line.split()[1])
        length = 0
        while True:
            line = await reader.readline()
            if line in (b"\r\n", b"\n", b""):
                break
            name, _, value = line.decode("latin-1").partition(":")
            if name.lower() == "content-length":
                length = int(value.strip())
        data = await reader.readexactly(length) if length else b""
        return status, data

    async def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
        self.reader = self.writer = None
