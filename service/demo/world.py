"""The demo's stacking world and its planner.

A robot builds a stack of boxes, one layer at a time. At each layer three boxes wait on the
table; the planner picks one and places it. Until the physics change, a heavy box placed on
layer 3 or higher crushes what is below it; after the change heavy boxes hold, but a fragile
box breaks wherever it is placed. Any placement also fails 5% of the time for no reason.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

LAYERS = 5
CANDIDATES = 3
NOISE = 0.05
COLORS = ("red", "blue", "green", "yellow")


@dataclass(frozen=True)
class Box:
    name: str
    weight: str  # "heavy" or "light"
    fragile: bool
    color: str  # decides nothing

    def state(self, layer: int) -> dict[str, Any]:
        """The symbolic state the robot reports for placing this box on ``layer``."""
        return {"layer": layer, "weight": self.weight, "fragile": self.fragile, "color": self.color}


def breaks(box: Box, layer: int, changed: bool) -> bool:
    """The world's law, without noise: whether placing ``box`` on ``layer`` fails."""
    if changed:
        return box.fragile
    return box.weight == "heavy" and layer >= 3


@dataclass
class World:
    seed: int = 0
    changed: bool = False
    rng: random.Random = field(init=False)
    made: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.rng = random.Random(self.seed)

    def boxes(self) -> list[Box]:
        """The boxes on the table for the next layer."""
        found = []
        for _ in range(CANDIDATES):
            self.made += 1
            found.append(
                Box(
                    name=f"box{self.made}",
                    weight=self.rng.choice(("heavy", "light")),
                    fragile=self.rng.random() < 0.3,
                    color=self.rng.choice(COLORS),
                )
            )
        return found

    def place(self, box: Box, layer: int) -> bool:
        """Whether the placement holds: the law, then 5% noise either way it would go."""
        held = not breaks(box, layer, self.changed)
        return (not held) if self.rng.random() < NOISE else held


Warns = Callable[[Mapping[str, Any]], bool]


def choose(boxes: Sequence[Box], layer: int, warned: Warns, rng: random.Random) -> Box:
    """The planner: a random box, unless memory warns against placing it here; then another
    one memory does not warn against; when every box is warned against, a random one anyway."""
    order = list(boxes)
    rng.shuffle(order)
    for box in order:
        if not warned(box.state(layer)):
            return box
    return order[0]
