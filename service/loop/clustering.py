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


# Average linkage needs every pairwise similarity: memory and time grow with the square of the
# distinct states (20,000 of them, a cycle's read cap, would take 3 GB). Past this many, the
# tree is grown over the most frequent states and the others join the cluster they are, on
# average, most similar to (see ``_labels``).
LINKAGE_ROWS = 2000


def _unit(vectors: NDArray[np.float32]) -> NDArray[np.float32]:
    safe = vectors.astype(np.float32, copy=True)
    zero = ~safe.any(axis=1)
    safe[zero, 0] = 1e-6  # an empty state still needs a direction
    norms = np.linalg.norm(safe, axis=1, keepdims=True)
    return np.asarray(safe / norms, dtype=np.float32)


def cosine_distances(vectors: NDArray[np.float32]) -> NDArray[np.float64]:
    """The condensed matrix of 1 - cosine similarity between the rows."""
    unit = _unit(vectors)
    if np.count_nonzero(unit) < SPARSE_BELOW * unit.size:
        # Columns no row uses add nothing to any product: dropping them first makes the
        # sparse matrix cheap to build, and keeps the sum over each row's entries in order.
        rows = sparse.csr_matrix(unit[:, unit.any(axis=0)])
        similarity = (rows @ rows.T).toarray()
    else:
        similarity = unit @ unit.T
    # Condensed first: the pairs above the diagonal are all the tree needs, half the work.
    distance: NDArray[np.float64] = 1.0 - squareform(similarity, checks=False).astype(np.float64)
    np.clip(distance, 0.0, 2.0, out=distance)
    return distance


def cluster(
    vectors: NDArray[np.float32], similarity: float, inverse: Sequence[int] | None = None
) -> list[list[int]]:
    """Groups of item indices whose average-linkage cosine similarity is at least
    ``similarity``. ``vectors`` are the distinct rows; ``inverse[i]`` is the row of item i
    (identity when omitted), so repeated states are clustered once."""
    if len(vectors) == 0:
        return []
    inverse = list(range(len(vectors))) if inverse is None else inverse
    counts = np.bincount(np.asarray(inverse, dtype=np.int64), minlength=len(vectors))
    labels = _labels(vectors, similarity, counts)
    groups: dict[int, list[int]] = {}
    for row, unique_row in enumerate(inverse):
        groups.setdefault(int(labels[unique_row]), []).append(row)
    return sorted(groups.values(), key=lambda g: (-len(g), g[0]))


def _labels(
    vectors: NDArray[np.float32], similarity: float, counts: NDArray[np.int64]
) -> NDArray[np.int64]:
    """A cluster label per row. Exact average linkage up to LINKAGE_ROWS rows; beyond, the
    tree covers the LINKAGE_ROWS most frequent rows, every other row joins the cluster whose
    members it is most similar to on average (for unit vectors, the dot product with their
    mean) if that reaches ``similarity``, and the rows left over are clustered the same way."""
    if len(vectors) == 1:
        return np.zeros(1, dtype=np.int64)
    if len(vectors) <= LINKAGE_ROWS:
        tree = linkage(cosine_distances(vectors), method="average")
        # Merge while the average distance is below 1 - similarity (strictly, as before).
        threshold = np.nextafter(1.0 - similarity, -np.inf)
        return np.asarray(fcluster(tree, t=threshold, criterion="distance"), dtype=np.int64)
    order = np.lexsort((np.arange(len(vectors)), -counts))
    core, rest = order[:LINKAGE_ROWS], order[LINKAGE_ROWS:]
    labels = np.zeros(len(vectors), dtype=np.int64)
    labels[core] = _labels(vectors[core], similarity, counts[core])
    unit = _unit(vectors)
    names, slots = np.unique(labels[core], return_inverse=True)
    sums = np.zeros((len(names), unit.shape[1]), dtype=np.float64)
    np.add.at(sums, slots, unit[core])
    centres = (sums / np.bincount(slots)[:, None]).astype(np.float32)
    best = np.empty(len(rest), dtype=np.int64)
    score = np.empty(len(rest), dtype=np.float32)
    for start in range(0, len(rest), 1024):  # bounded memory: a block of rows at a time
        block = unit[rest[start : start + 1024]]
        if np.count_nonzero(block) < SPARSE_BELOW * block.size:
            similar = np.asarray(sparse.csr_matrix(block) @ centres.T)
        else:
            similar = block @ centres.T
        best[start : start + len(block)] = similar.argmax(axis=1)
        score[start : start + len(block)] = similar.max(axis=1)
    joined = score > similarity  # strictly, as the tree merges
    labels[rest[joined]] = names[best[joined]]
    left = rest[~joined]
    if len(left):
        labels[left] = _labels(vectors[left], similarity, counts[left]) + int(labels.max())
    return labels
