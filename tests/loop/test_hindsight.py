"""Resolving consequence links and eventual outcomes over plain data."""

from __future__ import annotations

import pytest

from service.loop.hindsight import Arriving, Before, LinkError, names, resolve


def test_blame_runs_up_the_chain_and_stops_at_failures_already_known() -> None:
    before = [
        Before(1, "pick", "e", True, True),
        Before(2, "insert", "e", True, True),
        Before(3, "old", "e", True, False),
    ]
    arriving = [Arriving(0, "late", "e", False, caused_by=("insert",))]
    resolved = resolve(arriving, before, stored_links=[(2, 1)], infer=False)
    assert resolved.causes == {0: [("stored", 2)]}
    assert resolved.turned == [1, 2]
    assert resolved.eventual == {0: False}


def test_links_within_a_request_and_what_they_make_of_it() -> None:
    arriving = [
        Arriving(0, "a", "e", True),
        Arriving(1, "b", "e", True, caused_by=("a",)),
        Arriving(2, "c", "e", True),
        Arriving(3, "d", "e", False, caused_by=("b", "b")),
    ]
    resolved = resolve(arriving, [], [], infer=False)
    assert resolved.causes == {1: [("new", 0)], 3: [("new", 1)]}
    assert resolved.eventual == {0: False, 1: False, 2: True, 3: False}
    assert resolved.turned == []


def test_a_success_blames_nobody() -> None:
    arriving = [Arriving(0, "a", "e", True), Arriving(1, "b", "e", True, caused_by=("a",))]
    assert resolve(arriving, [], [], infer=False).eventual == {0: True, 1: True}


@pytest.mark.parametrize(
    ("arriving", "words"),
    [
        ([Arriving(0, "a", "e", False, caused_by=("zz",))], "no earlier experience"),
        ([Arriving(0, "a", "e", False, caused_by=("a",))], "cycle"),
        (
            [Arriving(0, "a", "e", False, caused_by=("b",)), Arriving(1, "b", "f", True)],
            "is in episode 'f'",
        ),
    ],
)
def test_bad_links(arriving: list[Arriving], words: str) -> None:
    with pytest.raises(LinkError, match=words) as raised:
        resolve(arriving, [Before(9, "x", "other", True, True)], [], infer=False)
    assert raised.value.index == 0


def test_inferred_links_go_to_the_latest_success_that_touched_the_object() -> None:
    before = [
        Before(1, "s1", "e", True, True, touches=frozenset({"green"})),
        Before(2, "s2", "e", True, True, touches=frozenset({"green"})),
        Before(3, "s3", "e", False, False, touches=frozenset({"green"})),
        Before(4, "s4", "other", True, True, touches=frozenset({"blue"})),
    ]
    failing = Arriving(
        0, "f", "e", False, blames=frozenset({"green", "blue", "gone"}), touches=frozenset()
    )
    resolved = resolve([failing], before, [], infer=True)
    assert resolved.causes == {0: [("stored", 2)]}  # not 3 (failed) nor 4 (other episode)
    assert resolved.inferred == {0}
    assert resolve([failing], before, [], infer=False).causes == {}
    explicit = Arriving(0, "f", "e", False, caused_by=("s1",), blames=frozenset({"green"}))
    assert resolve([explicit], before, [], infer=True).causes == {0: [("stored", 1)]}


def test_names() -> None:
    assert names("red") == {"red"}
    assert names(["red", 3, "blue"]) == {"red", "blue"}
    assert names(None) == frozenset()


def test_what_is_undone_fails_eventually_whatever_the_undoing_outcome() -> None:
    before = [Before(1, "pick", "e", True, True), Before(2, "insert", "e", True, True)]
    removal = Arriving(0, "out", "e", True, undoes=("insert",))
    resolved = resolve([removal], before, stored_links=[(2, 1)], infer=False)
    assert resolved.undone == {0: [("stored", 2)]}
    assert resolved.causes == {}
    assert resolved.turned == [1, 2]  # the insert, and the pick that led to it
    assert resolved.eventual == {0: True}
    with pytest.raises(LinkError, match="undoes: 'nope'"):
        resolve([Arriving(0, "x", "e", True, undoes=("nope",))], before, [], infer=False)
