"""A stable hashing embedder: the same text gives the same vector in every process.

scikit-learn's HashingVectorizer hashes with MurmurHash3, not Python's per-process ``hash()``.
Symbolic states are turned into canonical ``key=value`` tokens first, so clustering sees
features, not JSON punctuation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.feature_extraction.text import HashingVectorizer

DIMENSIONS = 2**12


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


def embed_states(states: Sequence[Mapping[str, Any]]) -> NDArray[np.float32]:
    matrix = _vectorizer("state").transform([state_tokens(s) for s in states])
    return np.asarray(matrix.toarray(), dtype=np.float32)


def embed_texts(texts: Sequence[str]) -> NDArray[np.float32]:
    matrix = _vectorizer("text").transform(list(texts))
    return np.asarray(matrix.toarray(), dtype=np.float32)


def similarity(query: str, texts: Sequence[str]) -> NDArray[np.float32]:
    """Cosine similarity of ``query`` to each text (vectors are L2-normalised, non-negative)."""
    if not texts:
        return np.zeros(0, dtype=np.float32)
    vectors = embed_texts([query, *texts])
    return np.asarray(vectors[1:] @ vectors[0], dtype=np.float32)
