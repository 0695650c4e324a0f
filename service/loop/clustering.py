"""Agglomerative clustering of experiences on the cosine similarity of their state vectors."""

from __future__ import annotations

import threading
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
    return _distances(similarity)


def _distances(similarity: NDArray[np.float32]) -> NDArray[np.float64]:
    # Condensed first: the pairs above the diagonal are all the tree needs, half the work.
    distance = np.subtract(1.0, squareform(similarity, checks=False), dtype=np.float64)
    np.clip(distance, 0.0, 2.0, out=distance)
    return np.asarray(distance, dtype=np.float64)


class Similarities:
    """The sparse-product similarities of distinct states, kept from one cycle to the next.

    An entry of the product is a float32 sum over the columns its two unit vectors share, in
    column order, and a unit vector depends on its own state alone: so an entry depends on
    its pair of states alone, and the entries of states seen before are reused while only new
    states' rows are computed. The distances it gives are bit for bit those of
    ``cosine_distances`` (a test checks it). It answers only where ``cosine_distances`` would
    take the sparse product (a dense product's entries depend on how BLAS blocks the whole
    matrix) and only for vectors that are a function of their state (not centred ones).
    Bounded: past ``capacity`` states it starts again from the states asked for.
    """

    def __init__(self, capacity: int = LINKAGE_ROWS) -> None:
        self.capacity = capacity
        self._lock = threading.Lock()
        self._slots: dict[str, int] = {}
        self._nonzeros = np.zeros(0, dtype=np.int64)
        self._rows: sparse.csr_matrix | None = None
        self._matrix = np.zeros((0, 0), dtype=np.float32)

    def __len__(self) -> int:
        return len(self._slots)

    def distances(
        self, keys: Sequence[str], vectors: NDArray[np.float32]
    ) -> NDArray[np.float64] | None:
        """The condensed distances between the rows of ``vectors`` (distinct states, named
        by ``keys``), or None where only ``cosine_distances`` can give them exactly."""
        with self._lock:
            return self._distances(keys, vectors)

    def _distances(
        self, keys: Sequence[str], vectors: NDArray[np.float32]
    ) -> NDArray[np.float64] | None:
        fresh = self._fresh(keys)
        if len(self._slots) + len(fresh) > self.capacity:
            self._slots, self._rows = {}, None
            self._nonzeros = np.zeros(0, dtype=np.int64)
            fresh = self._fresh(keys)
            if len(fresh) > self.capacity:
                return None
        if fresh:
            self._add(list(fresh), _unit(vectors[list(fresh.values())]))
        slots = np.fromiter((self._slots[key] for key in keys), np.int64, len(keys))
        if int(self._nonzeros[slots].sum()) >= SPARSE_BELOW * vectors.size:
            return None
        if np.array_equal(slots, np.arange(len(slots))):
            similarity = self._matrix[: len(slots), : len(slots)]
        else:
            similarity = self._matrix.take(slots, axis=0).take(slots, axis=1)
        return _distances(similarity)

    def _fresh(self, keys: Sequence[str]) -> dict[str, int]:
        """The states not kept yet, each with the first row that holds it."""
        fresh: dict[str, int] = {}
        for row, key in enumerate(keys):
            if key not in self._slots:
                fresh.setdefault(key, row)
        return fresh

    def _add(self, keys: Sequence[str], unit: NDArray[np.float32]) -> None:
        rows = sparse.csr_matrix(unit)
        known = len(self._slots)
        everything = rows if self._rows is None else sparse.vstack([self._rows, rows], "csr")
        block = (rows @ everything.T).toarray()  # the new rows against every state
        size = known + len(keys)
        if size > len(self._matrix):
            grown = np.zeros((min(self.capacity, max(size, 2 * len(self._matrix))),) * 2,
                             dtype=np.float32)  # fmt: skip
            grown[:known, :known] = self._matrix[:known, :known]
            self._matrix = grown
        self._matrix[known:size, :size] = block
        self._matrix[:known, known:size] = block[:, :known].T
        self._rows = everything
        self._nonzeros = np.concatenate([self._nonzeros, np.count_nonzero(unit, axis=1)])
        for offset, key in enumerate(keys):
            self._slots[key] = known + offset


def cluster(
    vectors: NDArray[np.float32],
    similarity: float,
    inverse: Sequence[int] | None = None,
    keys: Sequence[str] | None = None,
    kept: Similarities | None = None,
) -> list[list[int]]:
    """Groups of item indices whose average-linkage cosine similarity is at least
    ``similarity``. ``vectors`` are the distinct rows; ``inverse[i]`` is the row of item i
    (identity when omitted), so repeated states are clustered once. With ``keys`` naming the
    rows' states, ``kept`` supplies the similarities of states it has seen before."""
    if len(vectors) == 0:
        return []
    inverse = list(range(len(vectors))) if inverse is None else inverse
    counts = np.bincount(np.asarray(inverse, dtype=np.int64), minlength=len(vectors))
    distance = None
    if kept is not None and keys is not None and 1 < len(vectors) <= LINKAGE_ROWS:
        distance = kept.distances(keys, vectors)
    labels = _labels(vectors, similarity, counts, distance)
    groups: dict[int, list[int]] = {}
    for row, unique_row in enumerate(inverse):
        groups.setdefault(int(labels[unique_row]), []).append(row)
    return sorted(groups.values(), key=lambda g: (-len(g), g[0]))


def _labels(
    vectors: NDArray[np.float32],
    similarity: float,
    counts: NDArray[np.int64],
    distance: NDArray[np.float64] | None = None,
) -> NDArray[np.int64]:
    """A cluster label per row. Exact average linkage up to LINKAGE_ROWS rows; beyond, the
    tree covers the LINKAGE_ROWS most frequent rows, every other row joins the cluster whose
    members it is most similar to on average (for unit vectors, the dot product with their
    mean) if that reaches ``similarity``, and the rows left over are clustered the same way."""
    if len(vectors) == 1:
        return np.zeros(1, dtype=np.int64)
    if len(vectors) <= LINKAGE_ROWS:
        if distance is None:
            distance = cosine_distances(vectors)
        tree = linkage(distance, method="average")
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
