"""When a principle asks to be tested again, and the budget that bounds it."""

from __future__ import annotations

from service.loop.probes import Budget, probe_reason


def test_a_principle_is_due_when_untried_or_last_contradicted() -> None:
    assert probe_reason(tried_episode=5, recent=(True,), clock=14, after_episodes=10) is None
    assert probe_reason(5, (True,), 15, 10) == "not tried for 10 episodes"
    assert probe_reason(14, (True, False), 14, 10) == "its last observation contradicted it"
    assert probe_reason(14, (), 14, 10) is None


def test_the_budget_bounds_any_hundred_reads() -> None:
    budget = Budget(0.05)
    carried = []
    for _ in range(1000):
        allowed = budget.allows()
        budget.note(allowed)
        carried.append(allowed)
    assert sum(carried[:100]) == 5
    assert all(sum(carried[i : i + 100]) <= 5 for i in range(len(carried) - 99))
    assert not Budget(0.0).allows()
