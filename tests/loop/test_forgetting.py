from __future__ import annotations

import math

from service.loop.forgetting import DecayInput, Stored, collect, decay


def test_unreinforced_principles_decay_and_reinforced_ones_do_not() -> None:
    changed = decay(
        [
            DecayInput("a", 1.0, False, 3),
            DecayInput("b", 1.0, False, 4),
            DecayInput("c", 0.5, True, 0),
        ],
        episode=4,
        gamma=0.995,
        floor=0.2,
    )
    assert [(c.id, c.importance, c.retire) for c in changed] == [("a", 0.995, False)]


def test_half_life_is_about_138_episodes() -> None:
    importance = 1.0
    for episode in range(1, 139):
        (only,) = decay([DecayInput("a", importance, False, 0)], episode, 0.995, 0.0)
        importance = only.importance
    assert math.isclose(importance, 0.995**138)
    assert 0.49 < importance < 0.51


def test_retired_below_the_floor() -> None:
    (only,) = decay([DecayInput("a", 0.2005, False, 0)], 10, 0.995, 0.2)
    assert only.retire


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
