"""Roles, permissions and the principal a request acts as. Denied unless granted."""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass
from enum import StrEnum
from typing import Final


class Permission(StrEnum):
    SPACE_READ = "space:read"
    SPACE_CONFIGURE = "space:configure"
    SPACE_ADMIN = "space:admin"
    EXPERIENCE_WRITE = "experience:write"
    EXPERIENCE_READ = "experience:read"
    EPISODE_END = "episode:end"
    CONTEXT_READ = "context:read"
    RULE_READ = "rule:read"
    RULE_WRITE = "rule:write"
    CONSOLIDATE = "consolidate"
    TRANSFER = "transfer"
    STATS_READ = "stats:read"
    METRICS_READ = "metrics:read"
    KEYS_ADMIN = "keys:admin"


_ROBOT: Final = frozenset(
    {
        Permission.SPACE_READ,
        Permission.EXPERIENCE_WRITE,
        Permission.EPISODE_END,
        Permission.CONTEXT_READ,
    }
)
_PLANNER: Final = frozenset(
    {
        Permission.SPACE_READ,
        Permission.CONTEXT_READ,
        Permission.RULE_READ,
        Permission.EXPERIENCE_READ,
        Permission.STATS_READ,
    }
)
_OPERATOR: Final = (
    _ROBOT
    | _PLANNER
    | {
        Permission.SPACE_CONFIGURE,
        Permission.RULE_WRITE,
        Permission.CONSOLIDATE,
        Permission.TRANSFER,
        Permission.METRICS_READ,
    }
)
_ADMIN: Final = _OPERATOR | {Permission.SPACE_ADMIN, Permission.KEYS_ADMIN}

ROLE_PERMISSIONS: Final[dict[str, frozenset[Permission]]] = {
    "robot": _ROBOT,
    "planner": _PLANNER,
    "operator": frozenset(_OPERATOR),
    "admin": frozenset(_ADMIN),
}


@dataclass(frozen=True, slots=True)
class Principal:
    key_id: str
    role: str
    spaces: frozenset[str] | None  # None: every space

    def can(self, permission: Permission) -> bool:
        return permission in ROLE_PERMISSIONS.get(self.role, frozenset())

    def may_touch(self, space: str) -> bool:
        return self.spaces is None or space in self.spaces


def digest(secret: str) -> str:
    return hashlib.sha256(secret.encode()).hexdigest()


def new_secret() -> str:
    return "pm_" + secrets.token_urlsafe(32)


def same_digest(left: str, right: str) -> bool:
    return secrets.compare_digest(left.encode(), right.encode())
