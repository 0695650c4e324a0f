"""Which model endpoints a space may send its clusters to, and which keys go with them.

A space names its endpoint (``base_url``) and the environment variable holding the key
(``api_key_env``), but the service decides what is allowed: only base URLs on the service's
allow-list (``PHYSMEM_REFLECTION_BASE_URLS``) and only variables named ``PHYSMEM_LLM_...``.
Otherwise an operator could point ``api_key_env`` at ``PHYSMEM_ADMIN_KEY`` and ``base_url``
at a host of their own, and the next cycle would hand them the admin secret.

The policy is checked twice: when a space's config is written (a 422 naming the field), and
when a cycle builds its drafter, for configs stored before the allow-list changed.
"""

from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import urlsplit

from service.settings import Settings

KEY_PREFIX = "PHYSMEM_LLM_"
_DEFAULT_PORTS = {"http": 80, "https": 443}


@dataclass(frozen=True, slots=True)
class _Place:
    scheme: str
    host: str
    port: int
    path: str

    def holds(self, other: _Place) -> bool:
        """``other`` is this place or below it (at a path segment boundary)."""
        if (self.scheme, self.host, self.port) != (other.scheme, other.host, other.port):
            return False
        return other.path == self.path or other.path.startswith(self.path + "/")


def _place(url: str) -> _Place | None:
    """The parts of an http(s) URL that decide where a request goes, or None when the URL
    hides them (credentials, a query or fragment) or is not http(s) at all."""
    try:
        parts = urlsplit(url.strip())
        port = parts.port
    except ValueError:
        return None
    scheme = parts.scheme.lower()
    if scheme not in _DEFAULT_PORTS or not parts.hostname:
        return None
    if parts.username is not None or parts.password is not None:
        return None
    if parts.query or parts.fragment:
        return None
    return _Place(
        scheme, parts.hostname.lower(), port or _DEFAULT_PORTS[scheme], parts.path.rstrip("/")
    )


@dataclass(frozen=True, slots=True)
class EndpointPolicy:
    base_urls: tuple[str, ...] = ()
    # Names of the service's own settings: never a key, whatever their prefix.
    reserved: frozenset[str] = frozenset()

    def url_problem(self, url: str) -> str | None:
        """Why a space may not use this base URL, or None when it may."""
        wanted = _place(url)
        if wanted is None:
            return "must be a plain http(s) URL, without credentials, query or fragment"
        allowed = [p for p in map(_place, self.base_urls) if p is not None]
        if not allowed:
            return (
                "no model endpoint is allowed on this service; an administrator lists them "
                "in PHYSMEM_REFLECTION_BASE_URLS"
            )
        if not any(place.holds(wanted) for place in allowed):
            return f"{url} is not in the service's PHYSMEM_REFLECTION_BASE_URLS"
        return None

    def key_problem(self, name: str) -> str | None:
        """Why a space may not name this environment variable as its key, or None."""
        if not name.startswith(KEY_PREFIX) or len(name) == len(KEY_PREFIX):
            return f"must name an environment variable starting with {KEY_PREFIX}"
        if name.upper() in self.reserved:
            return f"{name} is a setting of the service, not a model key"
        return None

    @classmethod
    def of(cls, settings: Settings) -> EndpointPolicy:
        prefix = str(Settings.model_config.get("env_prefix", "")).upper()
        return cls(
            base_urls=tuple(settings.reflection_base_urls),
            reserved=frozenset(prefix + name.upper() for name in Settings.model_fields),
        )


_installed = EndpointPolicy()


def install(policy: EndpointPolicy) -> None:
    """Make ``policy`` the one every drafter of this process obeys (set by create_app and
    the console commands; until then no endpoint is allowed)."""
    global _installed
    _installed = policy


def installed() -> EndpointPolicy:
    return _installed
