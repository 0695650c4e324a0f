"""Outcomes in hindsight (DESIGN 3b): which earlier experience of an episode an outcome is
blamed on, and what that makes of the earlier one's eventual outcome.

An experience's eventual outcome is a failure when it failed itself or when an experience it
caused turned out a failure (so blame runs up a chain: a pick whose insert was blamed for a
later failure is blamed too). Links come from the client (``caused_by``: client ids of
earlier experiences of the same episode, stored or earlier in the same request) or, for a
failure the client did not explain, from the space's ``hindsight`` option: the latest earlier
success of the episode that touched an object the failure's state names. An experience may
also name earlier ones it reverses (``undoes``: taking a brick out of the board undoes the
insert that put it in): whatever its own outcome, their effect did not last, so their
eventual outcome is a failure, and their causes' too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any


class LinkError(ValueError):
    """A ``caused_by`` that names no earlier experience of the episode, or goes round;
    ``index`` is the request item it was found on."""

    def __init__(self, message: str, index: int) -> None:
        super().__init__(message)
        self.index = index


@dataclass(frozen=True, slots=True)
class Before:
    """An experience already stored in one of the request's episodes."""

    id: int
    client_id: str | None
    episode: str
    success: bool
    eventual_success: bool
    touches: frozenset[str] = frozenset()


@dataclass(frozen=True, slots=True)
class Arriving:
    """An experience of the request (``index`` is its place in the request)."""

    index: int
    client_id: str | None
    episode: str
    success: bool
    caused_by: tuple[str, ...] = ()
    undoes: tuple[str, ...] = ()
    blames: frozenset[str] = frozenset()
    touches: frozenset[str] = frozenset()


# A cause is an experience already stored ("stored", id) or one of the request ("new", index).
Cause = tuple[str, int]


@dataclass
class Resolved:
    causes: dict[int, list[Cause]] = field(default_factory=dict)  # by request index
    inferred: set[int] = field(default_factory=set)  # request indexes whose links were inferred
    undone: dict[int, list[Cause]] = field(default_factory=dict)  # what each item reverses
    eventual: dict[int, bool] = field(default_factory=dict)  # by request index
    turned: list[int] = field(default_factory=list)  # stored ids that turn out failures


def names(value: Any) -> frozenset[str]:
    """The object names a state value gives: a string, or the strings of a list."""
    if isinstance(value, str):
        return frozenset({value})
    if isinstance(value, list):
        return frozenset(v for v in value if isinstance(v, str))
    return frozenset()


def touched(state: Mapping[str, Any], args: Mapping[str, Any], key: str) -> frozenset[str]:
    return names(state.get(key)) | names(args.get(key))


def resolve(
    arriving: Sequence[Arriving],
    before: Sequence[Before],
    stored_links: Sequence[tuple[int, int]],
    infer: bool,
) -> Resolved:
    """Links for the request's experiences and the eventual outcomes they imply.
    ``stored_links`` are (effect, cause) pairs among ``before``."""
    resolved = Resolved()
    by_client: dict[str, Before] = {b.client_id: b for b in before if b.client_id}
    positions: dict[str, int] = {}
    for a in arriving:
        if a.client_id:
            positions.setdefault(a.client_id, a.index)
    episode_of = {a.index: a.episode for a in arriving}
    for item in arriving:
        causes: list[Cause] = []
        for name in dict.fromkeys(item.caused_by):
            causes.append(_cause(item, name, positions, by_client, episode_of, arriving))
        if not causes and infer and not item.success and item.blames:
            causes = _inferred(item, arriving, before)
            if causes:
                resolved.inferred.add(item.index)
        if causes:
            resolved.causes[item.index] = causes
        undone = [
            _cause(item, name, positions, by_client, episode_of, arriving, "undoes")
            for name in dict.fromkeys(item.undoes)
        ]
        if undone:
            resolved.undone[item.index] = undone
    _eventual(arriving, before, stored_links, resolved)
    return resolved


def _cause(
    item: Arriving,
    name: str,
    positions: Mapping[str, int],
    by_client: Mapping[str, Before],
    episode_of: Mapping[int, str],
    arriving: Sequence[Arriving],
    field_name: str = "caused_by",
) -> Cause:
    where = f"{field_name}: {name!r}"
    at = positions.get(name)
    if at is not None:
        if episode_of[at] != item.episode:
            message = f"{where} is in episode {episode_of[at]!r}, not {item.episode!r}"
            raise LinkError(message, item.index)
        if at >= item.index:
            if _reaches(arriving, at, item.index, positions):
                raise LinkError(f"{where} makes a cycle of causes", item.index)
            raise LinkError(f"{where} comes later in the request; a cause comes first", item.index)
        return ("new", at)
    found = by_client.get(name)
    if found is None:
        raise LinkError(f"{where} is no earlier experience of episode {item.episode!r}", item.index)
    return ("stored", found.id)


def _reaches(
    arriving: Sequence[Arriving], start: int, goal: int, positions: Mapping[str, int]
) -> bool:
    """Whether following caused_by from request item ``start`` leads to ``goal``."""
    seen: set[int] = set()
    todo = [start]
    while todo:
        at = todo.pop()
        if at == goal:
            return True
        if at in seen:
            continue
        seen.add(at)
        named = (*arriving[at].caused_by, *arriving[at].undoes)
        todo.extend(positions[n] for n in named if n in positions)
    return False


def _inferred(
    item: Arriving, arriving: Sequence[Arriving], before: Sequence[Before]
) -> list[Cause]:
    """For each object the failure names, the latest earlier success of the episode that
    touched it."""
    found: list[Cause] = []
    for name in sorted(item.blames):
        cause: Cause | None = None
        for earlier in reversed(arriving[: item.index]):
            if earlier.episode == item.episode and earlier.success and name in earlier.touches:
                cause = ("new", earlier.index)
                break
        if cause is None:
            for stored in reversed(before):
                if stored.episode == item.episode and stored.success and name in stored.touches:
                    cause = ("stored", stored.id)
                    break
        if cause is not None and cause not in found:
            found.append(cause)
    return found


def _eventual(
    arriving: Sequence[Arriving],
    before: Sequence[Before],
    stored_links: Sequence[tuple[int, int]],
    resolved: Resolved,
) -> None:
    """Every failure of the request blames its causes, and theirs, up the chain."""
    stored_causes: dict[int, list[int]] = {}
    for effect, cause in stored_links:
        stored_causes.setdefault(effect, []).append(cause)
    eventual = {a.index: a.success for a in arriving}
    alive = {b.id for b in before if b.eventual_success}
    turned: list[int] = []
    blamed: set[int] = set()  # request items whose causes have been blamed already
    for item in arriving:
        # A failure blames its causes; any outcome that reverses an earlier one (a brick taken
        # out again) blames that one: its effect did not last.
        todo: list[Cause] = list(resolved.undone.get(item.index, ()))
        if not item.success:
            todo += resolved.causes.get(item.index, ())
        while todo:
            kind, key = todo.pop()
            if kind == "new":
                eventual[key] = False
                if key not in blamed:
                    blamed.add(key)
                    todo.extend(resolved.causes.get(key, ()))
            elif key in alive:
                alive.discard(key)
                turned.append(key)
                todo.extend(("stored", c) for c in stored_causes.get(key, ()))
    resolved.eventual = eventual
    resolved.turned = sorted(turned)
