"""JSON as the service accepts it, wherever it comes from (a request body, the ``state`` of a
context read, a cursor, a model's reply): nested no deeper than a limit, numbers finite, and
text every backend can store.

Python's parser takes ``NaN``, ``Infinity`` and ``1e400`` (which becomes infinity), lone
surrogates such as ``"\\ud800"``, and NUL characters. None of them is storable everywhere:
PostgreSQL refuses NUL in text and JSONB and non-finite numbers in JSONB, a lone surrogate
cannot be encoded as UTF-8, and a NaN stored in SQLite makes every later read of it fail
to render. A document nested a few thousand levels deep exhausts the parser's stack. Each is
turned away here, with the place it was found, instead of failing later as a 500.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

MAX_JSON_DEPTH = 64
_SURROGATE = re.compile("[\ud800-\udfff]")

Path = tuple[str | int, ...]


class BadJSON(ValueError):
    """JSON the service does not take; ``path`` says where in the document."""

    def __init__(self, path: Path, message: str) -> None:
        super().__init__(f"{where(path)}: {message}" if path else message)
        self.path = path
        self.message = message


class TooDeep(BadJSON):
    def __init__(self, path: Path, limit: int) -> None:
        super().__init__(path, f"nested deeper than {limit} levels")
        self.limit = limit


def where(path: Path) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")


def located(field: str, error: BadJSON) -> str:
    """The error said of ``field``: ``state.pose[2]: must be a finite number``."""
    inside = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.path)
    return f"{field}{inside}: {error.message}"


def _text_problem(text: str) -> str | None:
    if "\x00" in text:
        return "contains a NUL character"
    if not text.isascii() and _SURROGATE.search(text) is not None:
        return "contains a lone surrogate, which is not Unicode text"
    return None


def _path(parents: list[tuple[int, str | int]], index: int) -> Path:
    found: list[str | int] = []
    while index > 0:
        index, step = parents[index]
        found.append(step)
    return tuple(reversed(found))


def checked(value: Any, limit: int = MAX_JSON_DEPTH) -> Any:
    """``value`` itself, or :class:`BadJSON` for the first thing in it the service does not
    take. Walks the document with a stack of its own, so no nesting can exhaust Python's."""
    # (parent node, key in the parent) per node visited; paths are only built for an error.
    parents: list[tuple[int, str | int]] = [(0, "")]
    stack: list[tuple[Any, int, int]] = [(value, 1, 0)]
    while stack:
        item, depth, node = stack.pop()
        if depth > limit:
            raise TooDeep(_path(parents, node), limit)
        if isinstance(item, str):
            problem = _text_problem(item)
            if problem is not None:
                raise BadJSON(_path(parents, node), problem)
        elif isinstance(item, dict):
            for key, child in item.items():
                parents.append((node, key))
                if isinstance(key, str) and (problem := _text_problem(key)) is not None:
                    raise BadJSON(_path(parents, len(parents) - 1), f"a key {problem}")
                stack.append((child, depth + 1, len(parents) - 1))
        elif isinstance(item, list):
            for index, child in enumerate(item):
                parents.append((node, index))
                stack.append((child, depth + 1, len(parents) - 1))
        elif isinstance(item, float) and not math.isfinite(item):
            raise BadJSON(_path(parents, node), "must be a finite number")
    return value


class _NotFinite(Exception):
    pass


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):  # 1e400
        raise _NotFinite
    return value


def _constant(_: str) -> float:  # NaN, Infinity, -Infinity
    raise _NotFinite


def _parse(text: str | bytes, limit: int) -> Any:
    try:
        try:
            return json.loads(text, parse_float=_finite, parse_constant=_constant)
        except _NotFinite:
            # Rare: parse again as Python would, so the walk can say where the number is.
            return checked(json.loads(text), limit)
    except RecursionError:
        raise TooDeep((), limit) from None


def loads(text: str | bytes, limit: int = MAX_JSON_DEPTH) -> Any:
    """``json.loads`` held to :func:`checked`; malformed JSON is still ``JSONDecodeError``."""
    return checked(_parse(text, limit), limit)


def loads_body(raw: bytes) -> Any:
    """A request body, as :func:`loads` but quicker on large ones: a NUL or a lone surrogate
    can only arrive as a ``\\u`` escape, so only a body with an escape is walked. Depth past
    what the parser takes is left to the fields, each of which bounds its own."""
    value = _parse(raw, MAX_JSON_DEPTH)
    if b"\\u" in raw:
        checked(value, limit=_NO_LIMIT)
    return value


_NO_LIMIT = 1 << 30
