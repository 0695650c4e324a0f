"""Shapes shared by every resource: pages, errors, bounded JSON."""

from __future__ import annotations

from typing import Annotated, Any, Generic, TypeVar

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from service.schemas.jsontext import MAX_JSON_DEPTH, checked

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


ShallowJSON = Annotated[
    dict[str, Any],
    AfterValidator(checked),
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
