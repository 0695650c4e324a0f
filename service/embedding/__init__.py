"""Embedders: ``hashing`` (scikit-learn, no model, the default) and ``minilm`` (optional)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from service.embedding import hashing
from service.reflection.base import Case


def embed_cases(name: str, cases: Sequence[Case]) -> NDArray[np.float32]:
    """State vectors for clustering. Only ``hashing`` exists so far; other names use it."""
    return hashing.embed_states([case.state for case in cases])
