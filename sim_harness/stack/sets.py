"""The stone sets episodes draw from: the seen set (in distribution) and the unseen one,
made of surface, shape and size combinations the seen set never has."""

from __future__ import annotations

import random
from collections.abc import Sequence

from sim_harness.stack.score import STONES
from sim_harness.stack.stones import Stone, stone

# Stones nothing can stand on: at most one of them in an episode, so a tower of all five
# can always be built (with it on top).
TOP_ONLY = ("OVAL", "TREE", "DMND_V", "DMND_H")


def _set(*names: str) -> tuple[Stone, ...]:
    made = []
    for name in names:
        surface, shape, size = name.split(" ")
        made.append(stone(surface, shape, size))
    return tuple(made)


SEEN = _set(
    "3M SQR L",
    "PAINT SQR L",
    "BLK SQR M",
    "WOOD SQR M",
    "WHT SQR S",
    "PAINT SQR S",
    "WHT HEX M",
    "PAINT HEX M",
    "3M HEX S",
    "WOOD PENT M",
    "WHT DMND_H L",
    "BLK DMND_V M",
    "PAINT OVAL M",
    "WOOD TREE M",
)
UNSEEN = _set(
    "BLK SQR L",
    "WOOD SQR L",
    "3M SQR M",
    "PAINT SQR M",
    "BLK SQR S",
    "BLK HEX M",
    "WOOD HEX S",
    "PAINT HEX L",
    "PAINT PENT M",
    "3M PENT L",
    "PAINT DMND_H L",
    "3M DMND_V M",
    "WHT OVAL M",
    "3M TREE S",
)
STONE_SETS = {"seen": SEEN, "unseen": UNSEEN}


def draw(pool: Sequence[Stone], rng: random.Random) -> tuple[Stone, ...]:
    """Five stones of ``pool``: at most one that nothing stands on, at least one large or
    medium box to build on."""
    while True:
        chosen = rng.sample(list(pool), STONES)
        top_only = sum(s.shape in TOP_ONLY for s in chosen)
        bases = sum(s.shape == "SQR" and s.size in ("L", "M") for s in chosen)
        if top_only <= 1 and bases >= 1:
            return tuple(chosen)
