"""The service as the MCP server sees it: one async client per space, one key for all, and
the service's refusals as text a model can act on."""

from __future__ import annotations

from typing import Any

from physmem_client.client import AsyncMemoryClient
from physmem_client.errors import PhysMemError, Unavailable
from physmem_client.transport import RetryPolicy

# A model waits on every call; three tries ride out a restart without stalling it for long.
RETRY = RetryPolicy(attempts=3, backoff=0.2, max_backoff=2.0)
HIDDEN = "[key]"

_MEANING = {
    401: "the key is missing, unknown or revoked",
    403: "the key's role or spaces do not allow this",
    404: "not found",
    409: "conflict",
    412: "changed since it was read; read it again",
    413: "too large",
    422: "invalid",
}


class NoSpace(LookupError):
    """A call named no space and the server was started without a default one."""


class SpaceClients:
    """Clients for the spaces a session touches, made on first use and closed together."""

    def __init__(self, base_url: str, key: str, default_space: str = "") -> None:
        self.base_url = base_url
        self.default_space = default_space
        self._key = key
        self._clients: dict[str, AsyncMemoryClient] = {}

    def scrub(self, text: str) -> str:
        return text.replace(self._key, HIDDEN) if self._key else text

    def space(self, space: str | None) -> str:
        name = space or self.default_space
        if not name:
            raise NoSpace("name a space: this server was started without --space")
        return name

    def __call__(self, space: str | None = None) -> AsyncMemoryClient:
        return self._client(self.space(space))

    def _client(self, name: str) -> AsyncMemoryClient:
        client = self._clients.get(name)
        if client is None:
            client = AsyncMemoryClient(self.base_url, self._key, name, retry=RETRY)
            self._clients[name] = client
        return client

    async def names(self) -> list[str]:
        """The spaces the key can see; the default one alone if it may not list them."""
        try:
            return [found.name for found in await self._client("").list_spaces()]
        except PhysMemError:
            return [self.default_space] if self.default_space else []

    async def __aenter__(self) -> SpaceClients:
        return self

    async def __aexit__(self, *_: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        clients, self._clients = list(self._clients.values()), {}
        for client in clients:
            await client.aclose()

    def explain(self, error: PhysMemError) -> str:
        """The service's own words, with what the status means, and never the key."""
        if isinstance(error, Unavailable):
            head = "the memory service is unreachable" if error.status == 0 else "unavailable"
            text = f"{error.status or 'no answer'} ({head}): {_detail(error.detail)}"
        else:
            meaning = _MEANING.get(error.status, "refused")
            text = f"{error.status} ({meaning}): {_detail(error.detail)}"
        return self.scrub(text)


def _detail(detail: Any) -> str:
    """Validation errors come as a list of ``{"loc", "msg"}``; name the fields they concern."""
    if isinstance(detail, list):
        parts = []
        for item in detail:
            if isinstance(item, dict) and "msg" in item:
                where = ".".join(str(p) for p in item.get("loc", ()) if p != "body")
                message = str(item["msg"]).removeprefix("Value error, ")
                parts.append(f"{where}: {message}" if where else message)
            else:
                parts.append(str(item))
        return "; ".join(parts)
    return str(detail)
