"""A real HTTP server on loopback that speaks the OpenAI chat-completions protocol.

Each request takes the next scripted answer (the last one repeats): a reply text, an HTTP
status, a delay or a raw body. Requests are kept for the test to read.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass
class Answer:
    text: str = '{"hypotheses": []}'
    status: int = 200
    delay: float = 0.0
    finish_reason: str = "stop"
    retry_after: float | None = None
    raw: bytes | None = None
    prompt_tokens: int = 120
    completion_tokens: int = 40


def reply(payload: Any, **extra: Any) -> Answer:
    return Answer(text=json.dumps(payload), **extra)


@dataclass
class ChatServer:
    answers: list[Answer] = field(default_factory=list)
    requests: list[dict[str, Any]] = field(default_factory=list)
    headers: list[dict[str, str]] = field(default_factory=list)
    port: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def script(self, *answers: Answer) -> None:
        with self._lock:
            self.answers = list(answers)

    def _next(self) -> Answer:
        with self._lock:
            if len(self.answers) > 1:
                return self.answers.pop(0)
            return self.answers[0] if self.answers else Answer()

    def user_texts(self) -> list[str]:
        texts = []
        for request in self.requests:
            content = request["messages"][-1]["content"]
            if isinstance(content, list):
                content = next(p["text"] for p in content if p["type"] == "text")
            texts.append(content)
        return texts


def _handler(server: ChatServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:
            return

        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length", 0))
            body = json.loads(self.rfile.read(length))
            with server._lock:
                server.requests.append(body)
                server.headers.append(dict(self.headers))
            if self.path != "/v1/chat/completions":
                self._send(404, b'{"error": "not found"}')
                return
            answer = server._next()
            if answer.delay:
                time.sleep(answer.delay)
            if answer.raw is not None:
                self._send(answer.status, answer.raw)
                return
            if answer.status != 200:
                extra = {}
                if answer.retry_after is not None:
                    extra["Retry-After"] = f"{answer.retry_after:g}"
                self._send(answer.status, b'{"error": {"message": "busy"}}', extra)
                return
            completion = {
                "id": "chatcmpl-test",
                "object": "chat.completion",
                "created": int(time.time()),
                "model": body.get("model", "test"),
                "choices": [
                    {
                        "index": 0,
                        "message": {"role": "assistant", "content": answer.text},
                        "finish_reason": answer.finish_reason,
                    }
                ],
                "usage": {
                    "prompt_tokens": answer.prompt_tokens,
                    "completion_tokens": answer.completion_tokens,
                    "total_tokens": answer.prompt_tokens + answer.completion_tokens,
                },
            }
            self._send(200, json.dumps(completion).encode())

        def _send(self, status: int, data: bytes, extra: dict[str, str] | None = None) -> None:
            try:
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for name, value in (extra or {}).items():
                    self.send_header(name, value)
                self.end_headers()
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up (a timeout test)

    return Handler


@contextmanager
def chat_server() -> Iterator[ChatServer]:
    state = ChatServer()
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(state))
    httpd.daemon_threads = True
    state.port = httpd.server_address[1]
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.05})
    thread.start()
    try:
        yield state
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=5)
