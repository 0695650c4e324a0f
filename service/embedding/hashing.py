"""A stable hashing embedder: the same text gives the same vector in every process.

scikit-learn's HashingVectorizer hashes with MurmurHash3, not Python's per-process ``hash()``.
Symbolic states are turned into canonical ``key=value`` tokens first, so clustering sees
features, not JSON punctuation.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from sklearn.feature_extraction.text import HashingVectorizer

DIMENSIONS = 2**12
# A cycle embeds every distinct unexplained state, mostly the ones the last cycle embedded:
# their vectors are kept (as their few non-zero entries), the most recently used this many.
REMEMBERED_STATES = 20_000


@lru_cache(maxsize=2)
def _vectorizer(kind: str) -> HashingVectorizer:
    if kind == "state":
        return HashingVectorizer(
            n_features=DIMENSIONS,
            alternate_sign=False,
            norm="l2",
            tokenizer=str.split,
            token_pattern=None,
            lowercase=False,
        )
    return HashingVectorizer(
        n_features=DIMENSIONS,
        alternate_sign=False,
        norm="l2",
        ngram_range=(1, 2),
        stop_words="english",
    )


def _value_tokens(key: str, value: Any) -> list[str]:
    if isinstance(value, bool) or value is None:
        return [f"{key}={str(value).lower()}"]
    if isinstance(value, int | float):
        return [f"{key}={round(float(value), 2):g}"]
    if isinstance(value, str):
        return [f"{key}={value.strip().lower().replace(' ', '_')}"]
    if isinstance(value, list | tuple):
        tokens = [f"{key}:{'nonempty' if value else 'empty'}"]
        for item in value:
            tokens.extend(_value_tokens(f"{key}[]", item))
        return tokens
    if isinstance(value, Mapping):
        tokens = []
        for sub, item in sorted(value.items()):
            tokens.extend(_value_tokens(f"{key}.{sub}", item))
        return tokens
    return [f"{key}={value}"]


def state_tokens(state: Mapping[str, Any]) -> str:
    tokens: list[str] = []
    for key, value in sorted(state.items()):
        tokens.extend(_value_tokens(str(key), value))
    return " ".join(tokens)


class _Remembered:
    """State vectors by canonical JSON, least recently used dropped first; shared by threads."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._rows: OrderedDict[str, tuple[NDArray[np.int32], NDArray[np.float32]]] = OrderedDict()
        self._lock = threading.Lock()

    def fill(self, keys: Sequence[str], out: NDArray[np.float32]) -> list[int]:
        """Writes the rows it has into ``out``; returns the indices it lacks."""
        missing: list[int] = []
        with self._lock:
            for index, key in enumerate(keys):
                row = self._rows.get(key)
                if row is None:
                    missing.append(index)
                    continue
                self._rows.move_to_end(key)
                out[index, row[0]] = row[1]
        return missing

    def keep(self, key: str, columns: NDArray[np.int32], values: NDArray[np.float32]) -> None:
        with self._lock:
            self._rows[key] = (columns, values)
            self._rows.move_to_end(key)
            while len(self._rows) > self.size:
                self._rows.popitem(last=False)


_remembered = _Remembered(REMEMBERED_STATES)
_STATE_KEY = json.JSONEncoder(sort_keys=True, default=str).encode


def embed_states(states: Sequence[Mapping[str, Any]]) -> NDArray[np.float32]:
    keys = [_STATE_KEY(s) for s in states]
    out = np.zeros((len(states), DIMENSIONS), dtype=np.float32)
    missing = _remembered.fill(keys, out)
    if missing:
        matrix = _vectorizer("state").transform([state_tokens(states[i]) for i in missing]).tocsr()
        for row, index in enumerate(missing):
            start, end = matrix.indptr[row], matrix.indptr[row + 1]
            columns = matrix.indices[start:end].astype(np.int32)
            values = matrix.data[start:end].astype(np.float32)
            out[index, columns] = values
            _remembered.keep(keys[index], columns, values)
    return out


def embed_texts(texts: Sequence[str]) -> NDArray[np.float32]:
    return np.asarray(text_vectors(texts).toarray(), dtype=np.float32)


def text_vectors(texts: Sequence[str]) -> sparse.csr_matrix:
    """One L2-normalised row per text, kept sparse (a statement has a few dozen terms)."""
    matrix = _vectorizer("text").transform(list(texts)).astype(np.float32)
    return sparse.csr_matrix(matrix)


def similarity_to(query: str, vectors: sparse.csr_matrix) -> NDArray[np.float32]:
    """Cosine similarity of ``query`` to each row of ``vectors`` (from ``text_vectors``)."""
    if vectors.shape[0] == 0:
        return np.zeros(0, dtype=np.float32)
    return _dot(vectors, text_vectors([query]))


def _dot(vectors: sparse.csr_matrix, query: sparse.csr_matrix) -> NDArray[np.float32]:
    dense = np.asarray(query.toarray()[0], dtype=np.float32)
    return np.asarray(vectors @ dense, dtype=np.float32)


def similarity(query: str, texts: Sequence[str]) -> NDArray[np.float32]:
    """Cosine similarity of ``query`` to each text (vectors are L2-normalised, non-negative).
    Rows are independent: this is ``similarity_to(query, text_vectors(texts))``."""
    if not texts:
        return np.zeros(0, dtype=np.float32)
    vectors = text_vectors([query, *texts])
    return _dot(vectors[1:], vectors[0])
