"""Forgetting: importance decay of unreinforced principles and collection of episodic memory."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class DecayInput:
    id: str
    importance: float
    pinned: bool
    reinforced_episode: int


@dataclass(frozen=True, slots=True)
class Decayed:
    id: str
    importance: float
    retire: bool


def decay(
    principles: Sequence[DecayInput], episode: int, gamma: float, floor: float
) -> list[Decayed]:
    """Every principle not reinforced in ``episode`` loses a factor ``gamma`` of its importance;
    one that falls under ``floor`` is retired. Pinned principles never decay."""
    changed: list[Decayed] = []
    for principle in principles:
        if principle.pinned or principle.reinforced_episode >= episode:
            continue
        importance = principle.importance * gamma
        changed.append(Decayed(principle.id, importance, retire=importance < floor))
    return changed


@dataclass(frozen=True, slots=True)
class Stored:
    id: int
    folded: bool
    success: bool
    recorded_episode: int


def collect(stored: Sequence[Stored], n_max: int, ttl_episodes: int, episode: int) -> list[int]:
    """Which experiences to delete when episodic memory is over capacity.

    First every folded experience older than the TTL; then, while still over ``n_max``, the
    oldest by priority: folded, then failures, then successes.
    """
    if len(stored) <= n_max:
        return []
    expired = {s.id for s in stored if s.folded and episode - s.recorded_episode > ttl_episodes}
    excess = len(stored) - len(expired) - n_max
    if excess <= 0:
        return sorted(expired)
    rest = [s for s in stored if s.id not in expired]
    rest.sort(key=lambda s: (0 if s.folded else 1 if not s.success else 2, s.id))
    return sorted(expired | {s.id for s in rest[:excess]})
