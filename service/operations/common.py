from __future__ import annotations

import base64
import binascii
import copy
import hashlib
import json
import threading
import uuid
from collections import OrderedDict
from typing import Any

from pydantic import BaseModel
from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.errors import Forbidden, Invalid, NotFound
from service.models import Space
from service.repositories.spaces import SpaceHead, SpaceRepository
from service.schemas.jsontext import loads
from service.schemas.space import SpaceConfig
from service.wording import article


def new_rule_id() -> str:
    return uuid.uuid4().hex[:16]


def require(principal: Principal, permission: Permission) -> None:
    if not principal.can(permission):
        raise Forbidden(f"{article(principal.role)} key may not do this ({permission})")


def allowed(principal: Principal, name: str, permission: Permission) -> None:
    """403 unless the key's role grants ``permission`` and its scope holds the space."""
    require(principal, permission)
    if not principal.may_touch(name):
        raise Forbidden(f"this key is not scoped to space {name!r}")


def space_for(
    session: Session,
    principal: Principal,
    name: str,
    permission: Permission,
    *,
    lock: bool = False,
) -> Space:
    """The space a request acts on, once the key is allowed to act on it; ``lock`` holds its
    row until the transaction ends (for a check-then-write such as If-Match)."""
    allowed(principal, name, permission)
    space = SpaceRepository(session).by_name(name, lock=lock)
    if space is None:
        raise NotFound(f"no space {name!r}")
    return space


def head_for(
    session: Session, principal: Principal, name: str, permission: Permission
) -> SpaceHead:
    """``space_for`` for the hot read paths: the few columns they need, no ORM entity."""
    allowed(principal, name, permission)
    head = SpaceRepository(session).head(name)
    if head is None:
        raise NotFound(f"no space {name!r}")
    return head


class _Configs:
    """Validated space configs by space id, each for the space version it was read at.

    Validating a config is most of what a cheap request costs, and a config changes only
    through a PATCH, which bumps the space's version. An entry is used only when both the
    version and the stored config itself match, so a PATCH rolled back after its config
    was read here cannot leave its config behind under a version another PATCH reuses.
    """

    def __init__(self, spaces: int = 1024) -> None:
        self._spaces = spaces
        self._entries: OrderedDict[int, tuple[int, dict[str, Any], SpaceConfig]] = OrderedDict()
        self._lock = threading.Lock()

    def of(self, space: Space | SpaceHead) -> SpaceConfig:
        with self._lock:
            entry = self._entries.get(space.id)
            if entry is not None and entry[0] == space.version:
                raw = space.config
                if entry[1] is raw or entry[1] == raw:
                    self._entries.move_to_end(space.id)
                    return entry[2]
        config = SpaceConfig.model_validate(space.config)
        kept = copy.deepcopy(space.config)  # the caller's dict may be changed in place later
        with self._lock:
            self._entries[space.id] = (space.version, kept, config)
            self._entries.move_to_end(space.id)
            while len(self._entries) > self._spaces:
                self._entries.popitem(last=False)
        return config


_configs = _Configs()


def config_of(space: Space | SpaceHead) -> SpaceConfig:
    """The space's config, validated once per version of the space (shared: do not change
    it; it is frozen)."""
    return _configs.of(space)


def encode_cursor(value: Any) -> str:
    raw = json.dumps(value, separators=(",", ":")).encode()
    return base64.urlsafe_b64encode(raw).decode().rstrip("=")


def decode_cursor(cursor: str | None) -> Any:
    if cursor is None:
        return None
    try:
        padded = cursor + "=" * (-len(cursor) % 4)
        # Ours are a number, a name or a pair; anything deeper is not one of them.
        return loads(base64.urlsafe_b64decode(padded.encode()), limit=3)
    except (ValueError, binascii.Error, UnicodeDecodeError):
        raise Invalid("cursor: not a cursor this service issued") from None


def content_hash(model: BaseModel) -> str:
    text = json.dumps(model.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def int_cursor(cursor: str | None) -> int | None:
    value = decode_cursor(cursor)
    if value is None:
        return None
    if not isinstance(value, int) or isinstance(value, bool):
        raise Invalid("cursor: not a cursor this service issued")
    return value


def str_cursor(cursor: str | None) -> str | None:
    value = decode_cursor(cursor)
    if value is None:
        return None
    if not isinstance(value, str):
        raise Invalid("cursor: not a cursor this service issued")
    return value
