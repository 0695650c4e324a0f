from __future__ import annotations

from service.loop.resonance import resonance, verdicts
from service.loop.rules import Arm, Observed, RuleView, consistent, matcher_for

BLOCKED = {"key": "blocked_by", "op": "nonempty"}


def rule(
    rid: str,
    expect: str | None = "failure",
    actions: tuple[str, ...] = ("insert",),
    when: dict[str, object] | None = None,
    arms: tuple[Arm, ...] = (),
) -> RuleView:
    return RuleView(
        id=rid,
        tier="principle",
        type="AVOID",
        actions=frozenset(actions),
        when=matcher_for(when if when is not None else BLOCKED),
        expect=expect,
        confidence=0.9,
        arms=arms,
    )


def seen(success: bool, blocked: list[str], action: str = "insert") -> Observed:
    return Observed(action, {"blocked_by": blocked}, success)


def test_consistent_follows_expectation() -> None:
    avoid = rule("a")
    assert consistent(avoid, seen(False, ["green"])) is True
    assert consistent(avoid, seen(True, ["green"])) is False
    assert consistent(avoid, seen(True, [])) is None  # predicate false: says nothing
    assert consistent(avoid, seen(False, ["green"], "pick")) is None  # other action


def test_general_rule_never_verifies_itself() -> None:
    general = rule("g", expect=None)
    assert consistent(general, seen(False, ["green"])) is None


def test_compare_uses_the_arm_that_matches() -> None:
    arms = (
        Arm(matcher_for({"key": "speed", "op": "gt", "value": 1}), "failure"),
        Arm(matcher_for({"key": "speed", "op": "le", "value": 1}), "success"),
    )
    compare = rule("c", expect=None, actions=("push",), when={}, arms=arms)
    assert consistent(compare, Observed("push", {"speed": 2}, False)) is True
    assert consistent(compare, Observed("push", {"speed": 0.5}, False)) is False
    assert consistent(compare, Observed("push", {}, False)) is None


def test_rho_is_the_consistent_share_of_active_rules() -> None:
    rules = [rule("a"), rule("b", expect="success"), rule("c", when={})]
    outcome = seen(False, ["green"])
    active = verdicts(outcome, rules)
    echo = resonance(active)
    assert echo.active == ("a", "b", "c")
    assert echo.agreed == ("a", "c")
    assert echo.rho == 2 / 3
    assert echo.surprise


def test_rho_one_is_no_surprise() -> None:
    outcome = seen(False, ["green"])
    echo = resonance(verdicts(outcome, [rule("a")]))
    assert echo.rho == 1.0
    assert not echo.surprise


def test_no_active_rule_means_rho_zero() -> None:
    outcome = seen(True, [])
    echo = resonance(verdicts(outcome, [rule("a")]))
    assert echo.rho == 0.0
    assert echo.active == ()
    assert echo.surprise


def test_applied_rules_replace_the_matching_ones() -> None:
    outcome = seen(False, ["green"])
    served = [rule("a"), rule("b", expect="success")]
    # The client applied only the first: the second, served too, was not active.
    echo = resonance(verdicts(outcome, [served[0]]))
    assert echo.active == ("a",)
    assert echo.rho == 1.0
