from __future__ import annotations

import random
import subprocess
import sys

import numpy as np
import pytest

from service.embedding.hashing import embed_states, state_tokens
from service.loop import clustering
from service.loop.clustering import cluster


def test_states_become_canonical_tokens() -> None:
    tokens = state_tokens({"b": ["Red", 2], "a": True, "c": {"x": 0.5}, "d": []})
    assert tokens == "a=true b:nonempty b[]=red b[]=2 c.x=0.5 d:empty"


def test_hash_embedding_is_stable_across_processes() -> None:
    code = (
        "from service.embedding.hashing import embed_states;"
        "v = embed_states([{'a': 'x', 'b': [1]}]); print(int(v.nonzero()[1].sum()))"
    )
    runs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": seed},
        ).stdout
        for seed in ("1", "2")
    }
    assert len(runs) == 1


def test_similar_states_cluster_and_different_ones_do_not() -> None:
    states = [{"action": "insert", "blocked": True, "colour": "red"}] * 3 + [
        {"action": "insert", "blocked": True, "colour": "blue"},
        {"action": "pick", "holding": "none", "lying": True, "arm": "left"},
    ]
    groups = cluster(embed_states(states), similarity=0.6)
    assert groups[0] == [0, 1, 2, 3]
    assert [4] in groups


def test_empty_and_single_inputs() -> None:
    assert cluster(np.zeros((0, 8), dtype=np.float32), 0.6) == []
    assert cluster(embed_states([{}, {}]), 0.6) == [[0, 1]]


def _families(n: int, seed: int) -> tuple[list[dict[str, object]], list[int]]:
    """States of three kinds, each with a float reading that makes nearly every state distinct."""
    rng = random.Random(seed)
    states, kinds = [], []
    for _ in range(n):
        kind = rng.randrange(3)
        base: dict[str, object] = [
            {"action_type": "insert", "blocked": True, "colour": "red", "lying": False},
            {"action_type": "pick", "holding": "none", "arm": "left", "lying": True},
            {"action_type": "reorient", "held": "beam", "facing": "up", "stuck": True},
        ][kind]
        states.append({**base, "reading": round(rng.random(), 4)})
        kinds.append(kind)
    return states, kinds


def _partition(groups: list[list[int]]) -> set[frozenset[int]]:
    return {frozenset(g) for g in groups}


def test_past_the_linkage_bound_the_clusters_are_those_of_the_exact_tree(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    states, _ = _families(400, seed=1)
    vectors = embed_states(states)
    exact = cluster(vectors, similarity=0.6)
    monkeypatch.setattr(clustering, "LINKAGE_ROWS", 60)
    bounded = cluster(vectors, similarity=0.6)
    assert _partition(bounded) == _partition(exact)
    assert len(exact) == 3


def test_many_distinct_states_cluster_by_kind_within_bounded_work() -> None:
    states, kinds = _families(4 * clustering.LINKAGE_ROWS, seed=2)
    groups = cluster(embed_states(states), similarity=0.6)
    assert len(groups) == 3
    assert all(len({kinds[i] for i in group}) == 1 for group in groups)
    assert sorted(len(g) for g in groups) == sorted(kinds.count(k) for k in range(3))


def test_rows_far_from_every_tree_cluster_still_cluster_among_themselves(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(clustering, "LINKAGE_ROWS", 5)  # the tree holds only common states
    common = [{"kind": "common", "n": i % 5} for i in range(30)]  # frequent: the tree's rows
    rare = [{"kind": "rare", "x": i, "shared": "yes"} for i in range(12)]  # one of each
    groups = cluster(embed_states(common + rare), similarity=0.3)
    assert frozenset(range(30, 42)) in _partition(groups)
