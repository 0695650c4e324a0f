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


def importance_at(
    importance: float, reinforced_episode: int, clock: int, gamma: float, pinned: bool = False
) -> float:
    """A principle's importance once the space has ended ``clock`` episodes.

    Decay is kept lazily: the stored importance is the value as of the episode the principle
    was last reinforced in, and every episode ended since without reinforcement multiplies
    it by ``gamma``. That is the paper's per-episode decay without a write per episode.
    Pinned principles never decay.
    """
    if pinned:
        return importance
    return importance * gamma ** max(0, clock - reinforced_episode)


def carried(
    importance: float, reinforced_episode: int, clock: int, gamma: float, pinned: bool = False
) -> float:
    """What to store when a principle is reinforced in the episode after ``clock``: its
    importance so far, which then stops decaying for that episode."""
    return importance_at(importance, reinforced_episode, clock, gamma, pinned)


def retirements(
    principles: Sequence[DecayInput], clock: int, gamma: float, floor: float
) -> list[str]:
    """The principles whose importance has fallen under ``floor``: they stop being served.
    Pinned principles are never retired."""
    return [
        p.id
        for p in principles
        if not p.pinned and importance_at(p.importance, p.reinforced_episode, clock, gamma) < floor
    ]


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
