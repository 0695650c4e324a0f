"""A real HTTP server on loopback that fails the first requests, to test client retries."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import httpx


@contextmanager
def flaky_server(
    failures: list[tuple[int, dict[str, str]]], answer: dict[str, object]
) -> Iterator[tuple[str, list[str]]]:
    """Answers each status in ``failures`` in turn, then ``answer`` with 200."""
    seen: list[str] = []
    remaining = list(failures)

    class Handler(BaseHTTPRequestHandler):
        def _reply(self) -> None:
            length = int(self.headers.get("content-length") or 0)
            if length:
                self.rfile.read(length)
            seen.append(f"{self.command} {self.path}")
            status, headers = remaining.pop(0) if remaining else (200, {})
            body = json.dumps(answer if status == 200 else {"detail": "try later"}).encode()
            self.send_response(status)
            self.send_header("content-type", "application/json")
            self.send_header("content-length", str(len(body)))
            for key, value in headers.items():
                self.send_header(key, value)
            self.end_headers()
            self.wfile.write(body)

        do_GET = do_POST = _reply  # noqa: N815

        def log_message(self, *_: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}", seen
    finally:
        server.shutdown()
        server.server_close()


@contextmanager
def lossy_proxy(target: str, lose: int) -> Iterator[str]:
    """Forwards every request to ``target``; for the first ``lose`` POSTs the answer is lost
    after the request was served (a 502 instead), as when a gateway times out."""
    lost = [lose]

    class Handler(BaseHTTPRequestHandler):
        def _forward(self) -> None:
            length = int(self.headers.get("content-length") or 0)
            body = self.rfile.read(length) if length else None
            headers = {k: v for k, v in self.headers.items() if k.lower() != "host"}
            answer = httpx.request(
                self.command, target + self.path, headers=headers, content=body, timeout=30
            )
            status, content = answer.status_code, answer.content
            if self.command == "POST" and lost[0] > 0:
                lost[0] -= 1
                status, content = 502, b'{"detail": "bad gateway"}'
            self.send_response(status)
            self.send_header("content-type", "application/json")
            self.send_header("content-length", str(len(content)))
            self.end_headers()
            self.wfile.write(content)

        do_GET = do_POST = _forward  # noqa: N815

        def log_message(self, *_: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
