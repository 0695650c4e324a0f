"""Which earlier step of an episode a brick step's outcome is blamed on, as the robot that ran
it would report it (``caused_by``), so the service can judge actions on what came of them.

- An insert of a brick in hand is caused by the pick that took it off the table: what becomes
  of the brick next is the pick's outcome too. An insert that fails because the brick lies on
  its side is the planner's slip, not the pick's: the pick is not blamed for that one. Putting
  the brick down unused undoes the pick (``undoes``).
- A failure blocked by bricks in the board (an insert, or a lift out of the board) blames the
  inserts that put those bricks there in this episode: they went in too early.

- Taking a brick out of the board undoes its insert when the brick was in the way of one
  still missing (the robot sees that it covers the path into an empty slot): it went in too
  early, whether or not a blocked attempt named it first. A brick that blocked nothing was in
  its right place: taking it out is the lift's doing, and its insert is not undone. When such a
  brick goes back in before any other brick went in or came out, that insert undoes the lift:
  the board is as it was before, and the steps were spent for nothing. (A lift that let
  another brick out, one that covered a brick put in too early, changed the board meanwhile:
  putting it back undoes nothing.)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Blame:
    """One episode's bookkeeping: the step (client id) that last picked and last inserted
    each brick, and the lift out of the board, if any, since which the board is unchanged
    (a brick that was in nobody's way): (brick, client id). Any later change to the board
    ends it, so there is at most one."""

    picked: dict[str, str] = field(default_factory=dict)
    inserted: dict[str, str] = field(default_factory=dict)
    lifted: tuple[str, str] | None = None

    def causes(
        self, action_type: str, color: str, state: Mapping[str, Any], success: bool
    ) -> list[str]:
        """The client ids this step's outcome is blamed on (none, most of the time)."""
        found: list[str] = []
        turned = action_type == "insert" and state.get("target_orientation") == "lying"
        if action_type == "insert" and color in self.picked and not turned:
            found.append(self.picked[color])
        if not success:
            for blocker in state.get("target_blocked_by_colors") or ():
                if blocker in self.inserted:
                    found.append(self.inserted[blocker])
        return list(dict.fromkeys(found))

    def undone(
        self,
        action_type: str,
        color: str,
        state: Mapping[str, Any],
        success: bool,
        in_the_way_of: Sequence[str] = (),
    ) -> list[str]:
        """The client ids whose effect this step reverses: a brick put down unused undoes
        the pick that took it off the table; a brick taken out of the board while it blocked
        the way of missing bricks (``in_the_way_of``) undoes the insert that put it there; a
        brick inserted again after a lift that cleared nobody's way undoes that lift."""
        if action_type == "putdown" and success and color in self.picked:
            return [self.picked[color]]
        if action_type == "insert" and success and self.lifted and self.lifted[0] == color:
            return [self.lifted[1]]
        lifted = action_type == "pick" and state.get("target_location") == "board"
        if lifted and success and in_the_way_of and color in self.inserted:
            return [self.inserted[color]]
        return []

    def note(
        self,
        client_id: str,
        action_type: str,
        color: str,
        success: bool,
        from_board: bool,
        in_the_way_of: Sequence[str] = (),
    ) -> None:
        """Remember what this step did to its brick. Lifting a brick out of the board is done
        to take it out, not to insert it: what becomes of it next is not that pick's doing,
        except that putting it back in undoes a lift that cleared nobody's way."""
        if not success:
            return
        if action_type == "insert" or (action_type == "pick" and from_board):
            self.lifted = None  # the board changed: no earlier lift is simply put back
        if action_type == "pick" and from_board:
            self.picked.pop(color, None)
            self.inserted.pop(color, None)
            if not in_the_way_of:
                self.lifted = (color, client_id)
        elif action_type == "pick":
            self.picked[color] = client_id
        elif action_type == "insert":
            self.inserted[color] = client_id
            self.picked.pop(color, None)
        elif action_type == "putdown":
            self.picked.pop(color, None)
