"""A real `physmem serve` process on loopback, for end-to-end tests: the shared launcher, with
the arguments in the order these tests give them."""

from __future__ import annotations

from pathlib import Path

from physmem_client.launcher import LocalService, free_port

__all__ = ["Server", "free_port"]


class Server(LocalService):
    def __init__(
        self,
        database_url: str,
        workdir: Path,
        admin_key: str,
        extra_env: dict[str, str] | None = None,
    ) -> None:
        super().__init__(workdir, database_url, admin_key, extra_env)
