"""The harness starts its service with the launcher the `physmem demo` command uses too."""

from physmem_client.launcher import local_service

__all__ = ["local_service"]
