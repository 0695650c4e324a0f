"""The brick harness's consequence links."""

from __future__ import annotations

from sim_harness.consequences import Blame


def test_a_blocked_insert_blames_the_insert_in_the_way_and_its_pick() -> None:
    blame = Blame()
    assert blame.causes("pick", "green", {"target_location": "table"}, True) == []
    blame.note("s0", "pick", "green", True, False)
    assert blame.causes("insert", "green", {"target_orientation": "upright"}, True) == ["s0"]
    blame.note("s1", "insert", "green", True, False)
    blame.note("s2", "pick", "red", True, False)
    state = {"target_blocked_by_colors": ["green"], "target_orientation": "upright"}
    assert blame.causes("insert", "red", state, False) == ["s2", "s1"]
    # Lifting green out again is the lift's doing, not the insert's.
    board = {"target_location": "board", "target_blocked_by_colors": []}
    assert blame.causes("pick", "green", board, True) == []
    assert blame.undone("pick", "green", board, True) == []


def test_a_lying_insert_does_not_blame_the_pick() -> None:
    blame = Blame()
    blame.note("s0", "pick", "blue", True, False)
    lying = {"target_orientation": "lying", "target_blocked_by_colors": []}
    assert blame.causes("insert", "blue", lying, False) == []
    assert blame.causes("putdown", "blue", {}, True) == []
    assert blame.undone("putdown", "blue", {}, True) == ["s0"]
    blame.note("s1", "putdown", "blue", True, False)
    assert blame.causes("insert", "blue", {"target_orientation": "upright"}, False) == []


def test_a_brick_taken_out_and_put_down_does_not_undo_anything_more() -> None:
    blame = Blame()
    blame.note("s0", "pick", "green", True, False)
    blame.note("s1", "insert", "green", True, False)
    blame.note("s2", "pick", "green", True, True)
    # Putting it down is what the removal was for.
    assert blame.undone("putdown", "green", {}, True) == []


def test_a_brick_taken_out_while_in_the_way_undoes_its_insert() -> None:
    blame = Blame()
    blame.note("s0", "pick", "green", True, False)
    blame.note("s1", "insert", "green", True, False)
    board = {"target_location": "board", "target_blocked_by_colors": []}
    # It covered the path of red, still missing: the insert went in too early.
    assert blame.undone("pick", "green", board, True, ["red"]) == ["s1"]
    blame.note("s2", "pick", "green", True, True)
    # Undone once: nothing is left to undo when it is put down, or lifted again.
    assert blame.undone("putdown", "green", {}, True) == []
    assert blame.undone("pick", "green", board, True, ["red"]) == []


def test_a_brick_taken_out_of_its_right_place_undoes_nothing() -> None:
    blame = Blame()
    blame.note("s0", "insert", "green", True, False)
    board = {"target_location": "board", "target_blocked_by_colors": []}
    assert blame.undone("pick", "green", board, True, []) == []
    # A lift that did not happen undoes nothing either.
    assert blame.undone("pick", "green", board, False, ["red"]) == []


def test_putting_back_a_brick_lifted_from_its_right_place_undoes_the_lift() -> None:
    blame = Blame()
    blame.note("s0", "insert", "green", True, False)
    board = {"target_location": "board", "target_blocked_by_colors": []}
    blame.note("s1", "pick", "green", True, True, [])
    blame.note("s2", "putdown", "green", True, False)
    blame.note("s3", "pick", "green", True, False)
    upright = {"target_orientation": "upright", "target_blocked_by_colors": []}
    # A failed insert reverses nothing; the one that puts it back reverses the lift.
    assert blame.undone("insert", "green", upright, False) == []
    assert blame.undone("insert", "green", upright, True) == ["s1"]
    blame.note("s4", "insert", "green", True, False)
    assert blame.undone("pick", "green", board, True, []) == []


def test_putting_back_a_brick_lifted_out_of_the_way_undoes_nothing() -> None:
    blame = Blame()
    blame.note("s0", "insert", "green", True, False)
    blame.note("s1", "pick", "green", True, True, ["red"])
    upright = {"target_orientation": "upright", "target_blocked_by_colors": []}
    # The lift let red in: inserting green again afterwards is the plan, not a reversal.
    assert blame.undone("insert", "green", upright, True) == []


def test_putting_back_a_brick_after_the_board_changed_undoes_nothing() -> None:
    blame = Blame()
    blame.note("s0", "insert", "green", True, False)
    blame.note("s1", "insert", "red", True, False)
    # Green covered red, which went in too early: green had to come out for red to.
    blame.note("s2", "pick", "green", True, True, [])
    blame.note("s3", "pick", "red", True, True, ["blue"])
    blame.note("s4", "putdown", "red", True, False)
    upright = {"target_orientation": "upright", "target_blocked_by_colors": []}
    assert blame.undone("insert", "green", upright, True) == []
