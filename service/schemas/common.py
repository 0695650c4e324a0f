"""Shapes shared by every resource: pages, errors, bounded JSON."""

from __future__ import annotations

import json
from typing import Annotated, Any, Generic, TypeVar

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

T = TypeVar("T")

NAME_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,63}$"
SpaceName = Annotated[str, Field(pattern=NAME_PATTERN, examples=["brick-insertion"])]


class Page(BaseModel, Generic[T]):
    items: list[T]
    next_cursor: str | None = Field(description="Pass as `cursor` for the next page; null at end")


class ErrorBody(BaseModel):
    detail: str | list[dict[str, Any]]


class Strict(BaseModel):
    """Request bodies refuse unknown fields, so a typo is a 422 naming the field."""

    model_config = ConfigDict(extra="forbid")


MAX_STATE_DEPTH = 4
MAX_STATE_KEYS = 256
MAX_STRING = 2000


def _check_bounded(value: object, depth: int, budget: list[int]) -> None:
    if depth > MAX_STATE_DEPTH:
        raise ValueError(f"nested deeper than {MAX_STATE_DEPTH} levels")
    if isinstance(value, str):
        if len(value) > MAX_STRING:
            raise ValueError(f"a string is longer than {MAX_STRING} characters")
    elif isinstance(value, dict):
        budget[0] -= len(value)
        if budget[0] < 0:
            raise ValueError(f"more than {MAX_STATE_KEYS} keys and items in all")
        for key, item in value.items():
            if len(key) > 200:
                raise ValueError("a key is longer than 200 characters")
            _check_bounded(item, depth + 1, budget)
    elif isinstance(value, list):
        budget[0] -= len(value)
        if budget[0] < 0:
            raise ValueError(f"more than {MAX_STATE_KEYS} keys and items in all")
        for item in value:
            _check_bounded(item, depth + 1, budget)


def bounded(value: dict[str, Any]) -> dict[str, Any]:
    _check_bounded(value, 1, [MAX_STATE_KEYS])
    return value


# Free-form JSON that is not a symbolic state (a rule snapshot in a history row, a model's
# reply) may nest further: a predicate alone may be 16 levels of combinators.
MAX_JSON_DEPTH = 64


class TooDeep(ValueError):
    def __init__(self, limit: int) -> None:
        super().__init__(f"nested deeper than {limit} levels")
        self.limit = limit


def depth_of(value: object) -> int:
    """How many levels a JSON value has (a scalar is one, ``{"a": [1]}`` three), counted
    without recursion, so no nesting can exhaust the stack."""
    deepest = 0
    stack: list[tuple[object, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        deepest = max(deepest, depth)
        if isinstance(item, dict):
            stack.extend((child, depth + 1) for child in item.values())
        elif isinstance(item, list):
            stack.extend((child, depth + 1) for child in item)
    return deepest


def shallow(value: Any, limit: int = MAX_JSON_DEPTH) -> Any:
    """``value`` itself, or :class:`TooDeep` when it nests deeper than ``limit`` levels."""
    if depth_of(value) > limit:
        raise TooDeep(limit)
    return value


def loads_shallow(text: str | bytes, limit: int = MAX_JSON_DEPTH) -> Any:
    """``json.loads``, but a document nested deeper than ``limit`` is :class:`TooDeep`; one
    deep enough to exhaust the parser's own stack is too."""
    try:
        value = json.loads(text)
    except RecursionError:
        raise TooDeep(limit) from None
    return shallow(value, limit)


ShallowJSON = Annotated[
    dict[str, Any],
    AfterValidator(shallow),
    Field(description=f"A JSON object at most {MAX_JSON_DEPTH} levels deep"),
]

BoundedJSON = Annotated[
    dict[str, Any],
    AfterValidator(bounded),
    Field(
        description=f"A JSON object of at most {MAX_STATE_KEYS} keys and items in all, "
        f"{MAX_STATE_DEPTH} levels deep, strings up to {MAX_STRING} characters"
    ),
]
