"""Agglomerative clustering of experiences on the cosine similarity of their state vectors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from sklearn.cluster import AgglomerativeClustering


def cluster(
    vectors: NDArray[np.float32], similarity: float, inverse: Sequence[int] | None = None
) -> list[list[int]]:
    """Groups of item indices whose average-linkage cosine similarity is at least
    ``similarity``. ``vectors`` are the distinct rows; ``inverse[i]`` is the row of item i
    (identity when omitted), so repeated states are clustered once."""
    if len(vectors) == 0:
        return []
    unique = vectors
    inverse = list(range(len(vectors))) if inverse is None else inverse
    if len(unique) == 1:
        labels = np.zeros(1, dtype=np.int64)
    else:
        model = AgglomerativeClustering(
            n_clusters=None,
            metric="cosine",
            linkage="average",
            distance_threshold=1.0 - similarity,
        )
        safe = unique.copy()
        zero = ~safe.any(axis=1)
        safe[zero, 0] = 1e-6  # an empty state still needs a direction
        labels = model.fit_predict(safe)
    groups: dict[int, list[int]] = {}
    for row, unique_row in enumerate(inverse):
        groups.setdefault(int(labels[unique_row]), []).append(row)
    return sorted(groups.values(), key=lambda g: (-len(g), g[0]))
