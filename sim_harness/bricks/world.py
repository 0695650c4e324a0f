"""What an action does to the world: preconditions, error codes and no-progress (the paper's
Appendix E), with the physics left to an executor.

Error codes: 0 done, -1 a precondition does not hold (nothing in hand to insert, picking up
while holding), -2 already so (picking up what is in hand, reorienting an upright brick). An
insert that does not seat, or a pick whose brick cannot come out, answers 0 and changes
nothing: that is no progress. The episode succeeds once every brick is in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

from sim_harness.bricks.generator import Episode

ActionType = Literal["pick", "putdown", "reorient", "insert", "done"]
_VERBS = {"pick": "pick up", "putdown": "put down", "reorient": "reorient", "insert": "insert"}
Insertion = Literal["in", "blocked", "unseated"]


@dataclass(frozen=True)
class Action:
    type: ActionType
    color: str = ""

    @property
    def text(self) -> str:
        return "done" if self.type == "done" else f"{_VERBS[self.type]} {self.color}"

    @classmethod
    def parse(cls, text: str) -> Action:
        words = text.strip().lower().replace("_", " ").split()
        if words == ["done"]:
            return cls("done")
        for kind, verb in _VERBS.items():
            parts = verb.split()
            if words[: len(parts)] == parts and len(words) == len(parts) + 1:
                return cls(kind, words[-1])  # type: ignore[arg-type]
        raise ValueError(f"not an action: {text!r}")


@dataclass
class World:
    episode: Episode
    inserted: set[str]
    lying: set[str]
    held: str | None = None
    steps: int = 0
    # Which way the slots take a brick: "upright" (the default) or "lying" (after a drift).
    slots: str = "upright"
    history: list[tuple[str, bool]] = field(default_factory=list)

    @property
    def board(self) -> Any:
        return self.episode.board

    @property
    def remaining(self) -> list[str]:
        return sorted(c for c in self.board.colors if c not in self.inserted)

    @property
    def solved(self) -> bool:
        return len(self.inserted) == len(self.board.colors)

    def location(self, color: str) -> str:
        if color == self.held:
            return "hand"
        return "board" if color in self.inserted else "table"

    def fits(self, color: str) -> bool:
        """Whether the brick is turned the way its slot takes it (nails always upright)."""
        wants_lying = self.slots == "lying" and self.board.brick(color).kind != "nail"
        return (color in self.lying) == wants_lying


class Physics(Protocol):
    """The part an executor decides: does a brick go in, and can it come out."""

    def insert(self, world: World, color: str) -> Insertion: ...

    def removable(self, world: World, color: str) -> bool: ...

    def sync(self, world: World) -> None: ...


@dataclass(frozen=True)
class Outcome:
    error_code: int
    progress: bool
    fail_tag: str | None
    success: bool  # the episode is solved
    finished: bool  # solved, declared done, or out of steps


def symbolic_state(world: World, action: Action) -> dict[str, Any]:
    """The state an action acts in, as memory records it (Appendix E's keys, plus where the
    target is and how it is turned)."""
    board = world.board
    target = action.color if action.color in board.colors else None
    held = board.brick(world.held).signature if world.held else "nothing"
    state: dict[str, Any] = {
        "action_type": action.type,
        "target_signature": board.brick(target).signature if target else "",
        "holding_signature": held,
        "dependencies_satisfied": bool(target) and board.before[target] <= world.inserted,
        "target_blocked_by_colors": sorted(board.above(target, world.inserted)) if target else [],
        "remaining_pieces": world.remaining,
        "progress": round(len(world.inserted) / len(board.colors), 3),
    }
    if target:
        state["target_location"] = world.location(target)
        state["target_orientation"] = "lying" if target in world.lying else "upright"
    return state


def step(world: World, action: Action, physics: Physics) -> Outcome:
    """Apply one action; the world changes only when the action makes progress."""
    world.steps += 1
    code, progress, tag = _apply(world, action, physics)
    world.history.append((action.text, code == 0 and progress))
    physics.sync(world)
    success = world.solved
    finished = success or action.type == "done" or world.steps >= world.episode.step_limit
    return Outcome(code, progress, tag, success, finished)


def _apply(world: World, action: Action, physics: Physics) -> tuple[int, bool, str | None]:
    color = action.color
    if action.type == "done":
        return 0, world.solved, None if world.solved else "not_finished"
    if color not in world.board.colors:
        return -1, False, "unknown_brick"
    if action.type == "pick":
        if world.held == color:
            return -2, False, "already_held"
        if world.held is not None:
            return -1, False, "hand_full"
        if color in world.inserted:
            if not physics.removable(world, color):
                return 0, False, "no_progress"
            world.inserted.discard(color)
        world.held = color
        return 0, True, None
    if world.held != color:
        return -1, False, "not_holding"
    if action.type == "putdown":
        world.held = None
        return 0, True, None
    if action.type == "reorient":
        if world.board.brick(color).kind != "nail" and world.fits(color) is False:
            world.lying ^= {color}
            return 0, True, None
        if world.board.brick(color).kind == "nail" and color in world.lying:
            world.lying.discard(color)
            return 0, True, None
        return -2, False, "already_oriented"
    # insert
    if not world.fits(color):
        return 0, False, "no_progress"
    if physics.insert(world, color) != "in":
        return 0, False, "no_progress"
    world.inserted.add(color)
    world.held = None
    return 0, True, None


def start(episode: Episode, slots: str = "upright") -> World:
    """The episode's first state. With lying slots the same bricks are wrongly turned as
    with upright ones: half of those on the table need a reorient either way."""
    board = episode.board
    lying = set(episode.lying)
    if slots == "lying":
        beams = {c for c in board.colors if board.brick(c).kind != "nail"}
        table_beams = beams - episode.inserted
        lying = (table_beams - episode.lying) | (beams & episode.inserted)
        lying |= {c for c in episode.lying if board.brick(c).kind == "nail"}
    return World(episode, set(episode.inserted), lying, slots=slots)
