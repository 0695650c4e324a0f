from __future__ import annotations

import math

from service.loop.forgetting import (
    DecayInput,
    Stored,
    carried,
    collect,
    importance_at,
    retirements,
)


def test_importance_decays_once_per_unreinforced_episode() -> None:
    assert importance_at(1.0, reinforced_episode=3, clock=3, gamma=0.995) == 1.0
    assert importance_at(1.0, 3, 4, 0.995) == 0.995
    assert math.isclose(importance_at(0.8, 3, 13, 0.995), 0.8 * 0.995**10)
    assert importance_at(1.0, 5, 3, 0.995) == 1.0  # reinforced in the episode under way
    assert importance_at(0.5, 0, 500, 0.995, pinned=True) == 0.5


def test_half_life_is_about_138_episodes() -> None:
    assert 0.49 < importance_at(1.0, 0, 138, 0.995) < 0.51


def test_reinforcement_carries_the_decayed_value_and_stops_the_clock() -> None:
    # Reinforced during episode 11 after ten unreinforced ones: it keeps 0.995^10 and does
    # not decay for episode 11 itself; the lazy form equals decaying it episode by episode.
    stored = carried(1.0, reinforced_episode=1, clock=10, gamma=0.995)
    eager = 1.0
    for _ in range(2, 11):
        eager *= 0.995
    assert math.isclose(stored, 0.995**9)
    assert math.isclose(stored, eager)
    assert importance_at(stored, 11, 11, 0.995) == stored


def test_retired_below_the_floor() -> None:
    principles = [
        DecayInput("a", 0.2005, False, 0),
        DecayInput("b", 1.0, False, 0),
        DecayInput("c", 0.1, True, 0),
    ]
    assert retirements(principles, clock=1, gamma=0.995, floor=0.2) == ["a"]


def test_nothing_collected_under_capacity() -> None:
    stored = [Stored(i, True, True, 0) for i in range(10)]
    assert collect(stored, n_max=10, ttl_episodes=1, episode=100) == []


def test_expired_folded_go_first_then_priority_order() -> None:
    stored = [
        Stored(1, True, True, 0),  # folded, expired (age 200 > 100)
        Stored(2, True, False, 150),  # folded, young
        Stored(3, False, False, 10),  # old failure
        Stored(4, False, True, 5),  # old success
        Stored(5, False, False, 190),
        Stored(6, False, True, 195),
    ]
    # Over by 3: the expired folded one, then the young folded one, then the oldest failure.
    assert collect(stored, n_max=3, ttl_episodes=100, episode=200) == [1, 2, 3]
    # Over by 5: after the failures come the successes, oldest first.
    assert collect(stored, n_max=1, ttl_episodes=100, episode=200) == [1, 2, 3, 4, 5]


def test_every_expired_folded_experience_goes_once_over_capacity() -> None:
    stored = [Stored(i, True, True, 0) for i in range(5)] + [Stored(9, False, True, 0)]
    assert collect(stored, n_max=5, ttl_episodes=10, episode=50) == [0, 1, 2, 3, 4]
