"""Embedders: ``hashing`` (scikit-learn, no model, the default) and ``minilm`` (the
``semantic`` extra). Both embed symbolic states for clustering and texts for ranking."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from service.embedding import hashing, minilm

log = logging.getLogger("physmem.embedding")


class Embedder(Protocol):
    name: str
    dimensions: int
    stored: bool  # worth keeping per experience (a model), or cheaper to recompute
    centre: bool  # cluster on vectors minus their mean (a sentence model's shared component)

    def states(self, states: Sequence[Mapping[str, Any]]) -> NDArray[np.float32]: ...

    def similarity(self, query: str, texts: Sequence[str]) -> NDArray[np.float32]: ...


class Hashing:
    name = "hashing"
    dimensions = hashing.DIMENSIONS
    stored = False
    centre = False

    def states(self, states: Sequence[Mapping[str, Any]]) -> NDArray[np.float32]:
        return hashing.embed_states(states)

    def similarity(self, query: str, texts: Sequence[str]) -> NDArray[np.float32]:
        return hashing.similarity(query, texts)


@lru_cache(maxsize=4)
def embedder_for(name: str) -> Embedder:
    """The embedder a space asks for; ``hashing`` when ``minilm`` is not installed."""
    if name == "minilm":
        if minilm.available():
            return minilm.MiniLM()
        log.warning("embedder 'minilm' needs the semantic extra; using 'hashing'")
    return Hashing()
