"""Agglomerative clustering of experiences on the cosine similarity of their state vectors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.spatial.distance import squareform

# Hashing vectors have a few dozen non-zeros in thousands of columns: their similarities are
# a sparse product, far cheaper than a dense pairwise distance.
SPARSE_BELOW = 0.05


def cosine_distances(vectors: NDArray[np.float32]) -> NDArray[np.float64]:
    """The condensed matrix of 1 - cosine similarity between the rows."""
    safe = vectors.astype(np.float32, copy=True)
    zero = ~safe.any(axis=1)
    safe[zero, 0] = 1e-6  # an empty state still needs a direction
    norms = np.linalg.norm(safe, axis=1, keepdims=True)
    unit = safe / norms
    if np.count_nonzero(unit) < SPARSE_BELOW * unit.size:
        rows = sparse.csr_matrix(unit)
        similarity = np.asarray((rows @ rows.T).todense(), dtype=np.float64)
    else:
        similarity = (unit @ unit.T).astype(np.float64)
    distance = np.clip(1.0 - similarity, 0.0, 2.0)
    np.fill_diagonal(distance, 0.0)
    return np.asarray(squareform(distance, checks=False), dtype=np.float64)


def cluster(
    vectors: NDArray[np.float32], similarity: float, inverse: Sequence[int] | None = None
) -> list[list[int]]:
    """Groups of item indices whose average-linkage cosine similarity is at least
    ``similarity``. ``vectors`` are the distinct rows; ``inverse[i]`` is the row of item i
    (identity when omitted), so repeated states are clustered once."""
    if len(vectors) == 0:
        return []
    inverse = list(range(len(vectors))) if inverse is None else inverse
    if len(vectors) == 1:
        labels = np.zeros(1, dtype=np.int64)
    else:
        tree = linkage(cosine_distances(vectors), method="average")
        # Merge while the average distance is below 1 - similarity (strictly, as before).
        threshold = np.nextafter(1.0 - similarity, -np.inf)
        labels = fcluster(tree, t=threshold, criterion="distance")
    groups: dict[int, list[int]] = {}
    for row, unique_row in enumerate(inverse):
        groups.setdefault(int(labels[unique_row]), []).append(row)
    return sorted(groups.values(), key=lambda g: (-len(g), g[0]))
